"""Lazy weighted A* over contact sets, from the start set to both hands on the top holds.

A queued entry is a move whose cost is not known yet; it is priced (static check of its new set,
then the optimal timing of the two-set move) only when it comes off the queue, so most generated
moves are never optimised. Priority = g + h for a priced move, g + c_min + h for one not priced yet,
with c_min the cheapest move priced so far and h = w * (height the hands still have to rise) *
(the lowest cost per metre of hand rise among the moves priced so far). h is not admissible in general
(a later move may be cheaper per metre), so the sequence found is the cheapest the search saw, not
a proven optimum; the search goes on after the first goal until the queue's best priority is no
better than the best goal or the time budget is spent (anytime).
"""

from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import dataclass

from pipeline.beta._config import BetaConfig
from pipeline.beta._moves import BetaState, goal_reached, neighbours
from pipeline.beta._physics import MoveCost, MoveEvaluator
from pipeline.errors import EstimationError
from pipeline.route import Route

__all__ = ["BetaResult", "search_beta"]


@dataclass(frozen=True)
class BetaResult:
    """The cheapest sequence found: its states, per-move costs, and what the search spent."""

    states: tuple[BetaState, ...]
    moves: tuple[MoveCost, ...]
    wall_s: float
    n_moves_priced: int
    n_states_checked: int
    n_expanded: int
    first_goal_s: float  # when the search first reached the top, s
    best_goal_s: float  # when it reached the top by the sequence returned, s
    complete: bool  # the queue was exhausted or its best priority reached the best goal within the budget

    @property
    def total_cost(self) -> float:
        return float(sum(m.cost for m in self.moves))


def _togo(state: BetaState, heights: dict[str, float], top_y: float) -> float:
    """Metres the hands still have to rise to the (lower) top hold; a free hand counts as its mate."""
    ys = [heights[h] for h in state.holds[2:] if h is not None]
    per_hand = [max(0.0, top_y - heights[h]) if h is not None else None for h in state.holds[2:]]
    fill = max(0.0, top_y - max(ys)) if ys else 0.0
    return sum(fill if d is None else d for d in per_hand)


def search_beta(route: Route, start: BetaState, top: tuple[str, str], config: BetaConfig,
                evaluator: MoveEvaluator | None = None) -> BetaResult:  # fmt: skip
    """The cheapest sequence of contact sets from ``start`` to both hands on ``top`` found in
    ``config.budget_s``.

    Raises
    ------
    EstimationError
        When the start set is not statically feasible or no goal set was reached in the budget.
    """
    ev = evaluator or MoveEvaluator(route, config)
    t0 = time.perf_counter()
    if not ev.feasible(start):
        raise EstimationError(f"{route.name!r}: the start set ({start.describe()}) is out of reach or not static")
    heights = {h.id: h.position[1] for h in route.holds}
    top_y = min(heights[t] for t in top)
    per_metre = [float("inf")]  # lowest cost per metre of hand rise seen
    cheapest = [0.0]  # lowest cost of a move priced so far: the estimate of a move not priced yet

    def h(state: BetaState) -> float:
        rate = per_metre[0]
        return 0.0 if rate == float("inf") else config.heuristic_weight * rate * _togo(state, heights, top_y)

    tie = itertools.count()
    # entries: (priority, tie, g, state, parent, priced)
    queue: list = [(h(start), next(tie), 0.0, start, None, True)]
    parent: dict[BetaState, tuple[BetaState | None, MoveCost | None]] = {}
    best_g: dict[BetaState, float] = {start: 0.0}
    goal, goal_g, n_expanded, complete = None, float("inf"), 0, False
    found_at: list[float] = []
    while queue:
        if time.perf_counter() - t0 > config.budget_s:
            break
        f, _, g, state, prev, priced = heapq.heappop(queue)
        if f >= goal_g:
            complete = True
            break
        if not priced:  # price the move prev -> state now that it is the most promising
            if not ev.feasible(state):
                continue
            cost = ev.move(prev, state)
            if cost is None:
                continue
            rise = _togo(prev, heights, top_y) - _togo(state, heights, top_y)
            if rise > 1e-6:
                per_metre[0] = min(per_metre[0], cost.cost / rise)
            cheapest[0] = cost.cost if cheapest[0] == 0.0 else min(cheapest[0], cost.cost)
            g = g + cost.cost
            if g < best_g.get(state, float("inf")):
                best_g[state] = g
                parent[state] = (prev, cost)
                heapq.heappush(queue, (g + h(state), next(tie), g, state, None, True))
            continue
        if g > best_g[state]:
            continue  # a cheaper way here was found after this entry was queued
        if goal_reached(state, top):
            if g < goal_g:
                goal, goal_g = state, g
                found_at.append(time.perf_counter() - t0)
            continue
        n_expanded += 1
        for nxt in neighbours(state, route, config):
            if g < best_g.get(nxt, float("inf")):
                heapq.heappush(queue, (g + cheapest[0] + h(nxt), next(tie), g, nxt, state, False))
    else:
        complete = True
    if goal is None:
        raise EstimationError(
            f"{route.name!r}: no sequence of statically feasible sets from the start to both hands on "
            f"{list(top)} found in {config.budget_s:.0f} s ({ev.n_moves} moves priced); raise the budget or "
            "check that the top is within reach"
        )
    states, moves = [goal], []
    while (link := parent.get(states[-1])) is not None:
        states.append(link[0])
        moves.append(link[1])
    states.reverse()
    moves.reverse()
    return BetaResult(tuple(states), tuple(moves), time.perf_counter() - t0, ev.n_moves, ev.n_static, n_expanded,
                      found_at[0], found_at[-1], complete)  # fmt: skip
