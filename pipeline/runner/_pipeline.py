"""Running the declared stages on a run folder, and reporting their state."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from pipeline.cache import StageSpec, shared_cache
from pipeline.errors import StageNotAvailableError
from pipeline.runner._execute import StageOutcome, execute
from pipeline.runner._plan import StagePlan, StageState, plan_stages, stage_state
from pipeline.runner._run_folder import RunFolder, create_run_folder, run_folder_lock
from pipeline.stages import STAGES, stage_named

__all__ = ["plan_run", "run_clip_into", "run_stages", "run_status", "upstream_of"]


def plan_run(run: RunFolder, stages: Sequence[StageSpec] = STAGES) -> list[StagePlan]:
    sections = {name: getattr(run.config, name) for name in type(run.config).model_fields}
    return plan_stages(stages, sections, run.source_keys)


def upstream_of(target: str, stages: Sequence[StageSpec] = STAGES) -> set[str]:
    """``target`` and every stage it depends on, directly or not."""
    spec = stage_named(target, tuple(stages))
    found = {target}
    for name in spec.inputs:
        if not name.startswith("source:"):
            found |= upstream_of(name, stages)
    return found


def run_stages(
    run: RunFolder,
    *,
    only: set[str] | None = None,
    force: frozenset[str] = frozenset(),
    skip_unavailable: bool = False,
    stages: Sequence[StageSpec] = STAGES,
    on_stage: Callable[[StageOutcome], None] | None = None,
    workers: int | None = None,
) -> tuple[list[StageOutcome], list[StagePlan]]:
    """Run the stages (all, or ``only`` those), reusing cached artefacts; up to ``workers``
    independent ones at once (``pipeline.runner.stage_workers``: 1 runs them in turn).

    With ``skip_unavailable`` stages that cannot run yet are returned as skipped instead of
    raising :class:`StageNotAvailableError` at the first of them.
    """
    plans = [p for p in plan_run(run, stages) if only is None or p.spec.name in only]
    blocked = [p for p in plans if not p.runnable]
    if blocked and not skip_unavailable:
        ready = [p for p in plans[: plans.index(blocked[0])]]
        outcomes = execute(run.store, ready, _sections(run), run.sources, force=force, on_stage=on_stage,
                           workers=workers)  # fmt: skip
        missing = [p.spec for p in blocked if not p.spec.available]
        names = ", ".join(f"{s.name} (issue {s.issue})" for s in missing)
        raise StageNotAvailableError(f"{len(outcomes)} stage(s) done; these stages have not been built yet: {names}")
    runnable = [p for p in plans if p.runnable]
    outcomes = execute(run.store, runnable, _sections(run), run.sources, force=force, on_stage=on_stage,
                       workers=workers)  # fmt: skip
    return outcomes, blocked


def run_status(run: RunFolder, stages: Sequence[StageSpec] = STAGES) -> list[tuple[StagePlan, StageState]]:
    return [(plan, stage_state(run.store, plan)) for plan in plan_run(run, stages)]


def _sections(run: RunFolder) -> dict[str, object]:
    return {name: getattr(run.config, name) for name in type(run.config).model_fields}


def run_clip_into(
    out: Path,
    config,
    clip: Path,
    *,
    force: frozenset[str] = frozenset(),
    skip_unavailable: bool = False,
    on_stage: Callable[[StageOutcome], None] | None = None,
    on_wait: Callable[[str], None] | None = None,
    workers: int | None = None,
    cache: Path | None = None,
) -> tuple[list[StageOutcome], list[StagePlan]]:
    """Every stage on ``clip`` into the run folder ``out`` with ``config`` (a PipelineConfig),
    the folder locked while it is written (``run_folder_lock``): what ``climbtime run``,
    ``climbtime demo`` and ``pipeline.api.run_clip`` do. ``workers``: stages at once (``run_stages``);
    ``cache``: a shared cache folder (``pipeline.cache.SharedCache``) the artefacts come from and go to."""
    with run_folder_lock(out, on_wait), shared_cache(cache) as shared:
        folder = create_run_folder(out, config, {"clip": clip}, shared)
        return run_stages(folder, force=force, skip_unavailable=skip_unavailable, on_stage=on_stage, workers=workers)
