"""The climber: what the body model is scaled to."""

from __future__ import annotations

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["ClimberConfig"]


class ClimberConfig(StrictModel):
    """Anthropometry of the climber (``climber.yaml``)."""

    mass_kg: float = Field(65.0, gt=20.0, lt=200.0, description="Body mass, kg.")
    height_m: float = Field(1.75, gt=1.0, lt=2.5, description="Standing height, m.")
    sex: str = Field("male", pattern="^(male|female)$", description="Selects the de Leva table.")
