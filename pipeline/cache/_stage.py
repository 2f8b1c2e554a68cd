"""Declaration of a pipeline stage: its name, inputs, config sections, code version and kernel."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pipeline.cache._artefact import Artefact

__all__ = ["StageRun", "StageSpec"]

# A stage kernel: its config sections (positional, in ``sections`` order), its upstream artefacts
# by input name, and the empty folder it writes its files into.
StageRun = Callable[..., None]


@dataclass(frozen=True)
class StageSpec:
    """One stage, declared once in :mod:`pipeline.stages`.

    Attributes
    ----------
    name : str
        Stage name; also its folder ``RUN/<name>``.
    inputs : tuple[str, ...]
        Upstream stage names, or ``"source:<name>"`` for raw input files of the run.
    sections : tuple[str, ...]
        Config sections the stage reads; they are passed to ``run`` in this order and hashed.
    version : str
        Code version: bump it whenever the stage's output for the same inputs changes.
    run : StageRun | None
        ``run(*sections, inputs=Mapping[str, Artefact], out=Path) -> None``, or None while the
        capability has not been built (``issue`` then says where it is tracked).
    issue : str
        Where an unavailable stage is tracked, for the error message.
    key_sections : callable, optional
        ``key_sections(sections) -> names``: the sections whose settings enter the stage's cache key,
        given every section (default: all of ``sections``). For a section the stage reads only under
        a setting of another, so that changing it while unused recomputes nothing.
    """

    name: str
    inputs: tuple[str, ...]
    sections: tuple[str, ...]
    version: str
    run: StageRun | None = None
    issue: str = ""
    key_sections: Callable[[Mapping[str, Any]], tuple[str, ...]] | None = None

    @property
    def available(self) -> bool:
        return self.run is not None

    def keyed_sections(self, sections: Mapping[str, Any]) -> tuple[str, ...]:
        """The sections whose settings enter the cache key (a subset of ``sections``, in its order)."""
        if self.key_sections is None:
            return self.sections
        chosen = set(self.key_sections(sections))
        unknown = chosen - set(self.sections)
        if unknown:
            raise ValueError(f"stage {self.name}: key_sections names {sorted(unknown)}, not among {self.sections}")
        return tuple(s for s in self.sections if s in chosen)

    def call(self, sections: Mapping[str, Any], inputs: Mapping[str, Artefact], out: Path) -> None:
        assert self.run is not None
        self.run(*(sections[s] for s in self.sections), inputs=inputs, out=out)
