"""Inverse dynamics: physical identities, symmetry, eq. 3.8, infeasible inputs, shapes and errors."""

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import body_data, pose_from_rotations, with_contact_points
from pipeline.dynamics import (
    INFEASIBLE,
    OK,
    UNSUPPORTED,
    ContactSpec,
    DynamicsConfig,
    analysis_availability,
    availability_to_weight,
    climbing_contacts,
    configured_contacts,
    dynamics_terms,
    finite_differences,
    inverse_dynamics,
    torque_weights,
    trajectory_inverse_dynamics,
)
from pipeline.errors import InputError


def _random_state(body, rng):
    q = pin.integrate(body.model, pose_from_rotations(body, (0, 1, 0.3), {}), rng.normal(size=body.nv) * 0.4)
    return q, rng.normal(size=body.nv)


def _forward(body, data, q, v, f_world, fid):
    """Acceleration under random torques and a world force f at frame fid (pinocchio ABA)."""
    tau = np.concatenate([np.zeros(6), np.random.default_rng(1).normal(size=body.nv - 6) * 5])
    pin.framesForwardKinematics(body.model, data, q)
    frame = body.model.frames[fid]
    oMj = data.oMi[frame.parentJoint]
    f_local = oMj.rotation.T @ f_world
    p_local = frame.placement.translation
    fext = [pin.Force.Zero() for _ in range(body.model.njoints)]
    fext[frame.parentJoint] = pin.Force(f_local, np.cross(p_local, f_local))
    return pin.aba(body.model, data, q, v, tau, pin.StdVec_Force(fext)), tau


def _one_point(body, name, unilateral=False):
    single = with_contact_points(body, {name: ("r_hand", np.array([0.0, -0.1, 0.0]))})
    spec = ContactSpec(
        np.full((1, 1), 1e-4),
        np.ones((1, 1), bool),
        np.array([[0.0, 1.0, 0.0]]),
        np.array([0.8]),
        np.array([unilateral]),
    )
    return single, spec


def test_single_contact_gives_m_times_acom_minus_g(body):
    single, spec = _one_point(body, "RH")
    data, rng = body_data(single), np.random.default_rng(0)
    for _ in range(3):
        q, v = _random_state(single, rng)
        f_true = rng.normal(size=3) * 300
        a, tau_true = _forward(single, data, q, v, f_true, single.contact_frame_ids[0])
        res = inverse_dynamics(single, data, q[None], v[None], a[None], spec, torque_weights(single, "uniform"))
        pin.centerOfMass(single.model, data, q, v, a)
        expect = single.mass * (data.acom[0] - single.model.gravity.linear)
        assert res.status[0] == OK and res.residual[0] < 1e-6
        assert res.f[0, 0] == pytest.approx(expect, abs=1e-6) and res.f[0, 0] == pytest.approx(f_true, abs=1e-6)
        assert res.tau[0] == pytest.approx(tau_true[6:], abs=1e-6)


def test_residual_and_cones_on_random_feasible_trajectories(body, data, make_trajectory):
    for seed in range(3):
        q = make_trajectory(body, n=80, amplitude=0.12, seed=seed)
        v, a = finite_differences(body, q, 0.01)
        alpha = np.random.default_rng(seed).uniform(0.0, 1.0, size=(80, 4))
        res = inverse_dynamics(body, data, q, v, a, climbing_contacts(alpha), torque_weights(body, "limb"))
        assert res.f.shape == (80, 4, 3) and res.tau.shape == (80, 43) and res.status.shape == (80,)
        assert np.all(res.status == OK)
        assert res.residual.max() < 1e-6 and res.friction_violation.max() < 1e-8
        # eq. 3.1 with pinocchio directly: M a + h - S' tau - J' f = 0
        k = 40
        h = pin.rnea(body.model, data, q[k], v[k], a[k])
        Jf = dynamics_terms(body, data, q[k : k + 1], v[k : k + 1], a[k : k + 1]).Jc[0].T @ res.f[k].ravel()
        assert np.abs(h - np.concatenate([np.zeros(6), res.tau[k]]) - Jf).max() < 1e-6


def _hang_pose(body):
    arms = {"r_shoulder": (0, 0, 2.9), "l_shoulder": (0, 0, -2.9), "r_elbow": 0.3, "l_elbow": 0.3}
    return pose_from_rotations(body, (0.0, 1.0, 0.3), arms)


def test_static_symmetric_two_hand_hang_gives_equal_hand_forces(body, data):
    q = _hang_pose(body)[None]
    zero = np.zeros((1, body.nv))
    res = inverse_dynamics(
        body, data, q, zero, zero, climbing_contacts(np.array([[0.0, 0.0, 1.0, 1.0]])), torque_weights(body, "limb")
    )
    f_rh, f_lh = res.f[0, 2], res.f[0, 3]
    assert f_rh == pytest.approx(f_lh * [-1, 1, 1], abs=1e-6)  # mirror images
    assert f_rh[1] + f_lh[1] == pytest.approx(body.mass * 9.81, rel=0.05)  # feet (W = 1e4) take the rest


