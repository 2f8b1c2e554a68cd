"""One-Euro filter (Casiez et al., CHI 2012) over many 2D points, on real (variable) timestamps.

Each coordinate is low-pass filtered with a cutoff that grows with its speed:
``cutoff = min_cutoff + beta * |speed|``, so a still limb is smoothed hard and a fast one barely
lags. As in MediaPipe's pose filtering, speeds are measured in *person sizes* per second
(``scale`` = the person's size in pixels this frame), which makes ``beta`` independent of the
image resolution and of the climber's distance to the camera.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["OneEuroParams", "OneEuroState", "one_euro_step"]


@dataclass(frozen=True)
class OneEuroParams:
    """min_cutoff_hz, beta (per person size per second), d_cutoff_hz: see the module docstring."""

    min_cutoff_hz: float = 0.05
    beta: float = 80.0
    d_cutoff_hz: float = 1.0


@dataclass(frozen=True)
class OneEuroState:
    """Filtered values x (P, 2) pixels, their speed dx (P, 2) in sizes/s, at time t (s)."""

    x: np.ndarray
    dx: np.ndarray
    t: float


def _alpha(cutoff_hz: np.ndarray | float, dt: float) -> np.ndarray:
    tau = 1.0 / (2.0 * np.pi * np.asarray(cutoff_hz))
    return 1.0 / (1.0 + tau / dt)


def one_euro_step(
    state: OneEuroState | None, x: np.ndarray, t: float, scale: float, params: OneEuroParams
) -> OneEuroState:
    """Filter one new sample ``x`` (P, 2) taken at ``t`` seconds; ``state`` None starts afresh.

    A sample whose time does not advance (dt <= 0) restarts the filter at ``x``.

    >>> s = one_euro_step(None, np.zeros((1, 2)), 0.0, 100.0, OneEuroParams())
    >>> s = one_euro_step(s, np.ones((1, 2)), 1 / 30, 100.0, OneEuroParams())
    >>> bool(0.0 < s.x[0, 0] < 1.0)
    True
    """
    x = np.asarray(x, float)
    if state is None or t - state.t <= 0 or state.x.shape != x.shape:
        return OneEuroState(x.copy(), np.zeros_like(x), t)
    dt = t - state.t
    speed = (x - state.x) / (dt * max(scale, 1e-9))
    a_d = _alpha(params.d_cutoff_hz, dt)
    dx = a_d * speed + (1 - a_d) * state.dx
    a = _alpha(params.min_cutoff_hz + params.beta * np.abs(dx), dt)
    return OneEuroState(a * x + (1 - a) * state.x, dx, t)
