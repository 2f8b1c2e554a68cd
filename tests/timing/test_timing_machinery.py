"""Timing machinery on a toy path: samplings, cost, KKT derivatives, both solvers."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.errors import ConfigError
from pipeline.timing._cost import availability, contact_weights, cost_terms, sigmoid, total_cost
from pipeline.timing._kkt import ActiveSetQP, cone_rays, independent_active_rows, kkt_solve, optimality_violated
from pipeline.timing._problem import TimingProblem
from pipeline.timing._sampling import resample, resample_jacobian, sample_counts, subkey_grid
from pipeline.timing._solvers import adaptive_gradient_descent, lbfgs
from pipeline.timing._tables import PathTables, TableSplines


def test_sample_counts_and_grid():
    assert sample_counts(8, 4, 4.0) == (28, 112)  # example 1 of §4.4.2: N_x = 28, N_id ~ 4 N_x
    assert np.allclose(subkey_grid(4), [0, 0.25, 0.5, 0.75, 1])
    with pytest.raises(ConfigError, match="at least 2 keyposes"):
        sample_counts(1, 4, 4.0)


def test_resample_properties():
    x = np.random.default_rng(0).uniform(0.02, 0.3, 12)
    ts = resample(x, 40)
    assert ts.s_id.shape == (40,) and np.isclose(ts.T, x.sum()) and np.isclose(ts.dt, x.sum() / 39)
    assert ts.s_id[0] == 0.0 and ts.s_id[-1] == 1.0
    assert np.allclose(np.interp(ts.t_subkeys, ts.t_id, ts.s_id), ts.s_subkeys, atol=0.05)
    const = resample(np.full(12, 0.1), 25)  # a constant timing is a constant-speed path
    assert np.allclose(const.s_id, np.linspace(0, 1, 25))
    with pytest.raises(ValueError, match="positive intervals"):
        resample(np.array([0.1, -0.1, 0.1]), 10)


def test_resample_jacobian_matches_scipy_and_gradient():
    x = np.random.default_rng(1).uniform(0.02, 0.3, 9)
    s, jac = resample_jacobian(x, 30)
    assert np.allclose(s, resample(x, 30).s_id, atol=1e-13) and np.isclose(resample(x, 30).dt, x.sum() / 29)
    g = jac.T @ (3 * s**2)  # gradient of sum(s_id^3)
    e = 1e-6
    fd = [
        ((resample(x + e * np.eye(9)[i], 30).s_id ** 3).sum() - (resample(x - e * np.eye(9)[i], 30).s_id ** 3).sum())
        / (2 * e)
        for i in range(9)
    ]
    assert np.allclose(g, fd, rtol=1e-5, atol=1e-6)


def test_sigmoid_and_weights():
    assert np.isclose(availability(0.01, 0.01), 0.99, atol=0.005)  # §4.3.4: 1 cm, 1 cm/s -> 0.99
    assert sigmoid(1.0) < 1e-10 and np.isclose(contact_weights(1.0), 1e-4) and np.isclose(contact_weights(0.0), 1e4)


def test_cost_terms_shapes_and_values():
    tau, f, alpha = np.ones((5, 3)), np.full((5, 6), 2.0), np.array([[1.0, 0.0]] * 5)
    tt, tf = cost_terms(tau, f, alpha, 0.1, np.array([1.0, 2.0, 3.0]))
    assert tt.shape == (3,) and tf.shape == (6,)
    assert np.allclose(tt, [0.5, 1.0, 1.5]) and np.allclose(tf, [0, 0, 0, 2, 2, 2])
    assert np.isclose(total_cost(tt, tf).total, np.sqrt(np.sum(tt**2) + np.sum(tf**2)))


def test_table_splines_match_one_cubic_spline_per_table(toy_physics):
    from scipy.interpolate import CubicSpline

    tables = toy_physics(seed=1).tables  # c_cor is all zeros: exercises the skipped zero columns
    s = np.random.default_rng(1).uniform(0, 1, 9)
    val, der = TableSplines(tables)(s)
    for k, v in val.items():
        ref = CubicSpline(tables.s, getattr(tables, k), axis=0)
        assert v.shape == der[k].shape == (9, *getattr(tables, k).shape[1:])
        assert np.allclose(v, ref(s), rtol=1e-12, atol=1e-12) and np.allclose(der[k], ref(s, 1), rtol=1e-10, atol=1e-10)
    assert np.allclose(val["M"], val["M"].transpose(0, 2, 1))  # upper triangle mirrored
    bad = PathTables(tables.s[::-1], tables.M, tables.c_cor, tables.g, tables.J, tables.p, tables.phi)
    with pytest.raises(ValueError, match="strictly increasing"):
        TableSplines(bad)


def test_kkt_solve_matches_qp(toy_physics):
    toy, rng = toy_physics(seed=3), np.random.default_rng(3)
    h = rng.normal(size=(6, 8)) * 100
    J = np.repeat(toy.J0[None], 6, 0)
    w_f = np.repeat(10.0 ** rng.uniform(-4, 4, (6, 4)), 3, 1)
    G = toy.cones.rows(np.zeros((6, 4), int))
    f_qp, active = toy.solve(h, J, w_f, G)
    G2, act2 = independent_active_rows(G, active)
    K, f, lam, mu = kkt_solve(h, J, w_f, toy.w_tau, G2, act2, 6)
    assert K.shape[0] == 6 and K.shape[1] == K.shape[2] <= 12 + 6 + 8 and np.allclose(K, K.transpose(0, 2, 1))
    assert f.shape == (6, 12) and lam.shape == (6, 6) and mu.shape == (6, 8)
    assert np.allclose(f, f_qp, atol=1e-6 * np.abs(f_qp).max())


def test_cone_rays_and_apex_optimality(toy_physics):
    G = toy_physics().cones.rows(np.zeros((1, 4), int))[0]
    rays = cone_rays(G)
    assert set(rays) == {0, 1} and all(r.shape == (4, 3) for r in rays.values())  # 4-facet pyramids
    for i, r in rays.items():
        assert (G[:, 3 * i : 3 * i + 3] @ r.T <= 1e-9).all() and np.allclose(np.linalg.norm(r, axis=1), 1.0)
    # contact 0 held at its apex (rows 0-2 replaced by f = 0): optimal iff nu lies in the polar cone
    Gs = np.repeat(G[None], 2, 0)
    active = np.zeros((2, 8), bool)
    active[:, :4] = True
    G2, act2 = independent_active_rows(Gs, active)
    replaced = act2 & (G2 != Gs).any(-1)
    mu = np.zeros((2, 8))
    mu[0, :3] = G[:4, 0:3].sum(0)  # a positive combination of the facet normals: optimal
    mu[1, :3] = -G[:4, 0:3].sum(0)  # pointing into the cone: the force should leave the apex
    bad = optimality_violated(Gs, active, replaced, np.zeros((2, 12)), mu, rays)
    assert bad.tolist() == [False, True]
    assert optimality_violated(Gs, active, replaced, np.zeros((2, 12)), mu).all()  # no rays: re-solve


def test_active_set_qp_repairs_stale_sets_like_the_qp(toy_physics):
    toy, rng = toy_physics(seed=5), np.random.default_rng(5)
    h = rng.normal(size=(20, 8)) * 100
    J = np.repeat(toy.J0[None], 20, 0)
    w_f = np.repeat(10.0 ** rng.uniform(-4, 4, (20, 4)), 3, 1)
    G = toy.cones.rows(np.zeros((1, 4), int))[0]
    qp = ActiveSetQP(toy.cones, toy.w_tau, 6, toy.active_sets)
    qp.active = np.zeros((20, 8), bool)  # stale: nothing active
    _, f, _, _ = qp(h, J, w_f, np.zeros((20, 4), int))
    f_qp, _ = toy.solve(h, J, w_f, np.repeat(G[None], 20, 0))
    assert np.allclose(f, f_qp, atol=1e-6 * np.abs(f_qp).max())
    assert qp.n_resolved < 20  # most frames repaired by active-set swaps, without the QP solver


def test_fast_cost_matches_faithful_and_gradient_is_exact(toy_physics):
    P = TimingProblem(toy_physics(), 12, 48)
    x = np.random.default_rng(2).uniform(0.05, 0.15, 12)
    faithful, fast = P.breakdown(x).total, P.fast_breakdown(x).total
    assert abs(fast - faithful) < 0.02 * faithful
    v, g = P.value_and_grad(x)
    e = 1e-6
    fd = np.array(
        [
            (P.value_and_grad(x + e * np.eye(12)[i])[0] - P.value_and_grad(x - e * np.eye(12)[i])[0]) / (2 * e)
            for i in range(12)
        ]
    )
    assert np.isclose(v, fast) and np.allclose(g, fd, rtol=1e-4, atol=1e-6 * np.abs(g).max())


def test_algorithm1_and_lbfgs_on_a_quadratic():
    target = np.linspace(0.05, 0.2, 6)
    F = lambda x: float(np.sum((x - target) ** 2) + 1.0)  # noqa: E731
    r = adaptive_gradient_descent(F, np.full(6, 0.1), max_evals=20000)
    assert r.success and np.allclose(r.x, target, atol=1e-3) and r.evals > 6
    l = lbfgs(lambda x: (F(x), 2 * (x - target)), np.full(6, 0.1))  # noqa: E741
    assert np.allclose(l.x, target, atol=1e-6) and l.evals < r.evals
    capped = adaptive_gradient_descent(F, np.full(6, 0.1), max_evals=20)
    assert not capped.success and "budget" in capped.reason


def test_lbfgs_beats_reference_on_toy(toy_physics):
    P = TimingProblem(toy_physics(), 8, 32)
    x0 = np.full(8, 0.1)
    ref = adaptive_gradient_descent(P.cost, x0, max_evals=1500)
    fast = lbfgs(P.value_and_grad, x0)
    assert P.cost(fast.x) <= 1.01 * ref.value and fast.evals < ref.evals


def test_best_scaling_finds_the_overall_speed():
    from pipeline.timing._optimize import best_scaling

    x0 = np.full(5, 0.1)
    F = lambda x: (x.sum() - 1.5) ** 2 + 1.0  # noqa: E731 - best total 1.5 s = 3 x0
    assert np.isclose(best_scaling(F, x0, (1e-3, 5.0)).sum(), 1.5, atol=0.02)
    assert np.array_equal(best_scaling(lambda x: 1.0, x0, (1e-3, 5.0)), x0)  # flat: keep x0


def test_drift_regulariser_only_when_frames_are_few(toy_physics):
    ph = toy_physics()
    x = np.array([0.05, 0.15] * 6)
    few = TimingProblem(ph, 12, 10, drift_weight=1e-2)
    many = TimingProblem(ph, 12, 48, drift_weight=1e-2)
    assert many.drift == 0.0 and many.cost(x) == many.breakdown(x).total
    few.set_drift_scale(x)
    assert few.cost(x) > few.breakdown(x).total
    v, g = few.value_and_grad(x)
    assert v > few.fast_breakdown(x).total and g.shape == (12,)


def test_solve_kkt_survives_a_singular_frame():
    from pipeline.timing._kkt import solve_kkt

    K = np.stack([np.eye(3) * 2.0, np.diag([1.0, 1.0, 0.0])])  # frame 1: a dependent (zero) row
    x = solve_kkt(K, np.ones((2, 3)))
    assert np.allclose(x[0], 0.5) and np.allclose(x[1], [1.0, 1.0, 0.0])


def test_solution_worse_than_its_start_on_the_faithful_cost_is_replaced():
    from types import SimpleNamespace

    from pipeline.timing._optimize import _no_worse_than_starts
    from pipeline.timing._solvers import SolveResult

    faithful = SimpleNamespace(cost=lambda x: float(np.sum((x - 0.3) ** 2)))
    bad = SolveResult(np.full(4, 2.0), 0.0, 10, 5, 0.1, True, "converged")
    out = _no_worse_than_starts(faithful, bad, [np.full(4, 0.1), np.full(4, 0.25)])
    assert np.allclose(out.x, 0.25) and not out.success and "kept start 2" in out.reason
    good = SolveResult(np.full(4, 0.3), 0.0, 10, 5, 0.1, True, "converged")
    assert _no_worse_than_starts(faithful, good, [np.full(4, 0.1)]) is good


def test_lbfgs_stops_when_progress_stalls():
    """An ill-conditioned bowl on top of a constant: with rtol the run ends once 10 iterations gain
    less than rtol of the value, long before scipy's own tolerances."""
    c = np.logspace(-6, 0, 60)

    def bowl(x):
        return float(1.0 + c @ x**2), 2.0 * c * x

    x0 = np.ones(60)
    full = lbfgs(bowl, x0, bounds=(-5.0, 5.0))
    early = lbfgs(bowl, x0, bounds=(-5.0, 5.0), rtol=1e-3)
    assert early.iterations < full.iterations and early.success and "improved <" in early.reason
    assert full.value <= early.value < 1.0 + 1e-2 < bowl(x0)[0]
