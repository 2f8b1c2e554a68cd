"""Marker IK: calibration round trip, pose recovery from synthetic markers, errors."""

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import (
    ClimberConfig,
    MarkerSet,
    build_body_model,
    calibrate_markers,
    fit_markers,
    marker_positions,
    pose_from_rotations,
)
from pipeline.errors import InputError

BODIES = ("lower_trunk", "r_thigh", "r_shank", "r_foot", "l_thigh", "l_shank", "l_foot", "mid_trunk", "upper_trunk")
BODIES += ("head", "r_clavicle", "r_upper_arm", "r_forearm", "r_hand", "l_clavicle", "l_upper_arm", "l_forearm")
BODIES += ("l_hand",)


@pytest.fixture(scope="module")
def body():
    return build_body_model(ClimberConfig(mass_kg=70.0, height_m=1.75))


@pytest.fixture(scope="module")
def markers():
    rng = np.random.default_rng(0)
    names = tuple(f"{b}_{i}" for b in BODIES for i in range(3))
    bodies = tuple(b for b in BODIES for _ in range(3))
    return MarkerSet(names, bodies, rng.uniform(-0.08, 0.08, (len(names), 3)))


def _pose(body, scale=1.0):
    rot = {"r_hip": (0.4 * scale, 0.1, 0.0), "r_knee": 0.6 * scale, "l_hip": (-0.3 * scale, 0.0, 0.1)}
    rot |= {"lumbar": (0.1, 0.05 * scale, 0.0), "r_shoulder": (0.2, 0.0, 0.3 * scale), "r_elbow": 0.5 * scale}
    return pose_from_rotations(body, (0.1, 1.0, 0.2), rot, root_rotation=(0.0, 0.3 * scale, 0.05))


def test_calibration_round_trip(body, markers):
    q = _pose(body)
    X = marker_positions(body, markers, q)
    cal = calibrate_markers(
        body, q, dict(zip(markers.names, markers.bodies, strict=True)), dict(zip(markers.names, X, strict=True))
    )
    assert np.allclose(cal.offsets, markers.offsets, atol=1e-12)
    assert marker_positions(body, markers, np.stack([q, q])).shape == (2, len(markers.names), 3)


def test_fit_recovers_pose(body, markers):
    qs = np.stack([_pose(body, s) for s in (0.9, 1.0, 1.1)])
    X = marker_positions(body, markers, qs)
    X[1, 5] = np.nan  # a missing marker is ignored
    res = fit_markers(body, markers, X, _pose(body, 0.7), posture_default=0.0)
    assert res.q.shape == qs.shape and res.success.all() and res.reason == ""
    assert res.rms.max() < 1e-5
    for qk, qt in zip(res.q, qs, strict=True):
        assert np.abs(pin.difference(body.model, qt, qk)).max() < 1e-4


def test_posture_pull_fixes_unseen_joints(body, markers):
    keep = [i for i, b in enumerate(markers.bodies) if b not in ("r_hand", "l_hand")]
    sub = MarkerSet(
        tuple(markers.names[i] for i in keep), tuple(markers.bodies[i] for i in keep), markers.offsets[keep]
    )
    q = _pose(body)
    res = fit_markers(body, sub, marker_positions(body, sub, q)[None], q, posture_weights={"r_wrist": 1.0})
    assert np.allclose(res.q[0][body.idx_q["r_wrist"]], [0, 0, 0, 1], atol=1e-6)


def test_errors(body, markers):
    with pytest.raises(InputError, match="expected"):
        fit_markers(body, markers, np.zeros((2, 3, 3)), pin.neutral(body.model))
    with pytest.raises(InputError, match="unknown joint"):
        fit_markers(
            body, markers, np.zeros((1, len(markers.names), 3)), pin.neutral(body.model), posture_weights={"x": 1}
        )
    with pytest.raises(InputError, match="names"):
        MarkerSet(("a",), ("head", "head"), np.zeros((1, 3)))
    with pytest.raises(InputError, match="no observed position"):
        calibrate_markers(body, pin.neutral(body.model), {"m": "head"}, {})
