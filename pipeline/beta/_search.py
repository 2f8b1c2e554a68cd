"""Lazy weighted A* over contact sets, from the start set to both hands on the top holds, in
segments of hand rise on a tall route.

A queued entry is a move whose cost is not known yet; it is priced (static check of its new set,
then the optimal timing of the two-set move) only when it comes off the queue, so most generated
moves are never optimised. Priority = g + h for a priced move, g + c_min + h for one not priced yet,
with c_min the cheapest move priced so far and h = w * (metres the limbs still have to rise: each hand
to the top, each foot to ``foot_gap`` x the climber's height below it) * (the lowest cost per metre of
that rise among the moves priced so far). h is not admissible in general
(a later move may be cheaper per metre), so the sequence found is the cheapest the search saw, not
a proven optimum.

After the first goal the search goes on and keeps every goal it reaches (a distinct path; a set is
expanded at most ``paths_per_set`` times, so with more than one it also finds other ways through
the same sets) until it has ``candidates`` goals, the queue's best priority passes the cheapest
goal by ``candidate_slack``, or the budget is spent. The candidates are re-ranked by the whole-route
cost elsewhere (``pipeline.beta._compare.rerank``): the sum of the moves priced apart is the
search's additive, cacheable proxy for it.

A route whose top is more than ``segment_m`` above the start hands is searched in segments: the goal
of segment k is both hands on holds at least k * ``segment_m`` above the start's lower hand, and the
next segment starts from the cheapest goal of the one before; the last segment's goal is the top.
Each segment is a boulder-sized search, so the search reaches the top of a 10 m route; the price is
that a segment's end is chosen without seeing the rest of the route.
"""

from __future__ import annotations

import heapq
import itertools
import logging
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from pipeline.beta._config import BetaConfig
from pipeline.beta._moves import BetaState, goal_reached, neighbours
from pipeline.beta._physics import MoveCost, MoveEvaluator
from pipeline.beta._pool import PricingPool
from pipeline.errors import EstimationError
from pipeline.route import Route

_log = logging.getLogger(__name__)
#: The search's clock: this process's CPU time, so that a budget buys the same search on a loaded
#: machine as on a quiet one (the wall time is recorded beside it).
_clock = time.process_time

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


@dataclass(frozen=True)
class _Node:
    """One path of the search, as a linked list back to its segment's start."""

    state: BetaState
    g: float
    parent: _Node | None = None
    move: MoveCost | None = None

    def path(self) -> tuple[tuple[BetaState, ...], tuple[MoveCost, ...]]:
        states, moves, node = [], [], self
        while node is not None:
            states.append(node.state)
            if node.move is not None:
                moves.append(node.move)
            node = node.parent
        return tuple(reversed(states)), tuple(reversed(moves))

    def visits(self, state: BetaState) -> bool:
        node = self
        while node is not None:
            if node.state == state:
                return True
            node = node.parent
        return False


