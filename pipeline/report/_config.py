"""Config of the ``report`` stage."""

from __future__ import annotations

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["ReportConfig"]


class ReportConfig(StrictModel):
    """What the coach's report flags and shows."""

    latency_threshold_s: float = Field(
        0.5, ge=0.0, description="A contact set held still longer than this is a contact-establishment latency."
    )
    hesitation_threshold_s: float = Field(
        0.5, ge=0.0, description="Observed minus optimal move time, beyond the latency, that flags a hesitation."
    )
    overlay_video: bool = Field(True, description="Render the overlay video (the slowest part of the report).")
    overlay_max_width: int = Field(960, ge=160, description="Width of each half of the overlay video, px.")
