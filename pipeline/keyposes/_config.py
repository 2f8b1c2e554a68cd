"""Config of the ``keyposes`` stage."""

from __future__ import annotations

from pipeline.config._base import StrictModel

__all__ = ["KeyposesConfig"]


class KeyposesConfig(StrictModel):
    """Settings of the ``keyposes`` stage (none yet: the stage has not been built)."""
