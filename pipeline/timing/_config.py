"""Config of the ``timing`` stage."""

from __future__ import annotations

from pipeline.config._base import StrictModel

__all__ = ["TimingConfig"]


class TimingConfig(StrictModel):
    """Settings of the ``timing`` stage (none yet: the stage has not been built)."""
