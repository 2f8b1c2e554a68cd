"""The lazy weighted A* of the beta search: one segment, from a set to a goal.

A queued entry is a move whose cost is not known yet; it is priced (static check of its new set,
then the optimal timing of the two-set move) only when it comes off the queue, so most generated
moves are never optimised. Priority = g + h for a priced move, g + c_min + h for one not priced yet,
with c_min the cheapest move priced so far and h = w * (metres the limbs still have to rise: each hand
to the top, each foot to ``foot_gap`` x the climber's height below it) * (the lowest cost per metre of
that rise among the moves priced so far); with ``Rates.quantile`` above 0 (a tall route's segments),
that quantile of the costs and of the costs per metre instead of their lowest. h is not admissible in
general (a later move may be cheaper per metre), so the sequence found is the cheapest the search
saw, not a proven optimum. The search may start from several paths (the ends of the segment before).

After the first goal the search goes on and keeps every goal it reaches (a distinct path; a set is
expanded at most ``paths_per_set`` times, so with more than one it also finds other ways through
the same sets) until it has ``candidates`` goals, the queue's best priority passes the cheapest
goal by ``candidate_slack``, or the budget is spent.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from pipeline.beta._config import BetaConfig
from pipeline.beta._moves import BetaState, neighbours
from pipeline.beta._physics import MoveCost, MoveEvaluator
from pipeline.beta._pool import PricingPool
from pipeline.route import Route

#: The search's clock: this process's CPU time, so that a budget buys the same search on a loaded
#: machine as on a quiet one (the wall time is recorded beside it).
search_clock = time.process_time

__all__ = ["Goal", "Node", "Rates", "lazy_astar", "learn_rates", "search_clock"]


@dataclass(frozen=True)
class Node:
    """One path of the search, as a linked list back to its segment's start."""

    state: BetaState
    g: float
    parent: Node | None = None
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
class Rates:
    """What the moves priced so far say, shared by the segments: the estimates of h and c_min.

    ``quantile`` 0: the lowest cost per metre and the lowest cost of a move (an optimistic h and c_min);
    above 0: that quantile of them (a calibrated, greedier estimate, for the segments of a tall route)."""

    # cost per metre of progress, per part of the metres to go (hands, feet; or one distance)
    per_metre: tuple[float, ...] = (math.inf, math.inf)
    cheapest: float = 0.0  # cost of one move: the lowest, or its quantile (0 until one is priced)
    n_expanded: int = 0
    cheapest_dyno: float = 0.0  # the lowest cost among dynos (a state with a ``via``): dearer as a rule
    quantile: float = 0.0
    _per_metre_seen: list[list[float]] = field(default_factory=lambda: [[], []])
    _costs_seen: list[float] = field(default_factory=list)

    def cheapest_into(self, state: BetaState) -> float:
        """The unpriced move into ``state`` is estimated at the cheapest priced move of its kind."""
        return self.cheapest_dyno if state.via else self.cheapest

    def learn(
        self, before: tuple[float, ...], after: tuple[float, ...], cost: float, state: BetaState | None = None
    ) -> None:
        """Take in a move of ``cost`` (into ``state``) from a set ``before`` metres to go to one ``after`` to go."""
        dyno = state is not None and bool(state.via)
        if dyno:  # a dyno prices the unpriced dynos, and only them
            self.cheapest_dyno = cost if self.cheapest_dyno == 0.0 else min(self.cheapest_dyno, cost)
        lowest = learn_rates(self.per_metre if self.quantile == 0.0 else (math.inf,) * len(before), before,
                             after, cost)  # fmt: skip
        if self.quantile == 0.0:
            self.per_metre = lowest
            if not dyno:
                self.cheapest = cost if self.cheapest == 0.0 else min(self.cheapest, cost)
            return
        while len(self._per_metre_seen) < len(before):
            self._per_metre_seen.append([])
        for k, rate in enumerate(lowest):
            if rate < math.inf:
                self._per_metre_seen[k].append(rate)
        self.per_metre = tuple(
            float(np.quantile(seen, self.quantile)) if seen else math.inf for seen in self._per_metre_seen
        )
        if not dyno:
            self._costs_seen.append(cost)
            self.cheapest = float(np.quantile(self._costs_seen, self.quantile))


@dataclass(frozen=True)
class Goal:
    """What ends a segment, and the metres still to go to it (the heuristic's measure of progress)."""

    reached: Callable[[BetaState], bool]
    togo: Callable[[BetaState], tuple[float, ...]]


