"""One-Euro filter: smooths a still point, follows a moving one, restarts on bad time steps."""

from __future__ import annotations

import numpy as np

from pipeline.pose2d import OneEuroParams, one_euro_step


def _run(xs: np.ndarray, dt: float, params: OneEuroParams, scale: float = 100.0) -> np.ndarray:
    state, out = None, []
    for k, x in enumerate(xs):
        state = one_euro_step(state, x, k * dt, scale, params)
        out.append(state.x)
    return np.array(out)


def test_constant_input_is_unchanged():
    xs = np.tile([[10.0, 20.0], [30.0, 40.0]], (50, 1, 1))
    out = _run(xs, 1 / 30, OneEuroParams())
    assert out.shape == xs.shape
    np.testing.assert_allclose(out, xs)


def test_jitter_of_a_still_point_is_reduced():
    rng = np.random.default_rng(0)
    xs = 100.0 + rng.normal(0.0, 1.0, size=(300, 3, 2))
    out = _run(xs, 1 / 30, OneEuroParams(min_cutoff_hz=0.5, beta=5.0))
    assert np.std(out[100:]) < 0.5 * np.std(xs[100:])


def test_higher_beta_lags_less_on_fast_motion():
    t = np.arange(60) / 30
    xs = np.stack([300.0 * t, np.zeros_like(t)], axis=1)[:, None, :]  # 3 sizes per second
    lag = {b: abs(_run(xs, 1 / 30, OneEuroParams(0.05, b))[-1, 0, 0] - xs[-1, 0, 0]) for b in (0.0, 80.0)}
    assert lag[80.0] < 0.1 * lag[0.0]
    assert lag[80.0] < 5.0  # pixels, at 300 px/s


def test_time_going_backwards_restarts_the_filter():
    p = OneEuroParams()
    s = one_euro_step(None, np.zeros((1, 2)), 1.0, 100.0, p)
    s = one_euro_step(s, np.full((1, 2), 50.0), 0.5, 100.0, p)
    np.testing.assert_allclose(s.x, 50.0)
    np.testing.assert_allclose(s.dx, 0.0)
