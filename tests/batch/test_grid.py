"""The grid of a sweep: keys validated against the route's config, N_x / N_id as the sweep's names."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.batch import GridError, grid_points, parse_grid, sweep_keys
from pipeline.route import load_route

DEADPOINT = Path(__file__).resolve().parents[2] / "fixtures" / "routes" / "boulder_deadpoint.yaml"


def test_keys_and_values_read_from_one_or_several_grid_options():
    assert parse_grid(["timing.n_x=12,24,timing.n_id=48"]) == {"timing.n_x": [12, 24], "timing.n_id": [48]}
    assert parse_grid(["timing.solver=lbfgs,reference", "climber.mass_kg=60.5"]) == {
        "timing.solver": ["lbfgs", "reference"],
        "climber.mass_kg": [60.5],
    }
    assert {"timing.n_x", "timing.subkeys_per_interval", "climber.segment_lengths.thigh"} <= set(sweep_keys())


@pytest.mark.parametrize(
    ("specs", "message"),
    [
        (["timing.nx=1"], "unknown key 'timing.nx'; valid keys: climber.height_m"),
        (["holds=1"], "unknown key 'holds'"),
        (["12,24"], "expected KEY=V1,V2"),
        (["timing.n_x="], "timing.n_x has no values"),
        (["timing.n_x=12", "timing.n_x=24"], "timing.n_x is given twice"),
        (["timing.n_x=12,timing.subkeys_per_interval=2"], "set the same thing"),
    ],
)
def test_a_bad_grid_is_a_usage_error(specs, message):
    with pytest.raises(GridError) as caught:
        parse_grid(specs)
    assert message in str(caught.value) and caught.value.exit_code == 2


def test_n_x_and_n_id_set_the_routes_timing_problem_sizes():
    route = load_route(DEADPOINT)  # 7 contact sets: 6 moves
    points = grid_points(route, parse_grid(["timing.n_x=12,10,timing.n_id=36,400"]))
    good = points[0].route.timing
    assert (good.subkeys_per_interval, good.id_frames_per_x) == (2, 3.0)
    assert "N_id / N_x = 33.3333" in points[1].error  # 400 / 12 > 16
    assert all("multiple of the route's 6 moves" in p.error for p in points[2:])
    mass = grid_points(route, {"climber.mass_kg": [500]})[0]
    assert "climber.mass_kg" in mass.error and mass.route is None
