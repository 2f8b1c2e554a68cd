"""Config of the ``contacts`` stage."""

from __future__ import annotations

from pipeline.config._base import StrictModel

__all__ = ["ContactsConfig"]


class ContactsConfig(StrictModel):
    """Settings of the ``contacts`` stage (none yet: the stage has not been built)."""
