"""Executing planned stages: reuse verified artefacts, compute the rest atomically, link them."""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from typing import Literal

from pipeline.cache import Artefact, ArtefactStore, Manifest
from pipeline.errors import StageNotAvailableError
from pipeline.runner._plan import SOURCE_PREFIX, StagePlan

__all__ = ["StageOutcome", "execute", "library_versions"]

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
    """Installed versions of the libraries that matter for reproducibility."""
    found = {}
    for name in _LIBRARIES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "absent"
    return found


def execute(
    store: ArtefactStore,
    plans: Sequence[StagePlan],
    sections: Mapping[str, object],
    sources: Mapping[str, Path],
    *,
    force: frozenset[str] = frozenset(),
    on_stage: Callable[[StageOutcome], None] | None = None,
) -> list[StageOutcome]:
    """Run ``plans`` in order; a stage is recomputed only if its artefact is missing or forced."""
    store.clean_partials()
    done: dict[str, Artefact] = {
        f"{SOURCE_PREFIX}{name}": Artefact(f"{SOURCE_PREFIX}{name}", "", Path(path)) for name, path in sources.items()
    }
    outcomes = []
    for plan in plans:
        outcome, done[plan.spec.name] = _run_one(store, plan, sections, done, plan.spec.name in force)
        outcomes.append(outcome)
        if on_stage is not None:
            on_stage(outcome)
    return outcomes


def _run_one(store, plan: StagePlan, sections, done, forced: bool) -> tuple[StageOutcome, Artefact]:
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
    inputs = {name.removeprefix(SOURCE_PREFIX): done[name] for name in spec.inputs}
    start = time.perf_counter()
    with store.writing(spec.name, plan.key) as tmp:
        spec.call(sections, inputs, tmp)
        wall = time.perf_counter() - start
        artefact = store.commit(tmp, _manifest(plan, wall), replace=forced)
    store.link(artefact)
    return StageOutcome(spec.name, plan.key, "computed", wall), artefact


def _manifest(plan: StagePlan, wall: float) -> Manifest:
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
