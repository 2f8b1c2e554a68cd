"""The one manifold Levenberg–Marquardt: solves, failure as a value, blocks side by side, shapes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import pytest
import scipy.sparse as sp

from pipeline.body import (
    DAMPING,
    ClimberConfig,
    body_data,
    build_body_model,
    default_pose,
    levenberg_marquardt,
    solve_dense,
)
from pipeline.errors import InputError

_LWA = pin.LOCAL_WORLD_ALIGNED


@pytest.fixture(scope="module")
def body():
    return build_body_model(ClimberConfig())


def _reach(body, data, target, frame="contact_RH"):
    """Residuals of one frame's position to ``target`` (3,), plus a weak pull to the default pose."""
    fid, q_ref = body.frame_id(frame), default_pose(body)

    def residuals(q):
        pin.computeJointJacobians(body.model, data, q)
        pin.updateFramePlacements(body.model, data)
        J = pin.getFrameJacobian(body.model, data, fid, _LWA)[:3]
        r = np.concatenate([data.oMf[fid].translation - target, 1e-2 * pin.difference(body.model, q_ref, q)])
        return r, np.vstack([J, 1e-2 * pin.dDifference(body.model, q_ref, q, pin.ARG1)])

    return residuals


def test_solve_dense_reaches_a_reachable_point(body):
    data = body_data(body)
    q0 = default_pose(body)
    pin.framesForwardKinematics(body.model, data, q0)
    target = data.oMf[body.frame_id("contact_RH")].translation + np.array([0.1, -0.15, 0.05])
    residuals = _reach(body, data, target)
    fit = solve_dense(body.model, q0, residuals, max_iter=100, rtol=1e-10, step_tol=1e-10)
    assert fit and fit.converged and fit.reason == "converged" and 1 <= fit.iterations < 100
    r, J = residuals(fit.q)
    assert np.linalg.norm(J.T @ r) < 1e-6 * np.linalg.norm(J.T @ residuals(q0)[0])  # a stationary point
    assert np.linalg.norm(r[:3]) < 2e-5 and fit.residual == pytest.approx(np.linalg.norm(r))
    assert np.allclose(np.linalg.norm(fit.q[3:7]), 1.0)  # the root quaternion stays on the manifold


def test_non_convergence_is_a_value_not_an_exception(body):
    data = body_data(body)
    q0 = default_pose(body)
    far = _reach(body, data, np.array([0.0, 9.0, 0.0]))  # 9 m up: out of reach
    short = solve_dense(body.model, q0, far, max_iter=2, rtol=1e-12)
    assert not short and short.iterations == 2 and short.reason == "max_iter 2 reached"

    def uphill(q):  # a Jacobian of the wrong sign: no step ever lowers the cost
        r, J = far(q)
        return r, -J

    stalled = solve_dense(body.model, q0, uphill, max_iter=100, rtol=1e-12)
    assert not stalled.converged and stalled.reason.startswith("stalled")
    assert np.array_equal(stalled.q, q0)  # no step was taken


def test_damping_augments_dense_and_sparse_alike():
    A = np.array([[4.0, 1.0], [1.0, 0.0]])
    want = A + 0.5 * (np.diag(np.diag(A)) + DAMPING.floor * np.eye(2))
    assert np.array_equal(DAMPING.augment(A, 0.5), want)
    assert np.array_equal(DAMPING.augment(sp.csr_matrix(A), 0.5).toarray(), want)
    assert np.array_equal(A, [[4.0, 1.0], [1.0, 0.0]])  # input untouched


@dataclass(frozen=True)
class _TwoPoints:
    """Block k moves x[k] (2,) towards target[k]: two independent Euclidean problems in one q (4,)."""

    target: np.ndarray

    def linearise(self, q):
        return [(q[2 * k : 2 * k + 2] ** 3 - self.target[k], np.diag(3 * q[2 * k : 2 * k + 2] ** 2)) for k in (0, 1)]

    def cost(self, lin):
        return float(lin[0] @ lin[0])

    def step(self, lin, lam, damping):
        r, J = lin
        return -np.linalg.solve(damping.augment(J.T @ J, lam), J.T @ r)

    def retract(self, q, k, step):
        q[2 * k : 2 * k + 2] += step

    def block(self, k):
        return slice(2 * k, 2 * k + 2)


def test_blocks_are_solved_independently_side_by_side():
    targets = np.array([[8.0, 1.0], [27.0, 0.125]])
    both = levenberg_marquardt(_TwoPoints(targets), np.ones(4), max_iter=50, rtol=1e-14)
    assert both.converged and np.allclose(both.q, [2.0, 1.0, 3.0, 0.5], atol=1e-6)
    other = levenberg_marquardt(_TwoPoints(np.array([[8.0, 1.0], [0.001, 64.0]])), np.ones(4), max_iter=50, rtol=1e-14)
    assert np.array_equal(other.q[:2], both.q[:2])  # block 0 never sees how block 1 fares
    assert other.iterations > both.iterations  # the harder block 1 runs longer, alone


def test_shapes_are_checked(body):
    data = body_data(body)
    residuals = _reach(body, data, np.zeros(3))
    q_nan = default_pose(body)
    q_nan[10] = np.nan
    with pytest.raises(InputError, match="1 non-finite entries"):
        solve_dense(body.model, q_nan, residuals, max_iter=5, rtol=1e-9)
    with pytest.raises(InputError, match=r"q0 has shape \(7,\); expected \(63,\)"):
        solve_dense(body.model, np.zeros(7), residuals, max_iter=5, rtol=1e-9)

    def bad(q):
        r, J = residuals(q)
        return r, J[:, :10]

    with pytest.raises(InputError, match=r"expected \(m,\), \(m, 49\)"):
        solve_dense(body.model, default_pose(body), bad, max_iter=5, rtol=1e-9)
