"""Progress bars for long stages (rich), quiet when output is not a terminal, under CI, or when
the command runs with ``-q`` (``CLIMBTIME_QUIET``)."""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable, Iterator
from typing import TypeVar

from rich.progress import track as _rich_track

__all__ = ["track"]

T = TypeVar("T")


def track(items: Iterable[T], *, total: int | None = None, description: str = "working") -> Iterator[T]:
    """Iterate ``items`` with a progress bar on an interactive terminal, plainly otherwise."""
    if not sys.stderr.isatty() or os.environ.get("CI") or os.environ.get("CLIMBTIME_QUIET"):
        yield from items
        return
    yield from _rich_track(items, total=total, description=description, transient=True)
