"""The feasibility filter: keypose reach (IK) and static equilibrium (the contact-force QP, v = a = 0)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.beta import BetaConfig, BetaState, MoveEvaluator
from pipeline.route import load_route

ROUTES = Path(__file__).parents[2] / "fixtures" / "routes"


@pytest.fixture(scope="module")
def evaluator():
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    far = [h.model_copy(update={"position": (0.2, 4.5, 0.04)}) if h.id == "h4" else h for h in route.holds]
    return MoveEvaluator(route.model_copy(update={"holds": tuple(far)}), BetaConfig())


def test_the_start_and_a_three_limb_set_are_static(evaluator):
    assert evaluator.feasible(BetaState(("f1", "f2", "h1", "h2")))
    assert evaluator.feasible(BetaState(("f1", "f3", None, "h2")))


def test_feet_alone_are_not_static(evaluator):
    # Two point contacts on the wall cannot hold a CoM 25 cm out from it: the QP has no solution.
    assert not evaluator.feasible(BetaState(("f1", "f2", None, None)))


def test_a_hold_out_of_reach_is_not_feasible(evaluator):
    assert not evaluator.feasible(BetaState(("f1", "f2", "h4", "h2")))  # h4 moved 2.7 m above the feet
    assert evaluator.move(BetaState(("f1", "f2", "h1", "h2")), BetaState(("f1", "f2", "h4", "h2"))) is None


def test_move_cost_is_cached(evaluator):
    a, b = BetaState(("f1", "f2", "h1", "h2")), BetaState(("f1", "f3", "h1", "h2"))
    first = evaluator.move(a, b)
    n = evaluator.n_moves
    assert first is not None and first.cost > 0 and first.T > 0
    assert evaluator.move(a, b) is first and evaluator.n_moves == n
