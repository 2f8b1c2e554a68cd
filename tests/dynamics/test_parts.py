"""Pieces: finite differences, terms, cones, torque and contact weights."""

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import contact_points
from pipeline.dynamics import (
    anatomical_weights,
    cone_facets,
    dynamics_terms,
    finite_differences,
    foot_normal,
    regular_dt,
    sigmoid,
    synthesis_availability,
    torque_weights,
)
from pipeline.errors import InputError


def test_finite_differences_constant_velocity(body):
    from pipeline.body import default_pose

    w = np.random.default_rng(0).normal(size=body.nv) * 0.5
    q = np.stack([pin.integrate(body.model, default_pose(body), w * k * 0.01) for k in range(10)])
    v, a = finite_differences(body, q, 0.01)
    assert v.shape == a.shape == (10, body.nv) and np.all(v[0] == 0) and np.all(a[-1] == 0)
    assert np.allclose(v[1:], w, atol=1e-9) and np.abs(a[1:-1]).max() < 1e-6
    with pytest.raises(InputError, match="dt must be"):
        finite_differences(body, q, 0.0)


def test_terms_match_rnea_and_jacobian(body, data, make_trajectory):
    q = make_trajectory(body, n=3)
    v, a = np.ones((3, body.nv)) * 0.1, np.ones((3, body.nv)) * 0.2
    terms = dynamics_terms(body, data, q, v, a)
    assert terms.h.shape == (3, 49) and terms.J.shape == (3, 4, 3, 49) and terms.Jc.shape == (3, 12, 49)
    assert np.allclose(terms.h[1], pin.rnea(body.model, data, q[1], v[1], a[1]))
    eps = 1e-7
    q1 = pin.integrate(body.model, q[1], v[1] * eps)
    p0, p1 = contact_points(body, data, q[1]), contact_points(body, data, q1)
    assert np.allclose((p1 - p0) / eps, terms.J[1] @ v[1], atol=1e-5)


def test_cones():
    F = cone_facets(foot_normal(30.0), 0.8, 8)
    n = foot_normal(30.0)
    assert F.shape == (8, 3) and np.allclose(np.linalg.norm(F, axis=1), 1.0)
    assert (F @ n).max() < 0 and (F @ -n).min() > 0  # push inside, pull outside
    assert n == pytest.approx([0, np.cos(np.pi / 6), 0.5])
    with pytest.raises(InputError, match="n_facets"):
        cone_facets(n, 0.8, 9)


def test_torque_weights(body):
    for scheme in ("uniform", "limb", "linear", "quadratic"):
        w = torque_weights(body, scheme)
        assert w.shape == (43,) and np.linalg.norm(w) == pytest.approx(1e3)
    raw = torque_weights(body, "limb", normalise=False)
    assert raw[body.idx_v["r_elbow"].start - 6] == 3000 and raw[body.idx_v["l_knee"].start - 6] == 300
    assert raw[body.idx_v["lumbar"].start - 6] == 100
    off = torque_weights(body, "uniform", ankles=False)
    assert np.all(off[body.idx_v["r_ankle"].start - 6 : body.idx_v["r_ankle"].stop - 6] == 0)
    with pytest.raises(InputError, match="valid"):
        torque_weights(body, "cubic")


def test_anatomical_direction_selection(body):
    knee = body.idx_v["r_knee"].start - 6
    tau = np.zeros((2, 43))
    tau[0, knee], tau[1, knee] = 10.0, -10.0  # flexion vs extension torque
    w = anatomical_weights(body, tau, "linear", source="mcgill", normalise=False)
    assert w[0, knee] == pytest.approx(1 / 110) and w[1, knee] == pytest.approx(1 / 142)  # table 3.1
    with pytest.raises(InputError, match="expected"):
        anatomical_weights(body, np.zeros((2, 5)))


def test_synthesis_availability_matches_thesis_example():
    assert sigmoid(0.01) * sigmoid(0.01) == pytest.approx(0.99, abs=0.005)  # 1 cm, 1 cm/s
    points = np.zeros((3, 1, 3))
    points[:, 0, 0] = [0.0, 0.001, 0.5]
    alpha = synthesis_availability(points, np.zeros((1, 3)), 0.01)
    assert alpha.shape == (3, 1) and alpha[0, 0] > 0.99 and alpha[2, 0] < 1e-6


def test_regular_dt():
    assert regular_dt(np.arange(5) * 0.04) == pytest.approx(0.04)
    with pytest.raises(InputError, match="regularly"):
        regular_dt(np.array([0.0, 0.1, 0.3]))
