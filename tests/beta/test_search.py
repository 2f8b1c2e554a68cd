"""The beta search on the fixture boulders, priced by the same cost function as the fixtures' own betas."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from pipeline.beta import BetaConfig, BetaState, MoveEvaluator, goal_reached, search_beta, start_state, top_holds
from pipeline.beta._compare import sequence_cost
from pipeline.cli import app
from pipeline.route import load_route

ROUTES = Path(__file__).parents[2] / "fixtures" / "routes"


def _given(route) -> tuple[BetaState, ...]:
    return tuple(BetaState.of(cs) for cs in route.contact_sets)


def test_cli_finds_a_beta_no_dearer_than_the_fixtures_within_60_s(tmp_path):
    result = CliRunner().invoke(app, ["beta", str(ROUTES / "boulder_deadpoint.yaml"), "--out", str(tmp_path)])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "beta.json").read_text())
    search = summary["search"]
    # CPU seconds (the search's clock: on this shared machine the wall time is the load's, not the search's)
    assert search["first_goal_s"] <= search["cpu_s"] and search["best_goal_s"] <= search["cpu_s"]
    assert search["cpu_s"] + search["rerank_s"] <= 60.0
    found, given = summary["found"], summary["given"]
    assert found["sum_of_move_costs"] <= given["sum_of_move_costs"]
    assert found["whole_route_cost"] is not None and given["whole_route_cost"] is not None
    beta = load_route(tmp_path / "beta.yaml")  # a valid route, as climbtime optimize reads it
    assert beta.contact_sets[0].holds() == ("f1", "f2", "h1", "h2")
    assert sorted(beta.contact_sets[-1].holds()[2:]) == ["h3", "h4"]
    assert len(summary["moves"]) == max(len(found["sets"]), len(given["sets"])) - 1


def test_the_search_goes_around_a_hold_moved_out_of_reach():
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    # f3 carries the left foot in five of the fixture's seven sets; put it 3 m to the left.
    holds = tuple(h.model_copy(update={"position": (-3.0, 0.8, 0.04)}) if h.id == "f3" else h for h in route.holds)
    far = route.model_copy(update={"holds": holds})
    config = BetaConfig(budget_s=55.0)
    ev = MoveEvaluator(far, config)
    given = sequence_cost(_given(far), ev, whole=False)
    assert None in given.moves  # the fixture's own beta cannot be climbed any more
    result = search_beta(far, start_state(far), top_holds(far), config, ev)
    assert goal_reached(result.states[-1], ("h3", "h4"))
    assert all("f3" not in s.holds for s in result.states)
    assert all(ev.feasible(s) for s in result.states)
    assert len(result.moves) == len(result.states) - 1 and all(m.cost > 0 for m in result.moves)
