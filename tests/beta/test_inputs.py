"""What ``climbtime beta`` reads (a route.yaml or a run folder) and how a route's own beta is cut at the top."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from pipeline.beta import BetaState, top_holds
from pipeline.beta._compare import SequenceCost, move_label
from pipeline.beta._io import load_beta_route
from pipeline.beta._physics import MoveCost
from pipeline.cli._app import app
from pipeline.errors import EstimationError, InputError
from pipeline.route import load_route

ROUTES = Path(__file__).parents[2] / "fixtures" / "routes"


def test_a_run_folder_gives_its_climb_as_seen_in_video(tmp_path):
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    (tmp_path / "keyposes").mkdir()
    (tmp_path / "keyposes" / "route.json").write_text(route.model_dump_json())
    loaded, from_video = load_beta_route(tmp_path)
    assert from_video and loaded == route
    assert load_beta_route(ROUTES / "boulder_deadpoint.yaml") == (route, False)


def test_a_folder_without_keyposes_is_bad_input(tmp_path):
    with pytest.raises(InputError, match=r"keyposes/route\.json"):
        load_beta_route(tmp_path)
    result = CliRunner().invoke(app, ["beta", str(tmp_path), "--out", str(tmp_path / "out")])
    assert result.exit_code != 0 and isinstance(result.exception, InputError)


def test_the_route_s_own_beta_is_also_priced_up_to_the_top():
    dyno = load_route(ROUTES / "boulder_dyno.yaml")
    states = tuple(BetaState.of(cs) for cs in dyno.contact_sets)
    moves = tuple(MoveCost(float(k + 1), 0.1) for k in range(len(states) - 1))
    seq = SequenceCost(states, moves, None)
    assert seq.moves_to(top_holds(dyno)) == 5  # hands on top at set 6; the feet come back after
    assert seq.cost_of(5) == 1 + 2 + 3 + 4 + 5 and seq.total_cost == sum(range(1, 8))
    assert states[3].com == (0.05, 1.35, 0.3)  # a flight's CoM hint is kept for its keypose
    assert move_label(states[4], states[5]) == "RH air->top, LH air->top"
    assert SequenceCost(states[:2], (None,), None).total_cost == float("inf")


def test_a_budget_too_short_to_reach_the_top_says_so(tmp_path):
    args = ["beta", str(ROUTES / "boulder_deadpoint.yaml"), "--out", str(tmp_path), "--budget", "0.5"]
    result = CliRunner().invoke(app, args)
    assert isinstance(result.exception, EstimationError) and "raise the budget" in str(result.exception)
    assert not (tmp_path / "beta.yaml").exists()


def test_where_two_betas_part():
    from pipeline.beta._compare import compare

    class Free:  # prices nothing: compare's part_at needs only the states
        route = load_route(ROUTES / "boulder_deadpoint.yaml")

        def move(self, a, b):
            return MoveCost(1.0, 0.1)

        def whole(self, states):
            return None

    a = BetaState(("f1", "f2", "h1", "h2"))
    b, c = BetaState(("f1", "f2", "h4", "h2")), BetaState(("f1", "f3", "h1", "h2"))
    assert compare((a, b, c), (a, b, a), Free()).part_at == 1
    assert compare((a, b), (a, b, c), Free()).part_at == 1  # one goes on where the other stops
    assert compare((a, b), (a, b), Free()).part_at is None
