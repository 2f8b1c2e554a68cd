"""The optimal timing on overhangs: the same boulder costs more the steeper the board (issue 17)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from pipeline.body import build_body_model
from pipeline.dynamics import DynamicsConfig
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import load_route, route_turned_onto
from pipeline.timing import PathPhysics, optimize_timing
from pipeline.trajectory import TrajectoryConfig, build_trajectory
from pipeline.wall import wall_normal

ROUTE = Path(__file__).resolve().parents[2] / "fixtures" / "routes" / "boulder_deadpoint.yaml"


def test_the_optimal_cost_rises_with_the_overhang():
    """Measured: 0.52, 1.19, 1.62 and 4.53 (×10⁶, eq. 4.28) at 0°, 15°, 30° and 45° (with the
    thesis' CoM target, ``keyposes.com_out_of_hands_m: None``: 5.51 and 28.5 at 30° and 45°)."""
    costs = []
    for tilt in (0.0, 15.0, 30.0, 45.0):
        route = route_turned_onto(load_route(ROUTE), wall_normal(tilt))
        body = build_body_model(route.climber)
        path = build_trajectory(route, solve_keyposes(route, body, KeyposesConfig()), body, TrajectoryConfig()).path
        physics = PathPhysics(body, path, route.hold_positions(), DynamicsConfig(), wall_normal=route.wall_normal)
        result = optimize_timing(physics, route.n_keys, route.timing)
        assert np.isfinite(result.cost.total) and result.T > 0
        costs.append(result.cost.total)
    assert np.all(np.diff(costs) > 0), costs
