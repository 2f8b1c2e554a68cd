"""The beta search: from the start set to both hands on the top holds, by the lazy A* of
``_astar.py`` (moves priced only when they come off the queue), in segments of hand rise on a tall
route; and the search through a given sequence of sets (``search_through``).

The search keeps several goals (candidates); they are re-ranked by the whole-route cost elsewhere
(``pipeline.beta._compare.rerank``): the sum of the moves priced apart is the search's additive,
cacheable proxy for it.

A route whose top is more than ``segment_m`` above the start hands is searched in segments: the goal
of segment k is both hands on holds at least k * ``segment_m`` above the start's lower hand (and,
with ``segment_feet_below``, both feet on holds no more than that below it), and the next segment
starts from every end the one before kept (up to ``segment_ends``), each at its cost, so an end from
which the route does not go on is left for another; the last segment's goal is the top. In segments
the heuristic's rates are a quantile of the moves priced (``segment_rate_quantile``), not their
lowest: each segment is then a directed, boulder-sized search, and the search reaches the top of a
10 m route; the price is that no segment sees the rest of the route.
"""

from __future__ import annotations

import itertools
import logging
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from pipeline.beta._astar import Goal, Node, Rates, lazy_astar
from pipeline.beta._astar import search_clock as _clock
from pipeline.beta._config import BetaConfig
from pipeline.beta._moves import BetaState, goal_reached
from pipeline.beta._physics import MoveCost, MoveEvaluator
from pipeline.beta._pool import PricingPool
from pipeline.errors import EstimationError
from pipeline.route import Route

_log = logging.getLogger(__name__)

__all__ = ["BetaResult", "Candidate", "search_beta", "search_through", "segment_heights"]


@dataclass(frozen=True)
class Candidate:
    """A sequence of sets from the start to the top with its per-move costs (priced apart)."""

    states: tuple[BetaState, ...]
    moves: tuple[MoveCost, ...]

    @property
    def total_cost(self) -> float:
        """The sum of the two-set move costs: the search's objective."""
        return float(sum(m.cost for m in self.moves))


@dataclass(frozen=True)
class BetaResult:
    """What the search found: its candidates (cheapest sum of moves first) and what it spent (times in
    CPU seconds of this process, but ``wall_s``)."""

    candidates: tuple[Candidate, ...]
    cpu_s: float
    n_moves_priced: int
    n_states_checked: int
    n_expanded: int
    first_goal_s: float  # when the search first reached the top, s
    best_goal_s: float  # when it reached the top by the cheapest candidate, s
    within_budget: bool  # no segment was stopped by the budget (they ended on their own or with their candidates)
    segments: int = 1
    wall_s: float = 0.0

    @property
    def states(self) -> tuple[BetaState, ...]:
        return self.candidates[0].states

    @property
    def moves(self) -> tuple[MoveCost, ...]:
        return self.candidates[0].moves

    @property
    def total_cost(self) -> float:
        return self.candidates[0].total_cost


def _togo(state: BetaState, heights: dict[str, float], top_y: float, foot_gap_m: float) -> tuple[float, float]:
    """Metres the hands and the feet still have to rise: each hand to the (lower) top hold (a free hand
    counts as its mate), and each foot to ``foot_gap_m`` below it (a free foot as its mate; feet free:
    nothing)."""

    def rise(pair: tuple[str | None, str | None], target: float) -> float:
        ys = [heights[h] for h in pair if h is not None]
        fill = max(0.0, target - max(ys)) if ys else 0.0
        return sum(fill if h is None else max(0.0, target - heights[h]) for h in pair)

    return rise(state.holds[2:], top_y), rise(state.holds[:2], top_y - foot_gap_m)


