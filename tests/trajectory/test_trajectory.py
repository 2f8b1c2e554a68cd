"""The path q(s): quaternion splines, limit-cone paths, contact interpolation and limb IK (§4.3.3)."""

from __future__ import annotations

from pathlib import Path as FsPath

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import ClimberConfig, body_data, build_body_model, contact_points
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import load_route
from pipeline.trajectory import Path, TrajectoryConfig, build_trajectory, slerp, squad

ROUTES = FsPath(__file__).resolve().parents[2] / "fixtures" / "routes"


def _angle(a, b):
    return 2 * np.arccos(min(1.0, abs(float(np.dot(a, b)))))


def test_squad_interpolates_keys_with_unit_norm():
    rng = np.random.default_rng(0)
    keys = rng.normal(size=(5, 4))
    keys /= np.linalg.norm(keys, axis=1, keepdims=True)
    seg = np.array([0, 1, 2, 3, 3])
    u = np.array([0.0, 0.0, 0.0, 0.0, 1.0])
    out = squad(keys, u, seg)
    assert out.shape == (5, 4) and np.allclose(np.linalg.norm(out, axis=1), 1.0)
    assert all(_angle(out[i], keys[i]) < 1e-6 for i in range(5))


def test_longest_path_goes_the_other_way():
    a = np.array([0.0, 0.0, 0.0, 1.0])
    b = np.array([0.0, 0.0, np.sin(0.5), np.cos(0.5)])  # 1 rad about z
    short = squad(np.stack([a, b]), np.array([0.5]), np.array([0]))[0]
    long = squad(np.stack([a, b]), np.array([0.5]), np.array([0]), flip=np.array([True]))[0]
    assert np.isclose(_angle(short, a), 0.5, atol=1e-6) and np.isclose(_angle(long, a), np.pi - 0.5, atol=1e-6)
    assert np.allclose(slerp(a[None], b[None], np.array([1.0]))[0], b)


@pytest.fixture(scope="module")
def built():
    body = build_body_model(ClimberConfig())
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    kp = solve_keyposes(route, body, KeyposesConfig())
    return body, route, kp, build_trajectory(route, kp, body, TrajectoryConfig(samples_per_interval=8))


def test_trajectory_contacts_holds_and_wall(built):
    body, _, kp, tr = built
    data = body_data(body)
    s = np.linspace(0, 1, 241)
    p = contact_points(body, data, tr.path(s))
    assert tr.path.q.shape == (6 * 8 + 1, body.nq) and tr.targets.shape == (49, 4, 3)
    assert p[..., 2].min() > 0.02  # no limb through the wall (z >= clearance - spline error)
    held = s <= 5 / 6 + 1e-9  # LH stays on h2 over sets 1-6
    assert np.ptp(p[held, 3], axis=0).max() < 0.01
    assert np.nanmax(tr.distance) < 0.01
    keys = tr.path(tr.path.s_keys)
    assert max(np.abs(pin.difference(body.model, a, b)).max() for a, b in zip(keys, kp.q, strict=True)) < 0.2


def test_path_derivatives_match_differences(built):
    body, _, _, tr = built
    s, h = np.array([0.2, 0.55, 0.8]), 1e-5
    d1, d2 = tr.path.derivatives(body, s)
    assert d1.shape == (3, body.nv) and d2.shape == (3, body.nv)
    fd = np.stack([pin.difference(body.model, a, b) for a, b in zip(tr.path(s - h), tr.path(s + h), strict=True)])
    assert np.allclose(d1, fd / (2 * h), rtol=1e-3, atol=1e-3 * np.abs(d1).max())


def test_path_from_samples_makes_quaternion_signs_continuous(built):
    body, _, _, tr = built
    q = tr.path.q.copy()
    q[5:, 3:7] *= -1.0  # same rotations, other sign
    p = Path.from_samples(body, tr.path.s, q, tr.path.s_keys)
    assert np.all(np.sum(p.q[1:, 3:7] * p.q[:-1, 3:7], axis=1) > 0)