def lazy_astar(route: Route, start: BetaState | Sequence[Node], goal: Goal, config: BetaConfig, ev: MoveEvaluator,
           rates: Rates, t0: float, deadline: float, share: float, n_goals: int,
           extra: Mapping[BetaState, Sequence[BetaState]] | None = None, pool: PricingPool | None = None,
           incumbent: Node | None = None) -> tuple[list[tuple[Node, float]], bool]:  # fmt: skip
    """One lazy A* from ``start`` (a set, or the ends of the segment before: paths, each queued at its own cost, so
    the search goes on from whichever continues cheapest) until ``goal``: the goals kept, each with when it was
    found (s since ``t0``), in the order found, and whether it ended before ``deadline`` (its queue exhausted,
    its best priority past the goals kept, its candidates found, or its ``share`` of time for them spent).
    ``pool``: moves priced a batch at a time on Dask workers. ``extra``: moves out of a set beyond the one-limb
    moves (a run's observed move, which may change several limbs at once). When the clock stops it before a goal
    came off the queue, the cheapest goal priced so far is returned; ``incumbent``: a path to the goal known
    beforehand (the given moves), returned unless a cheaper one is found."""
    togo, is_goal, extra = goal.togo, goal.reached, extra or {}

    def h(state: BetaState) -> float:
        parts = zip(rates.per_metre, togo(state), strict=False)
        return config.heuristic_weight * sum(rate * m for rate, m in parts if rate < math.inf)

    tie = itertools.count()
    seeds = [Node(start, 0.0)] if isinstance(start, BetaState) else list(start)
    # entries: (priority, tie, g, state, node, priced): a priced entry's node is its own path, an
    # unpriced one's the path it extends
    queue: list = [(n.g + h(n.state), next(tie), n.g, n.state, n, True) for n in seeds]
    heapq.heapify(queue)
    expanded: dict[BetaState, int] = {}
    # with one path per set (plain A*), a path no cheaper than the best priced one to its set is dropped
    best_g: dict[BetaState, float] = {}
    for n in seeds:
        best_g[n.state] = min(n.g, best_g.get(n.state, math.inf))
    base = min(n.g for n in seeds)  # the candidates' slack is on this search's part of their cost
    single = config.paths_per_set == 1
    goals: list[tuple[Node, float]] = []
    # the cheapest goal's g x (1 + slack), or the incumbent's g: past it, no goal worth keeping is left
    bound = math.inf if incumbent is None else incumbent.g
    begun = search_clock()
    priced_goal = incumbent  # the cheapest goal priced, if none has come off the queue yet
    while queue:
        now = search_clock()
        if goals and now > share:
            return goals, True
        if now > deadline:
            return goals or ([(priced_goal, now - t0)] if priced_goal else []), False
        f, _, g, state, node, priced = heapq.heappop(queue)
        if f >= bound:
            return goals or ([(priced_goal, now - t0)] if priced_goal else []), True
        if _dropped(state, g, priced, single, best_g, expanded, config.paths_per_set):
            continue
        if not priced and state.via and (later := g + rates.cheapest_into(state) + h(state)) > f:
            heapq.heappush(queue, (later, next(tie), g, state, node, False))  # a dyno's estimate has risen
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
            rates.learn(togo(node.state), togo(state), cost.cost, state)
            child = Node(state, g + cost.cost, node, cost)
            if single and child.g >= best_g.get(state, math.inf):
                continue
            best_g[state] = min(child.g, best_g.get(state, math.inf))
            if is_goal(state) and (priced_goal is None or child.g < priced_goal.g):
                priced_goal = child
            heapq.heappush(queue, (child.g + h(state), next(tie), child.g, state, child, True))
            continue
        expanded[state] = expanded.get(state, 0) + 1
        if is_goal(state):
            now = search_clock()
            if not goals:  # look for more candidates only a fraction of the time the first one took
                share = min(share, now + config.candidate_time * (now - begun))
            goals.append((node, now - t0))
            bound = min(bound, g + (g - base) * config.candidate_slack)
            if len(goals) >= n_goals:
                return goals, True
            continue
        rates.n_expanded += 1
        for nxt in itertools.chain(neighbours(state, route, config), extra.get(state, ())):
            if not _dropped(nxt, g, False, single, best_g, expanded, config.paths_per_set) and not node.visits(nxt):
                heapq.heappush(queue, (g + rates.cheapest_into(nxt) + h(nxt), next(tie), g, nxt, node, False))
    return goals or ([(priced_goal, search_clock() - t0)] if priced_goal else []), True


def learn_rates(rates: tuple[float, ...], before: tuple[float, ...], after: tuple[float, ...],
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