def test_eq_3_8_transition_is_log_linear_over_250_ms():
    t = np.arange(0.0, 2.0, 0.005)
    alpha = analysis_availability(t, [[(0.5, 1.5)]], transition_s=0.25)[:, 0]
    w = availability_to_weight(alpha)
    at = lambda s: w[np.argmin(np.abs(t - s))]  # noqa: E731
    assert at(0.2) == pytest.approx(1e4) and at(0.5) == pytest.approx(1e4)
    assert at(0.625) == pytest.approx(1.0) and at(0.75) == pytest.approx(1e-4) and at(1.0) == pytest.approx(1e-4)
    assert at(1.375) == pytest.approx(1.0) and at(1.6) == pytest.approx(1e4)
    ramp = (t >= 0.5) & (t <= 0.75)
    assert np.allclose(np.diff(np.log10(w[ramp])), -8 * 0.005 / 0.25)  # linear in the exponent


def test_no_contact_while_not_falling_is_reported_not_crashing(body, data):
    q = _hang_pose(body)[None]
    zero = np.zeros((1, body.nv))
    spec = climbing_contacts(np.zeros((1, 4)))
    res = inverse_dynamics(body, data, q, zero, zero, spec, torque_weights(body), unsupported_tol_n=10.0)
    assert res.status[0] == UNSUPPORTED and not res.success[0]
    assert res.unsupported_force[0] > 0.5 * body.mass * 9.81


def test_free_fall_without_contact_is_fine(body, data):
    q = _hang_pose(body)
    v = np.zeros(body.nv)
    a = pin.aba(body.model, data, q, v, np.zeros(body.nv))
    res = inverse_dynamics(
        body,
        data,
        q[None],
        v[None],
        a[None],
        climbing_contacts(np.zeros((1, 4))),
        torque_weights(body),
        unsupported_tol_n=1.0,
    )
    assert res.status[0] == OK and np.abs(res.f).max() < 1e-6


def test_feet_cannot_pull_the_body_down_faster_than_gravity(body, data):
    feet = with_contact_points(body, {"RF": ("r_foot", np.zeros(3)), "LF": ("l_foot", np.zeros(3))})
    q = _hang_pose(feet)[None]
    a = np.zeros((1, feet.nv))
    a[0, 1] = -2 * 9.81  # pelvis accelerating down at 2 g
    spec = ContactSpec(
        np.full((1, 2), 1e-4), np.ones((1, 2), bool), np.array([[0, 1.0, 0]] * 2), np.full(2, 0.8), np.ones(2, bool)
    )
    res = inverse_dynamics(feet, body_data(feet), q, np.zeros((1, feet.nv)), a, spec, torque_weights(feet))
    assert res.status[0] == INFEASIBLE and np.isnan(res.f).all()


@pytest.mark.parametrize("weighting", ["uniform", "limb", "linear", "quadratic"])
def test_trajectory_inverse_dynamics_all_weightings(body, data, make_trajectory, weighting):
    q = make_trajectory(body, n=40, seed=4)
    t = np.arange(40) * 0.02
    cfg = DynamicsConfig(torque_weighting=weighting, ankle_weights=weighting != "limb")
    res, v, a = trajectory_inverse_dynamics(body, data, t, q, configured_contacts(np.ones((40, 4)), cfg), cfg)
    assert v.shape == a.shape == (40, 49) and np.all(res.success)
    assert res.residual.max() < 1e-6 and res.friction_violation.max() < 1e-8


def test_torque_bounds_use_reference_solver(body, data, make_trajectory):
    q = make_trajectory(body, n=20, seed=5)
    cfg = DynamicsConfig(torque_bounds=True)
    res, _, _ = trajectory_inverse_dynamics(
        body, data, np.arange(20) * 0.02, q, configured_contacts(np.ones((20, 4)), cfg), cfg
    )
    assert res.n_fallback == 0 and res.f.shape == (20, 4, 3)


def test_shape_errors(body, data):
    q = _hang_pose(body)[None]
    with pytest.raises(InputError, match="expected"):
        inverse_dynamics(
            body,
            data,
            q,
            np.zeros((1, 3)),
            np.zeros((1, body.nv)),
            climbing_contacts(np.ones((1, 4))),
            torque_weights(body),
        )
    with pytest.raises(InputError, match="contact weights"):
        inverse_dynamics(
            body,
            data,
            q,
            np.zeros((1, body.nv)),
            np.zeros((1, body.nv)),
            climbing_contacts(np.ones((2, 4))),
            torque_weights(body),
        )
    with pytest.raises(InputError, match="alpha must be"):
        climbing_contacts(np.ones((2, 3)))
    with pytest.raises(InputError, match="unknown QP solver"):
        inverse_dynamics(
            body,
            data,
            q,
            np.zeros((1, body.nv)),
            np.zeros((1, body.nv)),
            climbing_contacts(np.ones((1, 4))),
            torque_weights(body),
            solver="cvx",
        )
