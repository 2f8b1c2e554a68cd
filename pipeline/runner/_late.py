"""A stage that starts before its last input is ready: its kernel waits for that input only
where it reads it (``inputs[name]``), while the input's stage finishes in a child process.

A stage declares such inputs in its kernel's ``late_inputs`` (``pipeline.stages``): the report
reads ``timing`` only after everything that does not depend on the timing is written, so that
part runs here while the timing is still being optimised on the other core. A run in turn gives
the kernel a plain dict; the kernel computes the same files either way.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Mapping

from pipeline.cache import Artefact

__all__ = ["LateInputs", "UpstreamFailed", "late_inputs"]


class UpstreamFailed(Exception):  # noqa: N818 (not an error of its own: it carries the input's failure)
    """A late input's stage failed while a stage waited for it; ``error`` is that failure."""

    def __init__(self, stage: str, error: BaseException) -> None:
        super().__init__(f"stage {stage!r}, an input still being computed, failed: {error}")
        self.error = error


class LateInputs(Mapping[str, Artefact]):
    """A kernel's inputs, by name: those in ``ready`` at once, the ``late`` ones through ``wait``
    (which blocks until that stage is published and returns its artefact, or raises
    :class:`UpstreamFailed`). ``waited_s``: the time spent waiting, not the stage's own."""

    def __init__(self, ready: Mapping[str, Artefact], late: tuple[str, ...],
                 wait: Callable[[str], Artefact]) -> None:  # fmt: skip
        self._found, self._late, self._wait = dict(ready), late, wait
        self.waited_s = 0.0

    def __getitem__(self, name: str) -> Artefact:
        if name not in self._found and name in self._late:
            start = time.perf_counter()
            try:
                self._found[name] = self._wait(name)
            finally:
                self.waited_s += time.perf_counter() - start
        return self._found[name]

    def __contains__(self, name: object) -> bool:  # without waiting
        return name in self._found or name in self._late

    def __iter__(self) -> Iterator[str]:
        yield from self._found
        yield from (n for n in self._late if n not in self._found)

    def __len__(self) -> int:
        return len(set(self._found) | set(self._late))


def late_inputs(run: object) -> tuple[str, ...]:
    """The inputs a stage's kernel ``run`` reads last and can wait for (none unless declared)."""
    return tuple(getattr(run, "late_inputs", ()))
