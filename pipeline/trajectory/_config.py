"""Config of the ``trajectory`` stage."""

from __future__ import annotations

from pipeline.config._base import StrictModel

__all__ = ["TrajectoryConfig"]


class TrajectoryConfig(StrictModel):
    """Settings of the ``trajectory`` stage (none yet: the stage has not been built)."""