@dataclass
class _Rates:
    """What the moves priced so far say, shared by the segments: the estimates of h and c_min."""

    # lowest cost per metre of progress, per part of the metres to go (hands, feet; or one distance)
    per_metre: tuple[float, ...] = (math.inf, math.inf)
    cheapest: float = 0.0  # lowest cost of one move (0 until one is priced)
    n_expanded: int = 0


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
    rates = _Rates()
    head: tuple[tuple[BetaState, ...], tuple[MoveCost, ...]] = ((start,), ())
    within = True
    gap = config.foot_gap * route.climber.height_m
    # a tall route's segments are searched greedier: each has a top of its own, the route's end is beyond
    weight = config.heuristic_weight if not steps else config.segment_heuristic_weight
    config = config.model_copy(update={"heuristic_weight": weight})
    for k, y in enumerate([*steps, top_y]):
        last = k == len(steps)
        goal = _Goal(
            (lambda s: goal_reached(s, top)) if last else _hands_at(y, heights),
            lambda s, y=y: _togo(s, heights, y, gap),
        )
        # a segment may use the budget left until the top is found, but looks for more candidates only
        # in its share of what is left (the segments still to come need theirs)
        share = _clock() + (deadline - _clock()) / (len(steps) + 1 - k)
        goals, done = _astar(route, head[0][-1], goal, config, ev, rates, t0, deadline, share,
                             config.candidates if last else 1, pool=pool)  # fmt: skip
        within &= done
        if not goals:
            where = f"both hands on {list(top)}" if last else f"both hands {y:.2f} m up (segment {k + 1})"
            raise EstimationError(
                f"{route.name!r}: no sequence of statically feasible sets from the start to {where} found in "
                f"{config.budget_s:.0f} s ({ev.n_moves} moves priced); raise the budget or check that the top "
                "is within reach"
            )
        _log.info("segment %d/%d (to %.2f m) reached at %.1f s, %d moves priced", k + 1, len(steps) + 1, y,
                  goals[0][1], ev.n_moves)  # fmt: skip
        if not last:
            states, moves = goals[0][0].path()
            head = (head[0] + states[1:], head[1] + moves)
    found = sorted(((Candidate(head[0] + s[1:], head[1] + m), t) for (s, m), t in ((g.path(), t) for g, t in goals)),
                   key=lambda ct: ct[0].total_cost)  # fmt: skip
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
    rates, within = _Rates(), True
    states, moves = [given[0]], []
    for k, (i, j) in enumerate(itertools.pairwise(marks)):
        a, b = given[i], given[j]
        share = _clock() + (deadline - _clock()) / (len(marks) - 1 - k)
        goal = _Goal(lambda s, b=b: s == b, lambda s, b=b: _distance(s, b, positions))
        goals, done = _astar(route, a, goal, config, ev, rates, t0, share, share, 1, extra=extra,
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


def _given_path(states: Sequence[BetaState], ev: MoveEvaluator) -> _Node | None:
    """The path by the given moves through ``states`` (None: one of them is out of reach)."""
    node = _Node(states[0], 0.0)
    for b in states[1:]:
        cost = ev.move(node.state, b)
        if cost is None:
            return None
        node = _Node(b, node.g + cost.cost, node, cost)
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


def _hands_at(y: float, heights: dict[str, float]) -> Callable[[BetaState], bool]:
    def reached(state: BetaState) -> bool:
        hands = state.holds[2:]
        return None not in hands and min(heights[h] for h in hands) >= y - 1e-9

    return reached


@dataclass(frozen=True)
class _Goal:
    """What ends a segment, and the metres still to go to it (the heuristic's measure of progress)."""

    reached: Callable[[BetaState], bool]
    togo: Callable[[BetaState], tuple[float, ...]]


def _astar(route: Route, start: BetaState, goal: _Goal, config: BetaConfig, ev: MoveEvaluator, rates: _Rates,
           t0: float, deadline: float, share: float, n_goals: int,
           extra: Mapping[BetaState, Sequence[BetaState]] | None = None, pool: PricingPool | None = None,
           incumbent: _Node | None = None) -> tuple[list[tuple[_Node, float]], bool]:  # fmt: skip
    """One lazy A* from ``start`` until ``goal``: the goals kept, each with when it was found (s since
    ``t0``), in the order found, and whether it ended before ``deadline`` (its queue exhausted, its best
    priority past the goals kept, its candidates found, or its ``share`` of time for them spent).
    ``pool``: moves priced a batch at a time on Dask workers. ``extra``: moves out of a set beyond the
    one-limb moves (a run's observed move, which may change several limbs at once). When the clock
    stops it before a goal came off the queue, the cheapest goal priced so far is returned; ``incumbent``:
    a path to the goal known beforehand (the given moves), returned unless a cheaper one is found."""
    togo, is_goal, extra = goal.togo, goal.reached, extra or {}

    def h(state: BetaState) -> float:
        parts = zip(rates.per_metre, togo(state), strict=False)
        return config.heuristic_weight * sum(rate * m for rate, m in parts if rate < math.inf)

    tie = itertools.count()
    # entries: (priority, tie, g, state, node, priced): a priced entry's node is its own path, an
    # unpriced one's the path it extends
    queue: list = [(h(start), next(tie), 0.0, start, _Node(start, 0.0), True)]
    expanded: dict[BetaState, int] = {}
    # with one path per set (plain A*), a path no cheaper than the best priced one to its set is dropped
    best_g: dict[BetaState, float] = {start: 0.0}
    single = config.paths_per_set == 1
    goals: list[tuple[_Node, float]] = []
    # the cheapest goal's g x (1 + slack), or the incumbent's g: past it, no goal worth keeping is left
    bound = math.inf if incumbent is None else incumbent.g
    begun = _clock()
    priced_goal = incumbent  # the cheapest goal priced, if none has come off the queue yet
    while queue:
        now = _clock()
        if goals and now > share:
            return goals, True
        if now > deadline:
            return goals or ([(priced_goal, now - t0)] if priced_goal else []), False
        f, _, g, state, node, priced = heapq.heappop(queue)
        if f >= bound:
            return goals or ([(priced_goal, now - t0)] if priced_goal else []), True
        if _dropped(state, g, priced, single, best_g, expanded, config.paths_per_set):
            continue
        if not priced:  # price the move node.state -> state now that it is the most promising
            if pool is not None:  # and, side by side on the workers, the next unpriced moves in the queue
                batch = [(node.state, state)]
                waiting = (
                    e
                    for e in queue
                    if not e[5]
                    and e[3] != state
                    and not _dropped(e[3], e[2], False, single, best_g, expanded, config.paths_per_set)
                )
                ahead = heapq.nsmallest(pool.size - 1, waiting)  # fmt: skip
                batch += [(e[4].state, e[3]) for e in ahead]
                pool.prefetch(batch)
            if not ev.feasible(state):
                continue
            cost = ev.move(node.state, state)
            if cost is None:
                continue
            rates.per_metre = _learn_rates(rates.per_metre, togo(node.state), togo(state), cost.cost)
            rates.cheapest = cost.cost if rates.cheapest == 0.0 else min(rates.cheapest, cost.cost)
            child = _Node(state, g + cost.cost, node, cost)
            if single and child.g >= best_g.get(state, math.inf):
                continue
            best_g[state] = min(child.g, best_g.get(state, math.inf))
            if is_goal(state) and (priced_goal is None or child.g < priced_goal.g):
                priced_goal = child
            heapq.heappush(queue, (child.g + h(state), next(tie), child.g, state, child, True))
            continue
        expanded[state] = expanded.get(state, 0) + 1
        if is_goal(state):
            now = _clock()
            if not goals:  # look for more candidates only a fraction of the time the first one took
                share = min(share, now + config.candidate_time * (now - begun))
            goals.append((node, now - t0))
            bound = min(bound, g * (1.0 + config.candidate_slack))
            if len(goals) >= n_goals:
                return goals, True
            continue
        rates.n_expanded += 1
        for nxt in itertools.chain(neighbours(state, route, config), extra.get(state, ())):
            if not _dropped(nxt, g, False, single, best_g, expanded, config.paths_per_set) and not node.visits(nxt):
                heapq.heappush(queue, (g + rates.cheapest + h(nxt), next(tie), g, nxt, node, False))
    return goals or ([(priced_goal, _clock() - t0)] if priced_goal else []), True


def _learn_rates(rates: tuple[float, ...], before: tuple[float, ...], after: tuple[float, ...],
                 cost: float) -> tuple[float, ...]:  # fmt: skip
    """The lowest cost per metre of each part of the progress, with a move of ``cost`` that made
    progress in one part alone, losing none in another (a hand move up for the hands, a foot move up
    for the feet)."""
    rise = [b - a for b, a in zip(before, after, strict=True)]
    moved = [k for k, r in enumerate(rise) if r > 1e-6]
    if len(moved) != 1 or min(rise) < -1e-6:
        return rates
    out = list(rates)
    out[moved[0]] = min(out[moved[0]], cost / rise[moved[0]])
    return tuple(out)


def _dropped(state: BetaState, g: float, priced: bool, single: bool, best_g: dict[BetaState, float],
             expanded: dict[BetaState, int], paths_per_set: int) -> bool:  # fmt: skip
    """Whether a queue entry can go without pricing or expanding it. One path per set: a cheaper path
    to its set is known (an unpriced move's g is its parent's, and every move costs more than 0); more:
    its set was expanded as many times as paths are kept."""
    if single:
        known = best_g.get(state, math.inf)
        return g > known if priced else g >= known
    return expanded.get(state, 0) >= paths_per_set
