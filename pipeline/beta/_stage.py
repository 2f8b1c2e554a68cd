"""The ``beta`` stage: the cheapest beta found on a run's holds against the beta seen in its video.

Opt-in: it is not one of ``pipeline.stages.STAGES``, so ``climbtime run`` neither runs it nor waits
for it. ``climbtime beta RUN`` runs :func:`stages_with_beta`: the run's stages with ``beta`` after
``keyposes`` and the report taking it as an input, so the report is built again with its section
"Your beta and the cheapest found" (and ``RUN/report`` then links to that report). Both are cached
like every stage: the beta's key is its input's (the keyposes artefact), the keyposes section and
its own settings (``BetaConfig``, in its version); a second ``climbtime beta RUN`` finds both.

Files written: ``beta.yaml`` (a route of the sets found), ``beta.json`` (``pipeline.beta._io``).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from pathlib import Path

from pipeline.beta._config import BetaConfig
from pipeline.cache import Artefact, StageSpec, hash_json
from pipeline.keyposes import KeyposesConfig

__all__ = ["BETA_STAGE", "VERSION", "beta_stage", "run_stage", "stages_with_beta"]

#: Bump when what the stage computes for the same inputs and settings changes.
VERSION = "4"
BETA_STAGE = "beta"


def run_stage(config: BetaConfig, keyposes: KeyposesConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
    """Search the beta of the run's climb (``keyposes/route.json``) and compare it with the one observed."""
    from pipeline.beta._find import find_beta
    from pipeline.beta._io import write_beta
    from pipeline.beta._moves import top_holds
    from pipeline.beta._physics import MoveEvaluator
    from pipeline.keyposes import load_keyposes
    from pipeline.keyposes._stage import for_video

    route, _ = load_keyposes(inputs["keyposes"])
    # the holds and sets come from video: a hold counts as reached as the keyposes stage counts it
    # (video_reach_tol_m), or the observed beta itself is "out of reach"
    ev = MoveEvaluator(route, config, keyposes=for_video(keyposes).model_copy(update={"strict": True}))
    top = top_holds(route)
    # a climb the search cannot top out in its budget is still compared: between the observed sets
    write_beta(route, find_beta(route, top, config, ev, through_given=True), top, Path(out))


def beta_stage(config: BetaConfig) -> StageSpec:
    """The ``beta`` stage with these search settings (they are part of its version, so of its key)."""

    def run(keyposes: KeyposesConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
        run_stage(config, keyposes, inputs=inputs, out=out)

    run.__qualname__ = "pipeline.beta.run_stage"
    digest = hash_json(config.model_dump(mode="json"))[:12]
    return StageSpec(BETA_STAGE, inputs=("keyposes",), sections=("keyposes",), version=f"{VERSION}.{digest}", run=run)


def stages_with_beta(config: BetaConfig, stages: tuple[StageSpec, ...] | None = None) -> tuple[StageSpec, ...]:
    """``stages`` (default: the pipeline's) with the ``beta`` stage after ``keyposes`` and the report
    reading it: the report's key then depends on the beta's, and its page gets the beta section."""
    from pipeline.stages import STAGES

    out = []
    for spec in stages or STAGES:
        if spec.name == "report":
            spec = dataclasses.replace(spec, inputs=(*spec.inputs, BETA_STAGE))
        out.append(spec)
        if spec.name == "keyposes":
            out.append(beta_stage(config))
    return tuple(out)
