"""The whole of ``climbtime beta`` on one route: search, re-rank the candidates by the whole-route cost,
compare the cheapest with a given sequence (the route's own, or the beta a run observed)."""

from __future__ import annotations

import time
from dataclasses import dataclass

from pipeline.beta._compare import Comparison, compare, rerank
from pipeline.beta._config import BetaConfig
from pipeline.beta._moves import BetaState, goal_reached, start_state
from pipeline.beta._physics import MoveCost, MoveEvaluator
from pipeline.beta._pool import PricingPool
from pipeline.beta._search import BetaResult, Candidate, search_beta, search_through
from pipeline.errors import EstimationError
from pipeline.route import Route

__all__ = ["BetaFound", "find_beta"]


@dataclass(frozen=True)
class BetaFound:
    """The search, its candidates with their whole-route costs (cheapest first), the comparison of the
    cheapest with the given sequence, and the CPU seconds each part took. ``mode``: "free" (from the start
    to the top on the holds) or "through given" (between the given sets, after the free search failed:
    ``free_failed`` says why)."""

    result: BetaResult
    ranked: tuple[tuple[Candidate, MoveCost | None], ...]
    comparison: Comparison
    rerank_s: float
    compare_s: float
    mode: str = "free"
    free_failed: str = ""


def find_beta(route: Route, top: tuple[str, str], config: BetaConfig, ev: MoveEvaluator,
              given: tuple[BetaState, ...] | None = None, *, through_given: bool = False,
              pool: PricingPool | None = None, through_stride: int = 0) -> BetaFound:  # fmt: skip
    """Search ``route`` from its first set to both hands on ``top``; ``given`` defaults to the route's own
    sets. ``through_given``: if that search does not reach the top in its budget, search again (with a
    budget as large) between the given sets up to the top (``search_through``) instead of failing.
    ``pool``: the search's moves priced on Dask workers. ``through_stride``: search through every so
    many of the given sets at once, without the free search."""
    given = given if given is not None else tuple(BetaState.of(cs) for cs in route.contact_sets)
    mode, failed = "free", ""
    upto = next((k for k, s in enumerate(given) if goal_reached(s, top)), None)
    if through_stride and upto is not None:  # asked for: through every so many of the given sets
        mode = "through given"
        result = search_through(route, given[: upto + 1], config, ev, through_stride)
    else:
        try:
            result = search_beta(route, start_state(route), top, config, ev, pool)
        except EstimationError as exc:
            if not through_given or upto is None:
                raise
            mode, failed = "through given", str(exc)
            result = search_through(route, given[: upto + 1], config, ev)
    t0 = time.process_time()
    ranked = tuple(rerank(result.candidates, ev))
    t1 = time.process_time()
    comparison = compare(ranked[0][0].states, given, ev, top)
    return BetaFound(result, ranked, comparison, t1 - t0, time.process_time() - t1, mode, failed)