def segment_heights(start: BetaState, top_y: float, heights: dict[str, float], segment_m: float) -> list[float]:
    """The heights the lower hand must reach at the end of each segment but the last (whose goal is the
    top): every ``segment_m`` above the start's lower hand, none within half a segment of the top."""
    hands = [heights[h] for h in start.holds[2:] if h is not None]
    if segment_m <= 0 or not hands:
        return []
    base, out = min(hands), []
    while (y := base + segment_m * (len(out) + 1)) < top_y - 0.5 * segment_m:
        out.append(y)
    return out


def search_beta(route: Route, start: BetaState, top: tuple[str, str], config: BetaConfig,
                evaluator: MoveEvaluator | None = None, pool: PricingPool | None = None) -> BetaResult:  # fmt: skip
    """The cheapest sequences of contact sets from ``start`` to both hands on ``top`` found in
    ``config.budget_s`` (``pool``: its moves priced on Dask workers, a batch at a time).

    Raises
    ------
    EstimationError
        When the start set is not statically feasible or no goal set was reached in the budget.
    """
    ev = evaluator or MoveEvaluator(route, config)
    t0, wall0 = _clock(), time.perf_counter()
    deadline = t0 + config.budget_s
    if not ev.feasible(start):
        raise EstimationError(f"{route.name!r}: the start set ({start.describe()}) is out of reach or not static")
    heights = {h.id: h.position[1] for h in route.holds}
    top_y = min(heights[t] for t in top)
    steps = segment_heights(start, top_y, heights, config.segment_m)
    rates = Rates(quantile=config.segment_rate_quantile if steps else 0.0)
    within = True
    gap = config.foot_gap * route.climber.height_m
    below = None if config.segment_feet_below is None else config.segment_feet_below * route.climber.height_m
    # a tall route's segments weigh h on their own (their rates are a quantile of the moves, not the lowest)
    weight = config.heuristic_weight if not steps else config.segment_heuristic_weight
    config = config.model_copy(update={"heuristic_weight": weight})
    seeds: list[Node] = [Node(start, 0.0)]
    for k, y in enumerate([*steps, top_y]):
        last = k == len(steps)
        goal = Goal(
            (lambda s: goal_reached(s, top)) if last else _hands_at(y, heights, below),
            lambda s, y=y: _togo(s, heights, y, gap),
        )
        # a segment may use the budget left until the top is found, but looks for more candidates (or
        # ends) only in its share of what is left (the segments still to come need theirs)
        share = _clock() + (deadline - _clock()) / (len(steps) + 1 - k)
        goals, done = lazy_astar(route, seeds, goal, config, ev, rates, t0, deadline, share,
                             config.candidates if last else config.segment_ends, pool=pool)  # fmt: skip
        within &= done
        if not goals:
            feet = "" if below is None else f" and both feet {y - below:.2f} m up"
            where = f"both hands on {list(top)}" if last else f"both hands {y:.2f} m up{feet} (segment {k + 1})"
            raise EstimationError(
                f"{route.name!r}: no sequence of statically feasible sets from the start to {where} found in "
                f"{config.budget_s:.0f} s ({ev.n_moves} moves priced); raise the budget or check that the top "
                "is within reach"
            )
        _log.info("segment %d/%d (to %.2f m) reached at %.1f s, %d ends, %d moves priced", k + 1, len(steps) + 1,
                  y, goals[0][1], len(goals), ev.n_moves)  # fmt: skip
        # the next segment goes on from every end kept: each path carries the sets before it
        seeds = [g for g, _ in goals]
    found = sorted(((Candidate(*g.path()), t) for g, t in goals), key=lambda ct: ct[0].total_cost)
    return BetaResult(tuple(c for c, _ in found), _clock() - t0, ev.n_moves, ev.n_static, rates.n_expanded,
                      goals[0][1], found[0][1], within, len(steps) + 1, time.perf_counter() - wall0)  # fmt: skip


