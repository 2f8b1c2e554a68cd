"""The four samplings of the timing problem (§4.3.1-4.3.3, eq. 4.3-4.8).

``s_keys`` (keyposes), ``s_subkeys`` (sub-keyposes, the ends of the optimisation intervals ``x``),
``t_id``/``s_id`` (regular inverse-dynamics frames) and the output frames at a chosen fps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.linalg import solve_banded

from pipeline.errors import ConfigError

__all__ = ["TimeSampling", "resample", "resample_jacobian", "sample_counts", "subkey_grid"]


@dataclass(frozen=True)
class TimeSampling:
    """Regular inverse-dynamics frames of one timing ``x``.

    Attributes
    ----------
    t_subkeys, s_subkeys : ndarray, shape (N_x + 1,)
        Sub-keypose times (eq. 4.3), s and their parametric coordinates.
    t_id, s_id : ndarray, shape (N_id,)
        Regular frame times (eq. 4.6), s, and their parametric coordinates (eq. 4.7), clipped to [0, 1].
    dt : float
        Inverse-dynamics time step Delta_id = T / (N_id - 1) (eq. 4.5), s.
    """

    t_subkeys: np.ndarray
    s_subkeys: np.ndarray
    t_id: np.ndarray
    s_id: np.ndarray
    dt: float

    @property
    def T(self) -> float:  # noqa: N802 (thesis symbol)
        """Total time (eq. 4.4), s."""
        return float(self.t_subkeys[-1])


def sample_counts(n_keys: int, subkeys_per_interval: int, id_frames_per_x: float) -> tuple[int, int]:
    """``(N_x, N_id)`` for ``n_keys`` keyposes: N_x = k (N_keys - 1), N_id = round(r N_x) (§4.4.2)."""
    if n_keys < 2:
        raise ConfigError(f"timing needs at least 2 keyposes, got {n_keys}")
    n_x = subkeys_per_interval * (n_keys - 1)
    return n_x, max(3, round(id_frames_per_x * n_x))


def subkey_grid(n_x: int) -> np.ndarray:
    """Regular parametric coordinates of the N_x + 1 sub-keyposes, shape (N_x + 1,)."""
    return np.linspace(0.0, 1.0, n_x + 1)


def resample(x: np.ndarray, n_id: int) -> TimeSampling:
    """Regular frames of the timing ``x`` (eq. 4.3-4.7; Matlab ``spline`` = not-a-knot cubic).

    Parameters
    ----------
    x : ndarray, shape (N_x,)
        Positive intervals between sub-keyposes, s.
    n_id : int
        Number of inverse-dynamics frames N_id.
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1 or x.size < 1 or np.any(x <= 0):
        raise ValueError(f"Parameter 'x' must be a 1-D array of positive intervals, got shape {x.shape}")
    t_sub = np.concatenate([[0.0], np.cumsum(x)])
    s_sub = subkey_grid(x.size)
    t_id = np.linspace(0.0, t_sub[-1], n_id)
    if x.size >= 3:
        s_id = CubicSpline(t_sub, s_sub, bc_type="not-a-knot")(t_id)
    else:
        s_id = np.interp(t_id, t_sub, s_sub)
    return TimeSampling(t_sub, s_sub, t_id, np.clip(s_id, 0.0, 1.0), t_sub[-1] / (n_id - 1))


