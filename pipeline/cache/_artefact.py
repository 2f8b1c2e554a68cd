"""Typed handles on stage outputs and on the run's source files."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pipeline.errors import ArtefactError

__all__ = ["Artefact"]


@dataclass(frozen=True)
class Artefact:
    """A verified stage output (a folder) or a source file, identified by its content key.

    Attributes
    ----------
    stage : str
        Producing stage name, or ``"source:<name>"`` for a raw input file.
    key : str
        Cache key (stage outputs) or content hash (sources).
    path : Path
        The artefact's folder, or the source file itself.
    """

    stage: str
    key: str
    path: Path

    def file(self, name: str) -> Path:
        """Path of one file of the artefact; a missing file is an ArtefactError naming it."""
        target = self.path / name
        if not target.is_file():
            raise ArtefactError(
                f"artefact {self.stage}/{self.key} has no file {name!r}; re-run with --force {self.stage}"
            )
        return target
