"""Executing planned stages: reuse verified artefacts, compute the rest atomically, link them.

Stages whose inputs are ready and that do not depend on each other (after ``keyposes``: the
``trajectory -> timing`` and ``bodyfit -> dynamics`` branches) run side by side, each in a forked
child process (:mod:`pipeline.runner._child`), up to ``workers`` at a time; a stage that is the only
one able to run runs in this process, as in a sequential run, unless a stage that reads it last can
then start here beside it (:mod:`pipeline.runner._late`: the wall beside ``pose2d``, the report
beside the timing). Either way this process makes each
stage's partial folder and seals and publishes it (``ArtefactStore.commit``), one at a time, so the
artefacts, their keys and their bytes are those of a sequential run. ``workers=1`` (or
``CLIMBTIME_STAGE_WORKERS=1``) runs every stage in turn in this process.
"""

from __future__ import annotations

import functools
import multiprocessing
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Literal

from pipeline.cache import Artefact, ArtefactStore, Manifest
from pipeline.errors import ConfigError, StageNotAvailableError
from pipeline.runner._plan import SOURCE_PREFIX, StagePlan

__all__ = ["WORKERS_ENV", "StageOutcome", "execute", "library_versions", "stage_workers"]

#: Environment switch: how many stages may run at once (1: in turn, in one process).
WORKERS_ENV = "CLIMBTIME_STAGE_WORKERS"

# Versions recorded in every manifest: the libraries whose behaviour shapes the numbers.
_LIBRARIES = (
    "numpy",
    "scipy",
    "opencv-contrib-python-headless",
    "av",
    "pin",
    "proxsuite",
    "onnxruntime",
    "pycolmap",
    "open3d",
    "pydantic",
)


@dataclass(frozen=True)
class StageOutcome:
    """What happened to one stage in a run."""

    name: str
    key: str
    action: Literal["cached", "computed"]
    wall_time_s: float


def library_versions() -> dict[str, str]:
    """Installed versions of the libraries that matter for reproducibility (a copy: the caller may
    change it)."""
    return dict(_installed_versions())


@functools.cache  # looked up once a process: ~5 ms each time (a scan of site-packages), once a stage
def _installed_versions() -> dict[str, str]:
    found = {}
    for name in _LIBRARIES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "absent"
    return found


def stage_workers(workers: int | None = None) -> int:
    """How many stages may run at once: ``workers`` if given, else ``CLIMBTIME_STAGE_WORKERS``,
    else the cores this process may use; 1 in a daemonic process (a Dask worker's), which may
    not have children."""
    if multiprocessing.current_process().daemon:
        return 1
    if workers is None:
        env = os.environ.get(WORKERS_ENV, "").strip()
        if env:
            try:
                workers = int(env)
            except ValueError:
                raise ConfigError(f"{WORKERS_ENV}={env!r}: expected a whole number of stages (1: in turn)") from None
        else:
            workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    if workers < 1:
        raise ConfigError(f"{workers} stage workers: expected 1 or more (1: in turn)")
    return workers


def execute(
    store: ArtefactStore,
    plans: Sequence[StagePlan],
    sections: Mapping[str, object],
    sources: Mapping[str, Path],
    *,
    force: frozenset[str] = frozenset(),
    on_stage: Callable[[StageOutcome], None] | None = None,
    workers: int | None = None,
) -> list[StageOutcome]:
    """Run ``plans`` (listed after their inputs); a stage is recomputed only if its artefact is
    missing or forced. ``workers``: how many stages may run at once (:func:`stage_workers`); when
    neither it nor ``CLIMBTIME_STAGE_WORKERS`` gives a count, stages go side by side only while other
    processes leave the cores free (``pipeline.runner._cores``).
    Returns the outcomes in ``plans`` order; ``on_stage`` hears of each as it is done."""
    store.clean_partials()
    done: dict[str, Artefact] = {
        f"{SOURCE_PREFIX}{name}": Artefact(f"{SOURCE_PREFIX}{name}", "", Path(path)) for name, path in sources.items()
    }
    if stage_workers(workers) == 1:
        outcomes = []
        for plan in plans:
            outcome, done[plan.spec.name] = run_one(store, plan, sections, done, plan.spec.name in force)
            outcomes.append(outcome)
            if on_stage is not None:
                on_stage(outcome)
        return outcomes
    from pipeline.runner._parallel import ParallelRun  # it builds on run_one below

    adaptive = workers is None and not os.environ.get(WORKERS_ENV, "").strip()  # no count given: the cores
    return ParallelRun(store, sections, done, force, on_stage, stage_workers(workers), adaptive=adaptive).run(plans)


def run_one(store, plan: StagePlan, sections, done, forced: bool, *,
            inputs: Mapping[str, Artefact] | None = None) -> tuple[StageOutcome, Artefact]:  # fmt: skip
    """Link ``plan``'s cached artefact or compute it here. ``inputs``: the kernel's inputs (default:
    from ``done``); a mapping that makes the kernel wait for an input still being computed may say
    how long it waited (``waited_s``), which is not the stage's own time."""
    spec = plan.spec
    if not spec.available:
        raise StageNotAvailableError(
            f"stage {spec.name!r} has not been built yet (tracked in issue {spec.issue or '?'}); "
            "the stages before it are cached in the run folder"
        )
    cached = None if forced else store.get(spec.name, plan.key)
    if cached is not None:
        store.link(cached)
        return StageOutcome(spec.name, plan.key, "cached", 0.0), cached
    if inputs is None:
        inputs = {name.removeprefix(SOURCE_PREFIX): done[name] for name in spec.inputs}
    start = time.perf_counter()
    with store.writing(spec.name, plan.key) as tmp:
        spec.call(sections, inputs, tmp)
        wall = time.perf_counter() - start - getattr(inputs, "waited_s", 0.0)
        artefact = store.commit(tmp, stage_manifest(plan, wall), replace=forced)
    store.link(artefact)
    return StageOutcome(spec.name, plan.key, "computed", wall), artefact


def stage_manifest(plan: StagePlan, wall: float) -> Manifest:
    return Manifest(
        stage=plan.spec.name,
        key=plan.key,
        version=plan.spec.version,
        inputs=plan.input_keys,
        config=plan.config,
        libraries=library_versions(),
        wall_time_s=round(wall, 6),
        created_utc=datetime.now(UTC).isoformat(timespec="seconds"),
        files={},
    )
