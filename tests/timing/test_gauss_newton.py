"""The default timing solver: exact forward-mode derivatives, the Gauss-Newton model, bounded LM."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.timing import TimingConfig, solve_window
from pipeline.timing._levenberg import levenberg_marquardt
from pipeline.timing._problem import TimingProblem
from pipeline.timing._sampling import resample, resample_jacobian
from pipeline.timing._solvers import adaptive_gradient_descent
from pipeline.timing._tangent import frame_jacobian


def test_resample_jacobian_is_exact():
    x = np.random.default_rng(3).uniform(0.02, 0.3, 11)
    s, jac = resample_jacobian(x, 37)
    assert np.allclose(s, resample(x, 37).s_id, atol=1e-14) and jac.shape == (37, 11)
    e = 1e-6  # central differences of scipy's spline (the faithful resampling)
    ref = np.stack(
        [
            (resample(x + e * np.eye(11)[i], 37).s_id - resample(x - e * np.eye(11)[i], 37).s_id) / (2 * e)
            for i in range(11)
        ],
        1,
    )
    assert np.allclose(jac, ref, atol=1e-8)
    values, none = resample_jacobian(x, 37, jacobian=False)
    assert none is None and np.array_equal(values, s)
    with pytest.raises(ValueError, match="N_x >= 3"):
        resample_jacobian(np.array([0.1, 0.2]), 10)


def test_frame_jacobian_matches_finite_differences(toy_physics):
    """Every frame's torques, forces and cost terms against central differences of the forward pass
    in s_{k-1}, s_k, s_{k+1} (perturbed one frame at a time) and dt, active sets held fixed."""
    P = TimingProblem(toy_physics(), 10, 40)
    ts = resample(np.random.default_rng(4).uniform(0.05, 0.15, 10), 40)
    st = P._forward(ts.s_id, ts.dt)
    fj = frame_jacobian(st, P._holds, P._w_tau, P.physics.n_root)
    assert fj.du.shape == (40, fj.u.shape[1], 4) and np.allclose(fj.q.sum(0), np.concatenate([st.tt, st.tf]))

    def terms(s, dt):
        P._qp.active = st_active.copy()
        o = P._forward(s, dt)
        return np.concatenate([o.tau, o.f], 1)

    st_active, e = P._qp.active.copy(), 1e-5
    for j in (0, 7, 20, 39):
        d = np.zeros(40)
        d[j] = e
        fd = (terms(ts.s_id + d, ts.dt) - terms(ts.s_id - d, ts.dt)) / (2 * e)
        for k in (j - 1, j, j + 1):
            if 0 <= k < 40:
                assert np.allclose(fj.du[k, :, j - k + 1], fd[k], rtol=1e-4, atol=1e-5 * np.abs(fd).max())
    fd_dt = (terms(ts.s_id, ts.dt + e) - terms(ts.s_id, ts.dt - e)) / (2 * e)
    assert np.allclose(fj.du[:, :, 3], fd_dt, rtol=1e-4, atol=1e-5 * np.abs(fd_dt).max())


def test_gauss_newton_model_gradient_and_curvature(toy_physics):
    P = TimingProblem(toy_physics(), 12, 48)
    x = np.random.default_rng(2).uniform(0.05, 0.15, 12)
    F, g, H = P.gauss_newton(x)
    v, gv = P.value_and_grad(x)
    assert np.isclose(F, v**2) and np.allclose(g, 2 * v * gv, rtol=1e-8, atol=1e-10 * np.abs(g).max())
    assert np.allclose(H, H.T) and np.linalg.eigvalsh(H).min() >= -1e-9 * np.abs(H).max()
    assert np.isclose(P.fast_value(x), v)


def test_gauss_newton_gradient_with_the_drift_term(toy_physics):
    few = TimingProblem(toy_physics(), 12, 10, drift_weight=1e-2)
    x = np.array([0.05, 0.15] * 6)
    few.set_drift_scale(x)
    F, g, _ = few.gauss_newton(x)
    v, gv = few.value_and_grad(x)
    assert np.isclose(F, v**2) and np.allclose(g, 2 * v * gv, rtol=1e-7, atol=1e-9 * np.abs(g).max())


def test_levenberg_marquardt_solves_a_bounded_least_squares_problem():
    """F = |A x - b|^2 with the unconstrained optimum partly below the bound: LM lands on the
    projected optimum, with the bounded variables at the bound."""
    rng = np.random.default_rng(5)
    A = rng.normal(size=(20, 6))
    x_true = np.array([0.3, 0.2, -0.5, 0.4, 0.1, -0.2])
    b = A @ x_true

    def model(x):
        r = A @ x - b
        return float(r @ r), 2 * A.T @ r, 2 * A.T @ A

    res = levenberg_marquardt(model, lambda x: model(x)[0], np.full(6, 0.5), bounds=(1e-3, 5.0), rtol=1e-10)
    assert res.success and np.all(res.x >= 1e-3)
    from scipy.optimize import lsq_linear

    ref = lsq_linear(A, b, bounds=(1e-3, 5.0)).x
    assert np.allclose(res.x, ref, atol=1e-5) and res.evals < 100


def test_gauss_newton_beats_reference_on_toy(toy_physics):
    P = TimingProblem(toy_physics(), 8, 32)
    x0 = np.full(8, 0.1)
    ref = adaptive_gradient_descent(P.cost, x0, max_evals=1500)
    res = solve_window(P, x0, TimingConfig(solver="gauss_newton", subkeys_per_interval=2))
    assert P.cost(res.x) <= 0.2 * ref.value and res.evals < ref.evals / 2  # the reference stalls early here


def test_faithful_check_trusts_the_fast_cost_only_where_both_agree():
    from types import SimpleNamespace

    from pipeline.timing._optimize import _no_worse_than_starts
    from pipeline.timing._solvers import SolveResult

    calls = []

    def faithful(x):
        calls.append(x)
        return float(np.sum((x - 0.3) ** 2)) + 1.0

    res = SolveResult(np.full(4, 0.3), 1.0, 10, 5, 0.1, True, "converged")
    agree = SimpleNamespace(cost=faithful, fast_value=faithful)
    assert _no_worse_than_starts(agree, res, [np.full(4, 0.1)]) is res and len(calls) == 3  # 1 faithful + 2 fast
    calls.clear()
    disagree = SimpleNamespace(cost=faithful, fast_value=lambda x: 0.5 * faithful(x))  # a model 2x off
    assert _no_worse_than_starts(disagree, res, [np.full(4, 0.1)]) is res
    assert len(calls) == 3 and np.allclose(calls[-1], 0.1)  # the start evaluated on the faithful cost


def test_levenberg_marquardt_keeps_a_floor_that_moves_with_x():
    """Each x_i >= 0.2 mean(x) (the aliasing guard's shape): the unconstrained optimum has x_0 = 0,
    the guarded one stops at the moving floor (a guard: the floor is a bound at each step, so the
    others end near 1, not at the exact KKT point 0.9917 of the coupled constraint)."""
    target = np.array([0.0, 1.0, 1.0, 1.0])

    def model(x):
        r = x - target
        return float(r @ r), 2 * r, 2 * np.eye(4)

    floor = lambda x: 0.2 * float(np.mean(x))  # noqa: E731
    res = levenberg_marquardt(
        model, lambda x: model(x)[0], np.full(4, 0.5), bounds=(1e-3, 5.0), rtol=1e-12, floor=floor
    )
    assert np.all(res.x >= floor(res.x) * (1 - 1e-6)) and np.isclose(res.x[0], floor(res.x), rtol=1e-6)
    assert np.allclose(res.x[1:], 1.0, atol=0.01)
    free = levenberg_marquardt(model, lambda x: model(x)[0], np.full(4, 0.5), bounds=(1e-3, 5.0), rtol=1e-12)
    assert np.isclose(free.x[0], 1e-3)