def search_through(route: Route, given: Sequence[BetaState], config: BetaConfig,
                   evaluator: MoveEvaluator | None = None, stride: int = 1) -> BetaResult:  # fmt: skip
    """The cheapest way found through every ``stride``-th set of ``given`` (a run's observed sets, or a
    route's own, up to the top), from each of them to the next: by the given moves (a run's may change
    several limbs at once) or by one-limb moves through other sets, in ``config.budget_s`` shared by
    the segments. Two candidates: these joined, and ``given`` itself, for re-ranking by the whole-route
    cost.

    Raises
    ------
    EstimationError
        When a waypoint is out of reach of the one before, by the given moves and by the search.
    """
    ev = evaluator or MoveEvaluator(route, config)
    t0, wall0 = _clock(), time.perf_counter()
    deadline = t0 + config.budget_s
    positions = {h.id: np.asarray(h.position, float) for h in route.holds}
    marks = sorted({*range(0, len(given), max(1, stride)), len(given) - 1})
    extra: dict[BetaState, list[BetaState]] = {}
    for a, b in itertools.pairwise(given):
        extra.setdefault(a, []).append(b)
    rates, within = Rates(), True
    states, moves = [given[0]], []
    for k, (i, j) in enumerate(itertools.pairwise(marks)):
        a, b = given[i], given[j]
        share = _clock() + (deadline - _clock()) / (len(marks) - 1 - k)
        goal = Goal(lambda s, b=b: s == b, lambda s, b=b: _distance(s, b, positions))
        goals, done = lazy_astar(route, a, goal, config, ev, rates, t0, share, share, 1, extra=extra,
                             incumbent=_given_path(given[i : j + 1], ev))  # fmt: skip
        within &= done
        if not goals:
            raise EstimationError(
                f"{route.name!r}: set {j + 1} ({b.describe()}) was not reached from set {i + 1} in "
                f"{config.budget_s:.0f} s, by the given moves or by one-limb moves: a keypose out of reach"
            )
        path, costs = goals[0][0].path()
        states += path[1:]
        moves += costs
    joined = Candidate(tuple(states), tuple(moves))
    cands = [joined]
    own = [ev.move(a, b) for a, b in itertools.pairwise(given)]
    if tuple(given) != joined.states and None not in own:
        cands.append(Candidate(tuple(given), tuple(own)))
    cpu = _clock() - t0
    return BetaResult(tuple(cands), cpu, ev.n_moves, ev.n_static, rates.n_expanded, cpu, cpu, within,
                      len(marks) - 1, time.perf_counter() - wall0)  # fmt: skip


def _given_path(states: Sequence[BetaState], ev: MoveEvaluator) -> Node | None:
    """The path by the given moves through ``states`` (None: one of them is out of reach)."""
    node = Node(states[0], 0.0)
    for b in states[1:]:
        cost = ev.move(node.state, b)
        if cost is None:
            return None
        node = Node(b, node.g + cost.cost, node, cost)
    return node


def _distance(state: BetaState, target: BetaState, positions: Mapping[str, np.ndarray]) -> tuple[float]:
    """Metres between two sets, limb by limb (a limb free in one only: 0.25 m, a guess at a move)."""
    total = 0.0
    for h, t in zip(state.holds, target.holds, strict=True):
        if h is not None and t is not None:
            total += float(np.linalg.norm(positions[h] - positions[t]))
        elif (h is None) != (t is None):
            total += 0.25
    return (total,)


def _hands_at(y: float, heights: dict[str, float], feet_below: float | None = None) -> Callable[[BetaState], bool]:
    """Both hands on holds at least ``y`` up (and, with ``feet_below``, both feet on holds at least
    ``y - feet_below`` up)."""

    def reached(state: BetaState) -> bool:
        hands, feet = state.holds[2:], state.holds[:2]
        if None in hands or min(heights[h] for h in hands) < y - 1e-9:
            return False
        return feet_below is None or (None not in feet and min(heights[f] for f in feet) >= y - feet_below - 1e-9)

    return reached
