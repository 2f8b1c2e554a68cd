"""Re-ranking the search's candidates by the whole-route cost, and the segments of a tall route."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.beta import BetaConfig, BetaState, Candidate, MoveEvaluator, search_beta, start_state
from pipeline.beta._compare import rerank, sequence_cost
from pipeline.beta._physics import MoveCost
from pipeline.beta._search import search_through, segment_heights
from pipeline.route import load_route

ROUTES = Path(__file__).parents[2] / "fixtures" / "routes"
A, B, C, D = (BetaState(("f1", "f2", h, "h2")) for h in ("h1", "h3", "h4", "h5"))


class Whole:
    """Prices a sequence whole from a table (None: out of reach), moves at 1 each."""

    def __init__(self, table):
        self.table = table

    def whole(self, states):
        cost = self.table[tuple(states)]
        return None if cost is None else MoveCost(cost, 1.0)

    def move(self, a, b):
        return MoveCost(1.0, 0.1)


def _cand(states, *costs):
    return Candidate(tuple(states), tuple(MoveCost(c, 0.1) for c in costs))


def test_the_cheapest_whole_route_wins_over_the_cheapest_sum_of_moves():
    cheap_sum, cheap_whole, unreachable = _cand((A, B), 1.0), _cand((A, C, B), 2.0, 2.0), _cand((A, D, B), 1.0, 1.0)
    ev = Whole({(A, B): 9.0, (A, C, B): 5.0, (A, D, B): None})
    ranked = rerank([cheap_sum, unreachable, cheap_whole], ev)
    assert [c for c, _ in ranked] == [cheap_whole, cheap_sum, unreachable]
    assert ranked[0][1].cost == 5.0 and ranked[2][1] is None


def test_a_sequence_that_goes_on_after_the_top_is_optimised_up_to_it():
    top = ("h3", "h2")
    ev = Whole({(A, B, C): 7.0, (A, B): 3.0})
    seq = sequence_cost((A, B, C), ev, top=top)
    assert seq.whole.cost == 7.0 and seq.to_top.cost == 3.0 and seq.optimal_cost == 3.0
    assert sequence_cost((A, B), Whole({(A, B): 3.0}), top=top).to_top.cost == 3.0


def test_segments_every_so_many_metres_and_none_near_the_top():
    heights = {"f1": 0.3, "f2": 0.3, "h1": 1.0, "h2": 1.2}
    start = BetaState(("f1", "f2", "h1", "h2"))
    assert segment_heights(start, 5.0, heights, 1.2) == pytest.approx([2.2, 3.4])  # 4.6 is within 0.6 of 5
    assert segment_heights(start, 1.8, heights, 1.2) == []
    assert segment_heights(start, 5.0, heights, 0.0) == []


def test_a_search_in_segments_reaches_the_top_through_each_segment_height():
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    # hands at 1.75 and 1.8 m, the top both hands on h4 (2.35 m): the first segment ends with both
    # hands at least 2.0 m up (h3 or h4: no other hand hold is that high), the second with both on h4
    config = BetaConfig(segment_m=0.25, budget_s=55.0)
    ev = MoveEvaluator(route, config)
    result = search_beta(route, start_state(route), ("h4", "h4"), config, ev)
    assert result.segments == 2
    assert result.states[-1].holds[2:] == ("h4", "h4")
    assert len(result.moves) == len(result.states) - 1 and all(m.cost > 0 for m in result.moves)
    assert all(ev.feasible(s) for s in result.states)


def test_between_given_sets_the_search_is_never_dearer_than_the_given_move():
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    own = [BetaState.of(cs) for cs in route.contact_sets]
    a, b = own[0], own[3]  # the left foot to f3 and the right hand to h3: two limbs in one move
    config = BetaConfig(budget_s=30.0)
    ev = MoveEvaluator(route, config)
    result = search_through(route, (a, b), config, ev)
    found = result.candidates[0]
    assert found.states[0] == a and found.states[-1] == b
    direct = ev.move(a, b)
    assert direct is not None and found.total_cost <= direct.cost
    assert all(ev.feasible(s) for s in found.states[1:-1])  # every set in between is checked
    if found.states != (a, b):  # a cheaper way by one-limb moves: the given move is the other candidate
        assert [c.states for c in result.candidates] == [found.states, (a, b)]


def test_through_every_third_own_set_the_beta_passes_them_and_ends_on_the_top():
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    own = tuple(BetaState.of(cs) for cs in route.contact_sets)
    config = BetaConfig(budget_s=30.0)
    ev = MoveEvaluator(route, config)
    result = search_through(route, own, config, ev, stride=3)
    assert result.segments == 2  # own sets 1 -> 4 -> 7
    found = result.candidates[0].states
    assert found[0] == own[0] and own[3] in found and found[-1] == own[-1]
    assert found.index(own[3]) < len(found) - 1
    assert all(c.states[-1] == own[-1] for c in result.candidates)
