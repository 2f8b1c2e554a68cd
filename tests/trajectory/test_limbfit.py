"""Contact targets and the whole-path limb IK (step 3 of fig. 4.37)."""

from __future__ import annotations

import itertools
from pathlib import Path as FsPath

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import HINGE_RANGES, ClimberConfig, body_data, build_body_model, contact_points
from pipeline.errors import InputError
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import load_route
from pipeline.trajectory._correct import contact_targets, smooth_max
from pipeline.trajectory._interp import choose_longest_paths, interpolate_keys
from pipeline.trajectory._limbfit import LimbWeights, fit_limbs

ROUTES = FsPath(__file__).resolve().parents[2] / "fixtures" / "routes"
SP = 8  # samples per move


@pytest.fixture(scope="module")
def setup():
    body = build_body_model(ClimberConfig())
    data = body_data(body)
    route = load_route(ROUTES / "boulder_deadpoint.yaml")
    kp = solve_keyposes(route, body, KeyposesConfig())
    s_keys = np.linspace(0, 1, route.n_keys)
    s = np.linspace(0, 1, (route.n_keys - 1) * SP + 1)
    q0 = interpolate_keys(body, kp.q, s_keys, s, choose_longest_paths(body, kp.q, s_keys))
    targets = contact_targets(route, contact_points(body, data, q0), s, s_keys, lift_m=0.06, clearance_m=0.03)
    return body, data, route, s, q0, targets


def _roughness(body, q) -> float:
    """max |second difference of the path's development|, rad per sample^2."""
    steps = np.stack([pin.difference(body.model, a, b) for a, b in itertools.pairwise(q)])
    return float(np.abs(np.diff(steps, axis=0)).max())


def test_smooth_max_is_close_to_max_and_exact_without_rounding():
    a, b = np.linspace(-1, 1, 21), np.zeros(21)
    assert np.allclose(smooth_max(a, b, 0.0), np.maximum(a, b))
    m = smooth_max(a, b, 0.1)
    assert np.all(m >= np.maximum(a, b)) and np.all(m - np.maximum(a, b) <= 0.05 + 1e-12)
    assert np.allclose(smooth_max(b, a, 0.1), m)


def test_contact_targets_go_hold_to_hold_off_the_wall(setup):
    _, _, route, s, _, targets = setup
    assert targets.shape == (s.size, 4, 3)
    for k in range(route.n_keys - 1):
        a, b = route.contact_sets[k].holds(), route.contact_sets[k + 1].holds()
        n0, n1 = k * SP, (k + 1) * SP
        for i in range(4):
            if a[i] is not None and b[i] is not None and a[i] != b[i]:
                assert np.allclose(targets[n0, i], route.hold(a[i]).position)
                pa, pb = np.asarray(route.hold(a[i]).position), np.asarray(route.hold(b[i]).position)
                left = np.linalg.norm(targets[n1 - 1, i, :2] - pb[:2])  # smoothstep(7/8) = 0.957 of the way
                assert left <= 0.05 * np.linalg.norm(pb - pa) + 1e-9
                assert targets[n0 + SP // 2, i, 2] > route.hold(a[i]).position[2] + 0.03  # lifted mid-move
            elif a[i] is not None and a[i] == b[i]:
                assert np.allclose(targets[n0:n1, i], route.hold(a[i]).position)
    assert np.nanmin(targets[..., 2]) >= 0.03


def test_fit_limbs_reaches_targets_smoothly(setup):
    body, data, _, _, q0, targets = setup
    q = fit_limbs(body, data, q0, targets, LimbWeights(), max_iter=30)
    rough = fit_limbs(body, data, q0, targets, LimbWeights(smooth=0.0), max_iter=30)
    assert q.shape == q0.shape
    dist = np.linalg.norm(contact_points(body, data, q) - targets, axis=2)
    assert np.nanmax(dist) < 0.01
    assert _roughness(body, q) < 0.5 * _roughness(body, rough)  # the second-difference term smooths q(s)
    assert _roughness(body, q) < 5.0 * _roughness(body, q0)  # close to the keypose spline's own
    trunk = np.r_[0:7, body.idx_q["lumbar"].start : body.idx_q["neck"].stop]
    assert np.allclose(q[:, trunk], q0[:, trunk])  # trunk and root kept
    for joint, (lo, hi) in HINGE_RANGES.items():
        assert q[:, body.idx_q[joint]].min() >= lo and q[:, body.idx_q[joint]].max() <= hi


def test_fit_limbs_rejects_mismatched_shapes(setup):
    body, data, _, _, q0, targets = setup
    with pytest.raises(InputError, match=r"targets .* must be"):
        fit_limbs(body, data, q0, targets[:-1], LimbWeights())


def test_steps_are_clipped_per_sample_keeping_their_direction():
    from pipeline.trajectory._limbfit import _clip

    step = np.array([[3.0, 4.0], [0.03, 0.04], [0.0, 0.0]])
    out = _clip(step, 0.5)
    assert np.allclose(np.linalg.norm(out, axis=1), [0.5, 0.05, 0.0])
    assert np.allclose(out[0], [0.3, 0.4]) and np.allclose(out[1], step[1])
