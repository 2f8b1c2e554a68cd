"""Dynamic moves of the beta search (``pipeline.beta._dyno``): a crouch, a flight and a catch as one move."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from pipeline.beta import BetaConfig, BetaState, MoveEvaluator, neighbours, search_beta, start_state, top_holds
from pipeline.beta._compare import rerank
from pipeline.beta._physics import route_of
from pipeline.cli import app
from pipeline.route import load_route

ROUTES = Path(__file__).parents[2] / "fixtures" / "routes"


@pytest.fixture(scope="module")
def dyno():
    return load_route(ROUTES / "boulder_dyno.yaml")


def _dynos(state, route, config=None):
    return [m for m in neighbours(state, route, config or BetaConfig()) if m.via]


def test_a_dyno_is_generated_with_a_crouch_a_flight_and_a_catch(dyno):
    start = start_state(dyno)
    move, straight = _dynos(start, dyno)  # the top is the one hand hold above the start's hands
    crouch, flight = move.via
    assert crouch.holds == ("f1", "f2", None, None) and crouch.com is None  # the launch's feet alone
    assert flight.n_contacts == 0 and flight.com is not None
    # the catch: both hands on the top, the feet on the holds nearest the default pose hanging from it
    assert move.holds == ("f4", "f5", "top", "top") and move.via == (crouch, flight)
    # mid-flight: halfway up from the crouch's CoM (on f1, f2: ~1.13 m) to the catch's (~2.08 m), and out
    # from the wall by the feet's push along their cone's axis (30 deg) over that rise
    y = flight.com[1]
    assert 1.5 < y < 1.7
    rise = y - 1.13
    assert flight.com[2] == pytest.approx(0.25 + np.tan(np.radians(30.0)) * rise, abs=0.03)
    assert "by a dyno: crouch, flight" in move.describe()
    # the same catch with the flight straight from the launch: its CoM from the launch's (~1.23 m up)
    (from_launch,) = straight.via
    assert straight.bare == move.bare and from_launch.n_contacts == 0
    assert 1.5 < from_launch.com[1] < y
    assert "by a dyno: flight" in straight.describe()
    assert not _dynos(start, dyno, BetaConfig(dynos=False))


def test_the_flight_comes_from_the_holds_not_from_the_routes_own_flight(dyno):
    sets = list(dyno.contact_sets)
    sets[4] = sets[4].model_copy(update={"com": (1.0, 0.5, 0.9)})  # the fixture's own flight hint, moved
    moved = dyno.model_copy(update={"contact_sets": tuple(sets)})
    assert _dynos(start_state(moved), moved) == _dynos(start_state(dyno), dyno)


def test_a_dyno_is_priced_as_one_move_on_its_sub_route(dyno):
    ev = MoveEvaluator(dyno, BetaConfig())
    start = start_state(dyno)
    move, straight = _dynos(start, dyno)
    sub = route_of(dyno, [start, move])  # the launch, the crouch, the flight, the catch
    assert [cs.holds() for cs in sub.contact_sets] == [start.holds, *(s.holds for s in move.via), move.holds]
    assert ev.feasible(move) and ev.feasible(move.bare)  # the catch is checked as a set, its way in aside
    cost = ev.move(start, move)
    assert cost is not None and cost.cost > 0 and len(cost.durations) == 3
    assert cost == ev.optimise([start, *move.via, move.bare])
    assert len(ev.move(start, straight).durations) == 2  # launch, flight, catch
    assert ev.n_static == 1  # the catch checked once for both ways into it
    # a move out of the catch starts there: the crouch and flight are the dyno's, not the next move's
    on = BetaState(("f4", "f5", "top", "h1"))
    assert route_of(dyno, [move, on]).n_keys == 2


def test_no_dyno_goes_down_or_to_a_hold_it_holds(dyno):
    high = BetaState(("f4", "f5", "top", "top"))
    assert not _dynos(high, dyno)  # nothing above the top
    for move in _dynos(BetaState(("f3", "f2", "h1", "h2")), dyno):
        assert move.holds[2:] == ("top", "top")


def test_the_cli_on_the_dyno_finds_a_flight_no_dearer_than_the_fixtures_up_to_the_top(tmp_path):
    result = CliRunner().invoke(app, ["beta", str(ROUTES / "boulder_dyno.yaml"), "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "beta.json").read_text())
    assert summary["search"]["cpu_s"] + summary["search"]["rerank_s"] <= 60.0
    found, given = summary["found"], summary["given"]
    assert found["optimal_cost"] <= given["optimal_cost"]  # both up to the first set with both hands on the top
    assert any(row["found_move"] and row["found_move"].startswith("dyno: ") for row in summary["moves"])
    sets = yaml.safe_load((tmp_path / "beta.yaml").read_text())["contact_sets"]
    flights = [cs for cs in sets if all(cs[limb] is None for limb in ("RF", "LF", "RH", "LH"))]
    assert flights and all(len(cs["com"]) == 3 for cs in flights)
    dyno_sets = [k for k, row in enumerate(summary["moves"]) if (row["found_move"] or "").startswith("dyno: ")]
    hints = [found["flights"][k + 1] for k in dyno_sets]  # the set each dyno reaches, its flight's CoM hint
    assert hints == [cs["com"] for cs in flights] and found["flights"][0] is None
    load_route(tmp_path / "beta.yaml")  # a valid route, as climbtime optimize reads it


def test_the_static_search_alone_finds_a_dearer_beta(dyno):
    config = BetaConfig(dynos=False, candidates=1)
    ev = MoveEvaluator(dyno, config)
    static = search_beta(dyno, start_state(dyno), top_holds(dyno), config, ev)
    assert not any(s.via for s in static.states)
    with_dynos = search_beta(dyno, start_state(dyno), top_holds(dyno), BetaConfig(candidates=1), ev)
    assert any(s.via for s in with_dynos.states)
    (static_whole,), (dyno_whole,) = ([w for _, w in rerank(r.candidates, ev)] for r in (static, with_dynos))
    assert dyno_whole.cost < static_whole.cost


def test_on_the_deadpoint_the_dynos_are_generated_but_hardly_priced():
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    start = start_state(route)
    assert len(_dynos(start, route)) == 6  # h3 and h4 (uncrossed) or a match on either, with a crouch or not
    config = BetaConfig(candidates=1)
    ev = MoveEvaluator(route, config)
    result = search_beta(route, start, top_holds(route), config, ev)
    assert not any(s.via for s in result.states)  # two static hand moves are far cheaper
    # the first dyno priced (~3e5) is the estimate of every other one: past the static goal (~1.5e5), so
    # the ones queued before it are queued again at that estimate instead of being priced
    priced = [b for (_, b) in ev._moves if b.via]
    assert 1 <= len(priced) <= 2
