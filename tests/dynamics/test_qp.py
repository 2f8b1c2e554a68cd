"""The QP solvers: fast batched path == maintained solvers; the two-actuator example (eq. 3.10-3.13)."""

import numpy as np
import pytest

from pipeline.dynamics import (
    INFEASIBLE,
    OK,
    QPBatch,
    assemble_qp,
    climbing_contacts,
    dynamics_terms,
    finite_differences,
    solve_fast,
    solve_reference,
    torque_weights,
)


def _two_actuators(w_a, w_b, f_ext):
    P = np.diag([w_a, w_b])[None]
    return QPBatch(P, np.zeros((1, 2)), np.ones((1, 1, 2)), np.array([[f_ext]]), np.zeros((1, 0, 2)), np.zeros((1, 0)))


@pytest.mark.parametrize("solver", ["fast", "quadprog", "proxsuite"])
def test_two_actuator_example_linear_vs_quadratic(solver):
    F_a, F_b = 30.0, 70.0
    for power in (1, 2):
        qp = _two_actuators(F_a**-power, F_b**-power, F_a + F_b)
        f = solve_fast(qp)[0][0] if solver == "fast" else solve_reference(qp, solver)[0][0]
        if power == 1:  # linear weights: each actuator exactly at its limit (eq. 3.12)
            assert f == pytest.approx([F_a, F_b], abs=1e-6)
        else:  # quadratic weights: eq. 3.13, one actuator exceeds its limit
            expect = np.array([F_a**2, F_b**2]) * (F_a + F_b) / (F_a**2 + F_b**2)
            assert f == pytest.approx(expect, abs=1e-6) and f[1] > F_b


@pytest.fixture(scope="module")
def climbing_qp(body, make_trajectory):
    from pipeline.body import body_data

    q = make_trajectory(body, n=200, amplitude=0.15, seed=3)
    v, a = finite_differences(body, q, 0.01)
    alpha = np.ones((200, 4))
    alpha[60:120, 2] = 0.0  # right hand off the wall
    alpha[130:, 0] = np.linspace(1, 0, 70)  # right foot leaving
    terms = dynamics_terms(body, body_data(body), q, v, a)
    return assemble_qp(terms, climbing_contacts(alpha), torque_weights(body, "limb"))


def test_fast_equals_quadprog_and_proxsuite(climbing_qp):
    f_fast, status, _ = solve_fast(climbing_qp)
    f_qp, status_qp = solve_reference(climbing_qp, "quadprog")
    f_px, status_px = solve_reference(climbing_qp, "proxsuite")
    assert np.all(status == OK) and np.all(status_qp == OK) and np.all(status_px == OK)
    active = (np.einsum("kpm,km->kp", climbing_qp.G, f_qp) > -1e-6).any(axis=1)
    assert active.sum() > 10  # the cones bind on part of the trajectory
    scale = 1.0 + np.abs(f_qp).max()
    assert np.abs(f_fast - f_qp).max() < 1e-5 * scale
    assert np.abs(f_fast - f_px).max() < 1e-4 * scale


def test_fast_is_feasible_and_exact_on_equalities(climbing_qp):
    f, _, _ = solve_fast(climbing_qp)
    assert np.abs(np.einsum("krm,km->kr", climbing_qp.A, f) - climbing_qp.b).max() < 1e-6
    assert (np.einsum("kpm,km->kp", climbing_qp.G, f) - climbing_qp.u).max() < 1e-8


def test_infeasible_frame_is_reported():
    # one unknown f >= 0 (G f <= 0 with G = -1) but the equality asks for f = -1
    qp = QPBatch(
        np.ones((1, 1, 1)),
        np.zeros((1, 1)),
        np.ones((1, 1, 1)),
        -np.ones((1, 1)),
        -np.ones((1, 1, 1)),
        np.zeros((1, 1)),
    )
    f, status, _ = solve_fast(qp)
    assert status[0] == INFEASIBLE and np.isnan(f).all()
    assert solve_reference(qp)[1][0] == INFEASIBLE
