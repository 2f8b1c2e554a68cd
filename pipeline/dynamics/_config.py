"""Config of the ``dynamics`` stage."""

from __future__ import annotations

from pipeline.config._base import StrictModel

__all__ = ["DynamicsConfig"]


class DynamicsConfig(StrictModel):
    """Settings of the ``dynamics`` stage (none yet: the stage has not been built)."""
