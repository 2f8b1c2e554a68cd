"""The timing problem on the real body model and dynamics core; stage kernels and the CLI."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml
from typer.testing import CliRunner

from pipeline.body import build_body_model
from pipeline.cache import Artefact
from pipeline.dynamics import DynamicsConfig
from pipeline.errors import ConfigError
from pipeline.keyposes import KeyposesConfig, load_keyposes, solve_keyposes, write_keyposes
from pipeline.route import load_route
from pipeline.timing import (
    PathPhysics,
    TimingConfig,
    TimingProblem,
    load_timing,
    optimize_timing,
    resample_at_fps,
    write_timing,
)
from pipeline.trajectory import TrajectoryConfig, build_trajectory, load_trajectory, write_trajectory

ROUTE = Path(__file__).resolve().parents[2] / "fixtures" / "routes" / "boulder_deadpoint.yaml"
FAST = TimingConfig(subkeys_per_interval=2, x0_s=(0.1,), max_iter=15)


@pytest.fixture(scope="module")
def setup():
    route = load_route(ROUTE)
    body = build_body_model(route.climber)
    kp = solve_keyposes(route, body, KeyposesConfig())
    path = build_trajectory(route, kp, body, TrajectoryConfig(samples_per_interval=6)).path
    return route, body, path, PathPhysics(body, path, route.hold_positions(), DynamicsConfig())


def test_fast_cost_matches_faithful_on_the_body(setup, assert_exact_gradient):
    _, _, _, ph = setup
    P = TimingProblem(ph, 12, 48)
    x = np.full(12, 0.1)
    faithful, fast = P.breakdown(x), P.fast_breakdown(x)
    assert faithful.total > 0 and abs(fast.total / faithful.total - 1.0) < 0.03
    assert_exact_gradient(P, x, (0, 5, 11))
    assert ph.cones.rows(np.zeros((3, 4), int)).shape == (3, 16, 12)


def test_per_frame_weighting_is_refused(setup):
    route, body, path, _ = setup
    with pytest.raises(ConfigError, match="torque_weighting 'linear'"):
        PathPhysics(body, path, route.hold_positions(), DynamicsConfig(torque_weighting="linear"))


def test_optimize_lowers_cost_and_reports_moves(setup):
    route, _, _, ph = setup
    res = optimize_timing(ph, route.n_keys, FAST)
    P = TimingProblem(ph, res.n_x, res.n_id)
    assert res.x.shape == (12,) and res.move_durations.shape == (6,) and np.isclose(res.move_durations.sum(), res.T)
    assert res.cost.total < P.breakdown(np.full(12, 0.1)).total
    assert res.runs[0]["x0_s"] == 0.1 and res.runs[0]["evals"] > 0


def test_segmented_windows_cover_every_move(setup):
    route, _, _, ph = setup
    cfg = FAST.model_copy(update={"segmented": True, "segment_intervals": 3, "max_iter": 5})
    res = optimize_timing(ph, route.n_keys, cfg)
    assert res.x.shape == (12,) and np.all(res.x >= cfg.x_min_s)
    assert {tuple(r["window"]) for r in res.runs} == {(0, 3), (1, 4), (2, 5), (3, 6)}


def test_resample_at_fps(setup):
    _, body, path, _ = setup
    t_sub, s_sub = np.array([0.0, 0.2, 0.5, 0.9, 1.0]), np.linspace(0, 1, 5)
    t, s, q = resample_at_fps(t_sub, s_sub, path, 25.0)
    assert t[0] == 0.0 and np.isclose(t[-1], 1.0) and np.allclose(np.diff(t)[:-1], 0.04)
    assert q.shape == (t.size, body.nq) and s[0] == 0.0 and s[-1] == 1.0


def test_stage_writers_and_loaders(tmp_path, setup):
    route = setup[0]
    kp = write_keyposes(route, KeyposesConfig(), tmp_path / "k")
    r2, kp2 = load_keyposes(Artefact("keyposes", "k", tmp_path / "k"))
    assert r2 == route and np.allclose(kp2.q, kp.q)
    tr = write_trajectory(route, kp, TrajectoryConfig(samples_per_interval=4), tmp_path / "t")
    _, path = load_trajectory(Artefact("trajectory", "t", tmp_path / "t"))
    assert np.allclose(path.q, tr.path.q)
    write_timing(route, path, FAST, DynamicsConfig(), tmp_path / "m")
    out = load_timing(Artefact("timing", "m", tmp_path / "m"))
    assert out["T_s"] > 0 and len(out["move_durations_s"]) == 6 and out["q"].shape[1] == 63
    assert (tmp_path / "m" / "moves.csv").read_text().startswith("move,from_set,to_set")


def test_cli_optimize(tmp_path):
    data = yaml.safe_load(ROUTE.read_text())
    data["timing"] = {"subkeys_per_interval": 2, "x0_s": [0.1], "max_iter": 5}
    route_file = tmp_path / "route.yaml"
    route_file.write_text(yaml.safe_dump(data))
    from pipeline.cli import app

    result = CliRunner().invoke(app, ["optimize", str(route_file), "--out", str(tmp_path / "out")])
    assert result.exit_code == 0, result.output
    summary = json.loads((tmp_path / "out" / "timing" / "timing.json").read_text())
    assert summary["n_x"] == 12 and summary["T_s"] > 0
    assert (tmp_path / "out" / "keyposes" / "keyposes.npz").is_file()