def resample_jacobian(x: np.ndarray, n_id: int, *, jacobian: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """``s_id`` of :func:`resample` and its exact Jacobian ``d s_id / d x``, (N_id,) and (N_id, N_x).

    Forward-mode through the not-a-knot slopes and the Hermite form of the spline (N_x >= 3);
    frames clipped to [0, 1] have zero derivative. ``dt`` = T / (N_id - 1) is linear in x.
    ``jacobian=False``: the values only (None for the Jacobian), without scipy's spline overhead.
    """
    x = np.asarray(x, dtype=float)
    n = x.size
    if n < 3:
        raise ValueError(f"resample_jacobian needs N_x >= 3 intervals, got {n}")
    t = np.concatenate([[0.0], np.cumsum(x)])
    s = subkey_grid(n)
    d, dd = _slopes_tangent(x, s, jacobian)
    t_id = np.linspace(0.0, t[-1], n_id)
    i = np.clip(np.searchsorted(t, t_id, side="right") - 1, 0, n - 1)
    h = x[i]
    u = (t_id - t[i]) / h
    h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
    s_id = h00 * s[i] + h10 * h * d[i] + h01 * s[i + 1] + h11 * h * d[i + 1]
    if not jacobian:
        return np.clip(s_id, 0.0, 1.0), None
    eye = np.eye(n)
    du = (np.linspace(0.0, 1.0, n_id)[:, None] - (np.arange(n) < i[:, None]) - u[:, None] * eye[i]) / h[:, None]
    slope_u = (
        (6 * u**2 - 6 * u) * (s[i] - s[i + 1]) + (3 * u**2 - 4 * u + 1) * h * d[i] + (3 * u**2 - 2 * u) * h * d[i + 1]
    )
    jac = (
        slope_u[:, None] * du
        + h10[:, None] * (eye[i] * d[i, None] + h[:, None] * dd[i])
        + h11[:, None] * (eye[i] * d[i + 1, None] + h[:, None] * dd[i + 1])
    )
    inside = (s_id >= 0.0) & (s_id <= 1.0)
    return np.clip(s_id, 0.0, 1.0), jac * inside[:, None]


def _slopes_tangent(x: np.ndarray, s: np.ndarray, jacobian: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """Not-a-knot knot slopes d (n+1,) of (t(x), s) and d d / d x (n+1, n) (tridiagonal system)."""
    h, delta = x, np.diff(s) / x
    diag = np.concatenate([[h[1]], 2 * (h[:-1] + h[1:]), [h[-2]]])
    upper, lower = np.concatenate([[h[0] + h[1]], h[:-1]]), np.concatenate([h[1:], [h[-1] + h[-2]]])
    num0 = (3 * h[0] + 2 * h[1]) * h[1] * delta[0] + h[0] ** 2 * delta[1]
    num1 = h[-1] ** 2 * delta[-2] + (2 * h[-2] + 3 * h[-1]) * h[-2] * delta[-1]
    den0, den1 = h[0] + h[1], h[-2] + h[-1]
    b = np.concatenate([[num0 / den0], 3 * (h[1:] * delta[:-1] + h[:-1] * delta[1:]), [num1 / den1]])
    banded = np.zeros((3, x.size + 1))
    banded[0, 1:], banded[1], banded[2, :-1] = upper, diag, lower
    d = solve_banded((1, 1), banded, b)
    if not jacobian:
        return d, None
    n = x.size
    I = np.eye(n)  # noqa: E741 (tangents of h = x along every direction)
    dd_ = -(np.diff(s) / x**2)[:, None] * I
    d_num0 = (
        (3 * I[0] + 2 * I[1]) * h[1] * delta[0]
        + (3 * h[0] + 2 * h[1]) * (I[1] * delta[0] + h[1] * dd_[0])
        + 2 * h[0] * I[0] * delta[1]
        + h[0] ** 2 * dd_[1]
    )
    d_num1 = (
        2 * h[-1] * I[-1] * delta[-2]
        + h[-1] ** 2 * dd_[-2]
        + (2 * I[-2] + 3 * I[-1]) * h[-2] * delta[-1]
        + (2 * h[-2] + 3 * h[-1]) * (I[-2] * delta[-1] + h[-2] * dd_[-1])
    )
    db = np.concatenate(
        [
            [d_num0 / den0 - num0 * (I[0] + I[1]) / den0**2],
            3 * (I[1:] * delta[:-1, None] + h[1:, None] * dd_[:-1] + I[:-1] * delta[1:, None] + h[:-1, None] * dd_[1:]),
            [d_num1 / den1 - num1 * (I[-2] + I[-1]) / den1**2],
        ]
    )
    d_diag = np.concatenate([I[1:2], 2 * (I[:-1] + I[1:]), I[-2:-1]])
    d_upper, d_lower = np.concatenate([I[0:1] + I[1:2], I[:-1]]), np.concatenate([I[1:], I[-1:] + I[-2:-1]])
    dA_d = d_diag * d[:, None]
    dA_d[:-1] += d_upper * d[1:, None]
    dA_d[1:] += d_lower * d[:-1, None]
    return d, solve_banded((1, 1), banded, db - dA_d)
