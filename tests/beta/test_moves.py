"""The move generator and the cheap reach filter of the beta search."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.beta import BetaConfig, BetaState, goal_reached, neighbours, start_state, top_holds
from pipeline.beta._moves import reach_ok
from pipeline.errors import ConfigError
from pipeline.route import load_route

ROUTES = Path(__file__).parents[2] / "fixtures" / "routes"


@pytest.fixture(scope="module")
def deadpoint():
    return load_route(ROUTES / "boulder_deadpoint.yaml")


def _changed(a: BetaState, b: BetaState) -> list[int]:
    return [i for i in range(4) if a.holds[i] != b.holds[i]]


def test_each_move_changes_one_limb_and_keeps_the_rules(deadpoint):
    start = start_state(deadpoint)
    moves = [m for m in neighbours(start, deadpoint, BetaConfig()) if not m.via]  # the dynos: tests/beta/test_dyno.py
    types = {h.id: h.type for h in deadpoint.holds}
    assert moves and len(set(moves)) == len(moves)
    for m in moves:
        assert len(_changed(start, m)) == 1
        assert all(types[h] != "foothold" for h in m.holds[2:] if h is not None)  # hands never on footholds
        feet = {h for h in m.holds[:2] if h is not None}
        hands = {h for h in m.holds[2:] if h is not None}
        assert not feet & hands  # a hand and a foot never share a hold
        assert m.n_contacts >= 3
    assert BetaState(("f1", "f2", "h2", "h2")) in moves  # the right hand matches onto the left's hold
    assert BetaState(("f1", "f2", None, "h2")) in moves  # letting go is a move
    assert BetaState(("f1", "f2", "h4", "h2")) in moves  # a direct hand move


def test_a_foot_on_a_hand_hold_may_hook_it_and_min_contacts_holds():
    heel_hook = load_route(ROUTES / "boulder_heel_hook.yaml")
    three = BetaState((None, "f2", "h1", "h2"))
    moves = [m for m in neighbours(three, heel_hook, BetaConfig()) if not m.via]
    assert BetaState(("hk", "f2", "h1", "h2"), ("RF",)) in moves  # the fixture's heel hook
    assert BetaState(("hk", "f2", "h1", "h2")) in moves  # or standing on the jug
    assert BetaState(("f3", "f2", "h1", "h2"), ("RF",)) not in moves  # a foothold is never hooked
    assert BetaState(("f3", "f2", "h1", "h2")) in moves
    assert all(m.n_contacts >= 3 for m in moves)  # from three contacts no other limb lets go
    assert not any(m.holds[1] is None or m.holds[2] is None for m in moves)


def test_reach_filter_drops_a_hold_far_away(deadpoint):
    positions = {h.id: np.asarray(h.position, float) for h in deadpoint.holds}
    cfg = BetaConfig()
    assert reach_ok(start_state(deadpoint), positions, 1.75, cfg)
    positions["h3"] = np.array([3.0, 2.15, 0.05])
    assert not reach_ok(BetaState(("f1", "f2", "h3", "h2")), positions, 1.75, cfg)


def test_goal_and_top(deadpoint):
    top = top_holds(deadpoint)
    assert top == ("h3", "h4")
    assert goal_reached(BetaState(("f1", "f2", "h4", "h3")), top)  # either hand on either top hold
    assert not goal_reached(BetaState(("f1", "f2", None, "h3")), top)
    assert top_holds(deadpoint, "h4") == ("h4", "h4")
    with pytest.raises(ConfigError, match="nope"):
        top_holds(deadpoint, "nope")


def test_height_to_go_counts_both_hands_a_free_limb_as_its_mate_and_feet_left_far_below(deadpoint):
    from pipeline.beta._astar import learn_rates as _learn_rates
    from pipeline.beta._search import _togo

    heights = {h.id: h.position[1] for h in deadpoint.holds}
    top_y = 2.15  # h3, the lower top hold
    start = BetaState(("f1", "f2", "h1", "h2"))
    assert _togo(start, heights, top_y, 1.75) == pytest.approx((0.40 + 0.35, 0.0))  # feet within 1.75 m of it
    assert _togo(BetaState(("f1", "f2", None, "h2")), heights, top_y, 1.75) == pytest.approx((0.35 + 0.35, 0.0))
    assert _togo(BetaState(("f1", "f2", "h4", "h3")), heights, top_y, 1.75) == (0.0, 0.0)  # above the top: there
    # a foot has to come up to 1.2 m below the top: f1 at 0.55 m by 0.40, f2 at 0.45 m by 0.50
    assert _togo(start, heights, top_y, 1.2) == pytest.approx((0.75, 0.40 + 0.50))
    assert _togo(BetaState((None, "f2", "h1", "h2")), heights, top_y, 1.2) == pytest.approx((0.75, 0.50 + 0.50))
    # a hand move up teaches the hands' cost per metre, a foot move up the feet's; a mixed one neither
    inf = float("inf")
    assert _learn_rates((inf, inf), (0.75, 0.9), (0.25, 0.9), 1e5) == pytest.approx((2e5, inf))
    assert _learn_rates((2e5, inf), (0.75, 0.9), (0.75, 0.4), 2e4) == pytest.approx((2e5, 4e4))
    assert _learn_rates((2e5, 4e4), (0.75, 0.9), (0.5, 1.0), 1.0) == (2e5, 4e4)


def test_the_reach_filter_keeps_every_set_of_the_fixtures_own_betas():
    # the filter is there to skip the IK on sets far out of reach, never to drop one a climber makes:
    # vertical_44's own beta stretches a hand and a foot to 1.376 x the climber's height
    for path in sorted(ROUTES.glob("*.yaml")):
        route = load_route(path)
        positions = {h.id: np.asarray(h.position, float) for h in route.holds}
        for cs in route.contact_sets:
            state = BetaState.of(cs)
            assert reach_ok(state, positions, route.climber.height_m, BetaConfig()), (path.name, state.describe())
