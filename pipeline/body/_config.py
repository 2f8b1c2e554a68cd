"""The climber: what the body model is scaled to."""

from __future__ import annotations

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["ClimberConfig", "SegmentLengths"]


def _length(description: str):
    return Field(None, gt=0.02, lt=1.2, description=description)


class SegmentLengths(StrictModel):
    """Measured segment lengths (m) that replace de Leva's height-scaled ones; unset = scaled."""

    head: float | None = _length("Vertex to mid-gonion (de Leva's head length), m.")
    upper_trunk: float | None = _length("Cervicale (C7) to xiphoid, m.")
    mid_trunk: float | None = _length("Xiphoid to omphalion (navel), m.")
    lower_trunk: float | None = _length("Omphalion to mid hip joint centres, m.")
    upper_arm: float | None = _length("Shoulder to elbow joint centre, m.")
    forearm: float | None = _length("Elbow to wrist joint centre, m.")
    hand: float | None = _length("Wrist joint centre to 3rd metacarpale, m.")
    thigh: float | None = _length("Hip to knee joint centre, m.")
    shank: float | None = _length("Knee joint centre to lateral malleolus, m.")
    foot: float | None = _length("Heel to tip of the longest toe, m.")

    def given(self) -> dict[str, float]:
        """The lengths that were set, by segment name."""
        return {k: v for k, v in self.model_dump().items() if v is not None}


class ClimberConfig(StrictModel):
    """Anthropometry of the climber (``climber.yaml``)."""

    mass_kg: float = Field(65.0, gt=20.0, lt=200.0, description="Body mass, kg.")
    height_m: float = Field(1.75, gt=1.0, lt=2.5, description="Standing height, m.")
    sex: str = Field("male", pattern="^(male|female)$", description="Selects the de Leva table.")
    segment_lengths: SegmentLengths | None = Field(
        None, description="Optional measured segment lengths; the others are scaled from height."
    )
