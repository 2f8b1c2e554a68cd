"""Config of the ``video`` stage."""

from __future__ import annotations

from pydantic import Field

from pipeline.config._base import StrictModel

__all__ = ["VideoConfig"]


class VideoConfig(StrictModel):
    """How the clip is read."""

    apply_rotation: bool = Field(
        True, description="Honour the clip's rotation metadata (phones store portrait as rotated)."
    )
