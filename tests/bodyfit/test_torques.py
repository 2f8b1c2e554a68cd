"""The physics re-fit's joint-torque term (``pipeline.bodyfit._torques``): values, exact Jacobians, effect."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin

from pipeline.body import ClimberConfig, build_body_model, default_pose
from pipeline.bodyfit import BodyFitConfig, make_fit_model
from pipeline.bodyfit._refine import torque_scale
from pipeline.bodyfit._terms import FrameEvidence
from pipeline.bodyfit._torques import ForceModel, torque_rows
from pipeline.bodyfit._window import _Problem, fit_window
from pipeline.dynamics import DynamicsConfig, configured_contacts, dynamics_terms, torque_bounds, torque_weights

DT = 1.0 / 30.0


def _numeric(fn, x: np.ndarray, step) -> np.ndarray:
    eps = 1e-6
    return np.array([(fn(step(x, eps * e)) - fn(step(x, -eps * e))) / (2 * eps) for e in np.eye(len(x))]).T


def test_the_torques_are_the_dynamics_stages_and_their_jacobians_are_exact():
    body = build_body_model(ClimberConfig())
    model, data, rng = body.model, body.model.createData(), np.random.default_rng(7)
    q = pin.integrate(model, default_pose(body), rng.normal(0.0, 0.3, model.nv))
    v, a = rng.normal(0.0, 1.0, model.nv), rng.normal(0.0, 2.0, model.nv)
    forces = rng.normal(0.0, 200.0, (4, 3))
    scale = np.r_[np.zeros(6), 1.0 / torque_bounds(body, "mcgill")]  # the joint torques' rows only
    frames = body.contact_frame_ids
    r, dq, dv, da, _ = torque_rows(model, data, q, v, a, frames, forces, scale)
    terms = dynamics_terms(body, model.createData(), q[None], v[None], a[None])  # tau = h_tau - J_tau^T f
    generalised = terms.h[0] - np.einsum("iab,ia->b", terms.J[0], forces)
    np.testing.assert_allclose(r, scale[6:] * generalised[6:], atol=1e-9)
    with_root = np.r_[np.full(6, 0.1), scale[6:]]  # the root rows too: the wrench the forces leave, root frame
    r_root, dq_root = torque_rows(model, data, q, v, a, frames, forces, with_root)[:2]
    np.testing.assert_allclose(r_root, with_root * generalised, atol=1e-9)

    def root_rows(d: np.ndarray) -> np.ndarray:
        return torque_rows(model, model.createData(), pin.integrate(model, q, d), v, a, frames, forces, with_root)[0]

    root_numeric = _numeric(root_rows, np.zeros(model.nv), lambda x, s: x + s)
    assert np.abs(dq_root - root_numeric).max() < 1e-6 * np.abs(root_numeric).max()

    def rows(qq, vv, aa):
        return torque_rows(model, model.createData(), qq, vv, aa, frames, forces, scale)[0]

    numeric_q = _numeric(lambda d: rows(pin.integrate(model, q, d), v, a), np.zeros(model.nv), lambda x, s: x + s)
    numeric_v = _numeric(lambda x: rows(q, x, a), v, lambda x, s: x + s)
    numeric_a = _numeric(lambda x: rows(q, v, x), a, lambda x, s: x + s)
    for analytic, numeric in ((dq, numeric_q), (dv, numeric_v), (da, numeric_a)):
        assert np.abs(analytic - numeric).max() < 1e-6 * np.abs(numeric).max()
    # without the wall-frame correction (each force turning with its joint) the q Jacobian is wrong
    uncorrected = dq - _turning(body, q, forces, scale)
    assert np.abs(uncorrected - numeric_q).max() > 1e3 * np.abs(dq - numeric_q).max()


def _turning(body, q: np.ndarray, forces: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """The part of the q Jacobian that holds each force fixed in the wall frame (``_torques``' correction)."""
    model, data = body.model, body.model.createData()
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    out = np.zeros((model.nv, model.nv))
    for frame, f in zip(body.contact_frame_ids, forces, strict=True):
        joint = model.frames[frame].parentJoint
        J_p = pin.getFrameJacobian(model, data, frame, pin.LOCAL_WORLD_ALIGNED)[:3]
        J_w = pin.getJointJacobian(model, data, joint, pin.WORLD)[3:]
        out -= J_p.T @ pin.skew(f) @ J_w
    return scale[6:, None] * out[6:]


def _evidence(fm, q: np.ndarray, weight: float) -> list[FrameEvidence]:
    """Every landmark of ``q`` (W, nq) seen from 4 m in front of the wall at ``weight`` / px."""
    K = np.array([[800.0, 0.0, 320.0], [0.0, 800.0, 240.0], [0.0, 0.0, 1.0]])
    R, t = np.diag([1.0, -1.0, -1.0]), np.array([0.0, 1.0, 4.0])  # looking at the wall (z out of it)
    data, out = fm.model.createData(), []
    for qk in q:
        pin.framesForwardKinematics(fm.model, data, qk)
        P = np.array([data.oMf[f].translation for f in fm.landmark_frames]) @ R.T + t
        px = P[:, :2] / P[:, 2:3] * 800.0 + K[:2, 2]
        m, n_depth = fm.n_landmarks, len(fm.depth_pairs)
        out.append(FrameEvidence(px, np.full(m, weight), np.full((4, 3), np.nan), np.zeros(n_depth),
                                 np.zeros(n_depth), K, R, t, np.array([0.0, 0.0, 1.0]), -1.0))  # fmt: skip
    return out


def _hang(body, w: int) -> tuple[np.ndarray, np.ndarray]:
    """A still body (W, nq), 0.4 m out from the wall, and forces (4, 3): the hands carry its weight."""
    q0 = default_pose(body)
    q0[:3] = [0.0, 1.0, 0.4]
    forces = np.zeros((4, 3))
    forces[2:, 1] = 0.5 * body.mass * 9.81
    return np.repeat(q0[None], w, axis=0), forces


def _assert_exact_gradient(problem: _Problem, q: np.ndarray, f: np.ndarray | None = None) -> None:
    """The window's gradient at ``q`` (and the forces ``f``, when they are unknowns) against central
    differences of its cost, the poses stepped on the manifold."""
    nv, nb = problem.fm.model.nv, problem.nb
    g = (problem.evaluate(q) if f is None else problem.evaluate(q, f))[2]

    def cost(step: np.ndarray) -> float:
        step = step.reshape(len(q), nb)
        moved = np.array([pin.integrate(problem.fm.model, qk, dk) for qk, dk in zip(q, step[:, :nv], strict=True)])
        return (problem.evaluate(moved) if f is None else problem.evaluate(moved, f + step[:, nv:].reshape(f.shape)))[0]

    numeric = _numeric(cost, np.zeros(len(q) * nb), lambda x, s: x + s)
    assert np.abs(numeric - g).max() < 1e-4 * np.abs(g).max()


def _moved_hang(seed: int):
    """A 5-frame hang with every pose moved a little at random: body, fit model, poses, forces, rng."""
    body = build_body_model(ClimberConfig())
    fm = make_fit_model(body, BodyFitConfig())
    q, forces = _hang(body, 5)
    rng = np.random.default_rng(seed)
    q = np.array([pin.integrate(fm.model, qk, rng.normal(0.0, 0.05, fm.model.nv)) for qk in q])
    return body, fm, q, forces, rng


def test_the_windows_gradient_with_the_torque_rows_is_exact():
    body, fm, q, forces, _ = _moved_hang(2)
    scale = np.r_[np.full(6, 0.05), 1.0 / torque_bounds(body, "mcgill")]  # root rows and torques
    ev = [replace(e, contact_forces=forces, torque_scale=scale) for e in _evidence(fm, q, 0.0)]  # no landmarks
    _assert_exact_gradient(_Problem(fm, ev, q[:0], DT * np.arange(len(q))), q)


def test_the_torque_term_lowers_the_torques_the_forces_leave():
    body = build_body_model(ClimberConfig())
    config = BodyFitConfig()
    fm = make_fit_model(body, config)
    q, forces = _hang(body, 8)  # the default pose's arms hang down: the hands' pull costs large torques
    bounds = np.r_[np.full(6, np.inf), torque_bounds(body, "mcgill")]  # joint torques only
    plain = _evidence(fm, q, 1.0 / (config.landmark_sigma * 100.0))  # a torso of ~100 px
    times = DT * np.arange(len(q))

    def torques(qq: np.ndarray) -> np.ndarray:
        """(W,) the sum of squares of the torques over their bounds, the motion held still."""
        data, zero = fm.model.createData(), np.zeros(fm.model.nv)
        rows = [torque_rows(fm.model, data, qk, zero, zero, fm.contact_frames, forces, 1.0 / bounds)[0] for qk in qq]
        return (np.array(rows) ** 2).sum(1)

    seen = torques(fit_window(fm, plain, q, q[:0], times).q)
    assert np.median(seen) > 3.0  # the pose as seen needs torques beyond the bounds
    fitted = []
    for sigma in (1.0, 0.3):
        ev = [replace(e, contact_forces=forces, torque_scale=1.0 / (sigma * bounds)) for e in plain]
        fitted.append(torques(fit_window(fm, ev, q, q[:0], times).q))
    assert np.all(fitted[0] < 0.85 * seen)
    assert np.all(fitted[1] < 0.7 * fitted[0])  # a tighter sigma trades more of the image for torques


def test_the_dynamics_weighting_costs_torques_as_the_dynamics_qp_does():
    body = build_body_model(ClimberConfig())
    dynamics = DynamicsConfig()
    config = BodyFitConfig(physics_torque_weighting="dynamics", physics_torque_force_sigma_n=20.0)
    tau = np.random.default_rng(4).normal(0.0, 50.0, body.nv - 6)
    w_tau = torque_weights(body, dynamics.torque_weighting, source=dynamics.torque_limits)
    # one sigma of the residual costs the QP what 20 N at a free limb (weight 10^4, eq. 3.8) costs it
    scale = torque_scale(body, config.model_copy(update={"physics_torques": True}), dynamics)
    np.testing.assert_array_equal(scale[:6], 0.0)  # no root rows unless asked for
    np.testing.assert_allclose(((scale[6:] * tau) ** 2).sum(), (w_tau * tau**2).sum() / (1e4 * 20.0**2))
    both = BodyFitConfig(physics_torques=True, physics_root_rows=True, physics_torque_sigma=2.0)
    bounds = torque_scale(body, both, dynamics)
    np.testing.assert_allclose(bounds[6:], 0.5 / torque_bounds(body, dynamics.torque_limits))
    np.testing.assert_allclose(bounds[:6], 1.0 / np.repeat([both.physics_force_balance_sigma_n,
                                                            both.physics_moment_sigma_nm], 3))  # fmt: skip
    root_only = torque_scale(body, BodyFitConfig(physics_root_rows=True), dynamics)
    assert (root_only[:6] > 0).all() and (root_only[6:] == 0).all()


def test_the_windows_gradient_with_the_forces_as_unknowns_is_exact():
    body, fm, q, forces, rng = _moved_hang(8)
    f = forces + rng.normal(0.0, 30.0, (len(q), 4, 3))
    facets = np.zeros((4, 8, 3))
    facets[:2] = configured_contacts(np.ones((1, 4)), DynamicsConfig()).cone_rows(1)[0]  # the feet's cones
    model = ForceModel(np.array([1.0, 1.0, 0.01, 0.01]), facets, 1.0)
    scale = np.r_[np.full(6, 0.05), 1.0 / torque_bounds(body, "mcgill")]
    ev = [replace(e, contact_forces=forces, torque_scale=scale, force_model=model) for e in _evidence(fm, q, 0.0)]
    problem = _Problem(fm, ev, q[:0], DT * np.arange(len(q)))
    assert problem.nb == fm.model.nv + 12
    _assert_exact_gradient(problem, q, f)


def test_with_the_forces_as_unknowns_the_fit_moves_the_load_off_a_free_limb():
    body = build_body_model(ClimberConfig())
    config = BodyFitConfig()
    fm = make_fit_model(body, config)
    q, _ = _hang(body, 8)
    on_foot = np.zeros((4, 3))
    on_foot[0, 1] = body.mass * 9.81  # the whole weight on the right foot, which is off its hold
    free_foot = ForceModel(np.array([1.0 / 5.0, 1e-4, 1e-4, 1e-4]), np.zeros((4, 8, 3)), 1.0)  # RF free: 5 N a sigma
    scale = np.r_[np.full(6, 1.0), np.zeros(body.nv - 6)]  # the root balance only, 1 N (N m) a sigma
    plain = _evidence(fm, q, 1.0 / (config.landmark_sigma * 100.0))
    ev = [replace(e, contact_forces=on_foot, torque_scale=scale, force_model=free_foot) for e in plain]
    problem = _Problem(fm, ev, q[:0], DT * np.arange(len(q)))
    f0 = np.repeat(on_foot[None], len(q), axis=0)
    cost0 = problem.evaluate(q, f0)[0]
    longer = replace(fm, config=config.model_copy(update={"max_nfev": 30}))
    fit = fit_window(longer, ev, q, q[:0], DT * np.arange(len(q)))
    inner = fit.forces[1:-1]  # the end frames have no second difference, so no root rows
    assert fit.cost < 0.01 * cost0
    assert np.all(np.linalg.norm(inner[:, 0], axis=1) < 0.05 * body.mass * 9.81)  # the free foot let go
    np.testing.assert_allclose(inner[:, 1:, 1].sum(1), body.mass * 9.81, rtol=0.05)  # the limbs on holds carry it
