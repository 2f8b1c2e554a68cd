"""Config of the ``wall`` stage (``wall.yaml``)."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["WallConfig"]


class WallConfig(StrictModel):
    """The wall's geometry and the references that tie images to it."""

    type: Literal["planar", "sfm", "fronto_parallel"] = Field(
        "fronto_parallel", description="How the wall is modelled; see DESIGN.md."
    )
    tilt_deg: float = Field(0.0, ge=-10.0, le=80.0, description="Overhang angle from vertical.")
