"""The segments of a tall route: each segment keeps several ends, so an end from which the route does
not go on is left for another. The moves are priced by a table (the search's logic, not the physics)."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from pipeline.beta import BetaConfig, BetaState, search_beta
from pipeline.beta._astar import Rates
from pipeline.beta._physics import MoveCost
from pipeline.errors import EstimationError
from pipeline.route import load_route

ROUTES = Path(__file__).parents[2] / "fixtures" / "routes"
START = BetaState(("f1", "f2", "h1", "h2"))
INTO_TRAP = BetaState(("f1", "f2", "h1", "trap"))  # the left hand on the trap
TRAP = BetaState(("f1", "f2", "trap", "trap"))  # matched on it: the cheapest end of segment 1
TOP = ("h5", "h6")


class TableEvaluator:
    """Every set feasible but those with a hand on ``trap`` (other than the way in and ``TRAP`` itself),
    so from ``TRAP`` every move is out of reach; a move costs 1, one onto the trap 0.25."""

    def __init__(self) -> None:
        self.n_moves = self.n_static = 0
        self.checked: list[BetaState] = []

    def feasible(self, state: BetaState) -> bool:
        self.n_static += 1
        self.checked.append(state)
        return "trap" not in state.holds or state in (INTO_TRAP, TRAP)

    def move(self, a: BetaState, b: BetaState) -> MoveCost:
        self.n_moves += 1
        return MoveCost(0.25 if "trap" in b.holds else 1.0, 0.5)


@pytest.fixture(scope="module")
def ladder():
    return _ladder()


def _ladder():
    """A 3 m ladder: jugs in pairs every ~0.55 m, two footholds low (where the heuristic wants the feet
    in the first segment: 1.75 m below it), two higher, and a jug (the trap) between h3 and h4."""
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    like = {h.type: h for h in route.holds}
    spots = {
        "f1": ("foothold", (0.2, 0.6)),
        "f2": ("foothold", (-0.22, 0.6)),
        "f3": ("foothold", (0.2, 1.1)),
        "f4": ("foothold", (-0.2, 1.05)),
        "h1": ("jug", (0.25, 1.75)),
        "h2": ("jug", (-0.3, 1.8)),
        "h3": ("jug", (0.3, 2.3)),
        "h4": ("jug", (-0.3, 2.35)),
        "trap": ("jug", (0.0, 2.4)),
        "h5": ("jug", (0.3, 2.9)),
        "h6": ("jug", (-0.3, 2.95)),
    }
    holds = tuple(
        like[kind].model_copy(update={"id": name, "position": (x, y, 0.04)}) for name, (kind, (x, y)) in spots.items()
    )
    return route.model_copy(update={"holds": holds, "contact_sets": (START.contact_set(),)})


def _config(ends: int) -> BetaConfig:
    # segments of 0.5 m: the first ends with both hands 2.25 m up (h3, h4 or the trap), the second on the
    # top; the table's moves take microseconds, so the ends are bounded by their number, not by time; no
    # dynos: the table prices one-limb moves (a dyno would leap off the trap, which is not what is tested)
    return BetaConfig(
        segment_m=0.5, segment_ends=ends, candidate_slack=10.0, candidate_time=1e6, budget_s=30.0, dynos=False
    )


def test_the_cheapest_end_of_a_segment_is_a_dead_end_and_the_search_goes_on_from_another(ladder):
    with pytest.raises(EstimationError, match="both hands on"):
        search_beta(ladder, START, TOP, _config(1), TableEvaluator())  # the cheapest end only: stuck on the trap
    ev = TableEvaluator()
    result = search_beta(ladder, START, TOP, _config(3), ev)
    assert result.segments == 2
    assert result.states[0] == START and sorted(result.states[-1].holds[2:]) == sorted(TOP)
    assert "trap" not in {h for s in result.states for h in s.holds}
    # the trap's end was tried: the sets one move from it were checked, and every one is out of reach
    left_trap = [s for s in ev.checked if "trap" in s.holds and s not in (INTO_TRAP, TRAP)]
    assert left_trap and not any(ev.feasible(s) for s in left_trap)
    assert len(result.moves) == len(result.states) - 1
    assert result.total_cost == pytest.approx(float(len(result.moves)))
    for a, b in zip(result.states, result.states[1:], strict=False):  # one limb a move, the path unbroken
        assert sum(x != y for x, y in zip(a.holds, b.holds, strict=True)) == 1


def test_in_segments_the_rates_are_a_quantile_of_the_moves_priced_not_their_lowest():
    lowest, median = Rates(), Rates(quantile=0.5)
    for cost, rise in ((1e5, 0.5), (3e5, 0.5), (4e5, 0.5)):  # hand moves up: 2e5, 6e5 and 8e5 per metre
        for rates in (lowest, median):
            rates.learn((1.0, 0.4), (1.0 - rise, 0.4), cost)
    median.learn((1.0, 0.4), (1.0, 0.4), 5e4)  # a move without progress: a cost, no rate
    assert lowest.per_metre == pytest.approx((2e5, math.inf)) and lowest.cheapest == 1e5
    assert median.per_metre == pytest.approx((6e5, math.inf))
    assert median.cheapest == pytest.approx(2e5)  # the median of 5e4, 1e5, 3e5 and 4e5


def test_a_segment_end_may_ask_for_the_feet_too(ladder):
    from pipeline.beta._search import _hands_at

    heights = {h.id: h.position[1] for h in ladder.holds}
    low_feet, high_feet = BetaState(("f1", "f2", "h3", "h4")), BetaState(("f3", "f4", "h3", "h4"))
    assert _hands_at(2.25, heights)(low_feet) and _hands_at(2.25, heights)(high_feet)  # feet anywhere
    assert not _hands_at(2.4, heights)(high_feet)  # h3 is at 2.3 m
    # feet at most 1.3 m below 2.25 m: f3 and f4 (1.1, 1.05 m) are, f1 and f2 (0.6 m) are not; a free foot is not
    assert _hands_at(2.25, heights, 1.3)(high_feet) and not _hands_at(2.25, heights, 1.3)(low_feet)
    assert not _hands_at(2.25, heights, 1.3)(BetaState((None, "f4", "h3", "h4")))
