"""The Python API, for notebooks and scripts: run a clip, then read any stage's result as typed
objects. The CLI (``climbtime run``) is a thin layer over the same calls.

    >>> from pipeline.api import run_clip, open_run
    >>> run = run_clip("clip.mp4", "runs/myclimb", wall="wall.yaml", climber="climber.yaml")
    >>> contacts = run.load("contacts")        # pipeline.contacts.Contacts
    >>> dynamics = run.load("dynamics")        # pipeline.dynamics.DynamicsOutput: f, tau, status...
    >>> run.report                             # Path of report/index.html
    >>> open_run("runs/myclimb").load("bodyfit")  # an earlier run folder, read only
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pipeline.errors import ArtefactError, ConfigError

__all__ = ["LOADERS", "Run", "open_run", "run_clip"]

#: Each stage's loader, ``module:function`` (imported when used).
LOADERS = {
    "video": "pipeline.video:load_video",
    "pose2d": "pipeline.pose2d:load_pose2d",
    "wall": "pipeline.wall:load_wall",
    "contacts": "pipeline.contacts:load_contacts",
    "keyposes": "pipeline.keyposes:load_keyposes",
    "trajectory": "pipeline.trajectory:load_trajectory",
    "bodyfit": "pipeline.bodyfit:load_bodyfit",
    "dynamics": "pipeline.dynamics:load_dynamics",
    "timing": "pipeline.timing:load_timing",
}


@dataclass(frozen=True)
class Run:
    """A run folder: where it is, and its stages' results."""

    path: Path

    @property
    def report(self) -> Path:
        """The coach's report, ``report/index.html``."""
        return self.artefact("report").file("index.html")

    def artefact(self, stage: str):
        """The verified artefact ``RUN/<stage>`` links to (``pipeline.cache.Artefact``).

        Raises
        ------
        ArtefactError
            The stage has not run in this folder, or its artefact does not verify.
        """
        from pipeline.cache import ArtefactStore

        store = ArtefactStore(self.path)
        key = store.linked_key(stage)
        artefact = store.get(stage, key) if key else None
        if artefact is None:
            raise ArtefactError(f"{self.path}: no verified {stage!r} artefact; run the clip again (run_clip)")
        return artefact

    def load(self, stage: str) -> Any:
        """The result of ``stage`` as its loader gives it (``LOADERS``)."""
        if stage not in LOADERS:
            raise ConfigError(f"no loader for stage {stage!r}; one of {', '.join(LOADERS)} (or Run.report)")
        module, name = LOADERS[stage].split(":")
        return getattr(importlib.import_module(module), name)(self.artefact(stage))


def run_clip(clip: str | Path, out: str | Path, *, wall: str | Path | None = None, climber: str | Path | None = None,
             config: str | Path | None = None, force: Iterable[str] = ()) -> Run:  # fmt: skip
    """Run every stage on ``clip`` into the run folder ``out`` (cached stages are reused), as
    ``climbtime run`` does, and return the run."""
    from pipeline.config import load_pipeline_config
    from pipeline.runner import run_clip_into

    as_path = lambda p: None if p is None else Path(p)  # noqa: E731
    cfg = load_pipeline_config(as_path(config), wall=as_path(wall), climber=as_path(climber))
    run_clip_into(Path(out), cfg, Path(clip), force=frozenset(force))
    return Run(Path(out))


def open_run(path: str | Path) -> Run:
    """An existing run folder (nothing is computed or written)."""
    from pipeline.runner import open_run_folder

    open_run_folder(Path(path), read_only=True)
    return Run(Path(path))
