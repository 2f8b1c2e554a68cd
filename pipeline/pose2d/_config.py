"""Config of the ``pose2d`` stage."""

from __future__ import annotations

from pipeline.config._base import StrictModel

__all__ = ["Pose2dConfig"]


class Pose2dConfig(StrictModel):
    """Settings of the ``pose2d`` stage (none yet: the stage has not been built)."""
