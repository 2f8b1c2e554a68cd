"""Timing machinery on a toy path: samplings, cost, KKT derivatives, both solvers."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from pipeline.errors import ConfigError
from pipeline.timing._cost import availability, contact_weights, cost_terms, sigmoid, total_cost
from pipeline.timing._kkt import independent_active_rows, kkt_forces
from pipeline.timing._problem import TimingProblem
from pipeline.timing._sampling import resample, sample_counts, subkey_grid, torch_resample
from pipeline.timing._solvers import adaptive_gradient_descent, lbfgs
from pipeline.timing._tables import SplineTable, StackedSplines

torch.set_num_threads(1)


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


def test_torch_resample_matches_scipy_and_gradient():
    x = np.random.default_rng(1).uniform(0.02, 0.3, 9)
    s, dt = torch_resample(torch.tensor(x), 30)
    assert np.allclose(s.numpy(), resample(x, 30).s_id, atol=1e-13) and np.isclose(float(dt), x.sum() / 29)
    xt = torch.tensor(x, requires_grad=True)
    (g,) = torch.autograd.grad((torch_resample(xt, 30)[0] ** 3).sum(), xt)
    e = 1e-6
    fd = [((torch_resample(torch.tensor(x + e * np.eye(9)[i]), 30)[0] ** 3).sum()
           - (torch_resample(torch.tensor(x - e * np.eye(9)[i]), 30)[0] ** 3).sum()).item() / (2 * e) for i in range(9)]
    assert np.allclose(g.numpy(), fd, rtol=1e-5, atol=1e-6)


def test_sigmoid_and_weights():
    assert np.isclose(availability(0.01, 0.01), 0.99, atol=0.005)  # §4.3.4: 1 cm, 1 cm/s -> 0.99
    assert sigmoid(1.0) < 1e-10 and np.isclose(contact_weights(1.0), 1e-4) and np.isclose(contact_weights(0.0), 1e4)


def test_cost_terms_shapes_and_values():
    tau, f, alpha = np.ones((5, 3)), np.full((5, 6), 2.0), np.array([[1.0, 0.0]] * 5)
    tt, tf = cost_terms(tau, f, alpha, 0.1, np.array([1.0, 2.0, 3.0]))
    assert tt.shape == (3,) and tf.shape == (6,)
    assert np.allclose(tt, [0.5, 1.0, 1.5]) and np.allclose(tf, [0, 0, 0, 2, 2, 2])
    assert np.isclose(total_cost(tt, tf).total, np.sqrt(np.sum(tt**2) + np.sum(tf**2)))


def test_spline_table_interpolates_and_checks():
    s = np.linspace(0, 1, 21)
    tab = SplineTable(s, np.stack([np.sin(s), s**2], 1))
    q = torch.tensor([0.123, 0.5, 0.999])
    assert np.allclose(tab(q).numpy(), np.stack([np.sin(q.numpy()), q.numpy() ** 2], 1), atol=1e-6)
    with pytest.raises(ValueError, match="strictly increasing"):
        SplineTable(s[::-1], np.zeros((21, 2)))


def test_stacked_splines_equal_one_spline_per_table(toy_physics):
    tables = toy_physics(seed=1).tables  # c_cor is all zeros: exercises the skipped zero columns
    stacked, single = StackedSplines(tables), tables.splines()
    s = torch.tensor(np.random.default_rng(1).uniform(0, 1, 9), requires_grad=True)
    out = stacked(s)
    w = {k: torch.from_numpy(np.random.default_rng(2).normal(size=v.shape)) for k, v in out.items()}
    (g1,) = torch.autograd.grad(sum((w[k] * v).sum() for k, v in out.items()), s)
    (g2,) = torch.autograd.grad(sum((w[k] * single[k](s)).sum() for k in out), s)
    for k, v in out.items():
        assert v.shape == (9, *getattr(tables, k).shape[1:])
        assert torch.allclose(v, single[k](s), rtol=1e-12, atol=1e-12)
    assert torch.allclose(g1, g2, rtol=1e-10, atol=0.0)
    with pytest.raises(AttributeError, match="nope"):
        StackedSplines(tables, names=("M", "nope"))


def test_fast_cost_equals_the_per_table_evaluation(toy_physics):
    """The optimised evaluation (stacked splines, one KKT solve when the active sets hold) gives
    the value and gradient of the previous one (one autograd-traced spline per table)."""
    toy, rng = toy_physics(seed=4), np.random.default_rng(4)
    new, old = TimingProblem(toy, 12, 48), TimingProblem(toy, 12, 48)
    single = toy.tables.splines()
    old._splines = lambda s: {k: sp(s) for k, sp in single.items()}
    for x in [rng.uniform(0.05, 0.15, 12) for _ in range(4)]:
        (v1, g1), (v2, g2) = new.value_and_grad(x), old.value_and_grad(x)
        assert abs(v1 - v2) <= 1e-9 * abs(v2) and np.abs(g1 - g2).max() <= 1e-9 * np.abs(g2).max()


def test_kkt_matches_qp_and_gradient(toy_physics):
    toy = toy_physics(seed=3)
    rng = np.random.default_rng(3)
    h = rng.normal(size=(6, 8)) * 100
    J = np.repeat(toy.J0[None], 6, 0)
    w_f = np.repeat(10.0 ** rng.uniform(-4, 4, (6, 4)), 3, 1)
    G = toy.cones(np.zeros((6, 4, 3)))
    f_qp, active = toy.solve(h, J, w_f, G)
    G2, act2 = independent_active_rows(G, active)
    ht = torch.tensor(h, requires_grad=True)
    f, tau, _ = kkt_forces(ht, torch.tensor(J), torch.tensor(w_f), torch.tensor(toy.w_tau), torch.tensor(G2),
                        torch.tensor(act2))
    assert f.shape == (6, 12) and tau.shape == (6, 2)
    assert np.allclose(f.detach().numpy(), f_qp, atol=1e-6 * np.abs(f_qp).max())
    (g,) = torch.autograd.grad((tau**2).sum(), ht)
    assert torch.isfinite(g).all()


def test_fast_cost_matches_faithful_and_gradient_is_exact(toy_physics):
    P = TimingProblem(toy_physics(), 12, 48)
    x = np.random.default_rng(2).uniform(0.05, 0.15, 12)
    faithful, fast = P.breakdown(x).total, P.fast_breakdown(x).total
    assert abs(fast - faithful) < 0.02 * faithful
    v, g = P.value_and_grad(x)
    e = 1e-6
    fd = np.array([(P.value_and_grad(x + e * np.eye(12)[i])[0] - P.value_and_grad(x - e * np.eye(12)[i])[0]) / (2 * e)
                   for i in range(12)])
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
