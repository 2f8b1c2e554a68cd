"""Config of the ``report`` stage."""

from __future__ import annotations

from pipeline.config._base import StrictModel

__all__ = ["ReportConfig"]


class ReportConfig(StrictModel):
    """Settings of the ``report`` stage (none yet: the stage has not been built)."""
