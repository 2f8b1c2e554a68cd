"""The four samplings of the timing problem (§4.3.1-4.3.3, eq. 4.3-4.8).

``s_keys`` (keyposes), ``s_subkeys`` (sub-keyposes, the ends of the optimisation intervals ``x``),
``t_id``/``s_id`` (regular inverse-dynamics frames) and the output frames at a chosen fps.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from scipy.interpolate import CubicSpline

from pipeline.errors import ConfigError

__all__ = ["TimeSampling", "resample", "sample_counts", "subkey_grid", "torch_resample"]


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


def torch_resample(x: torch.Tensor, n_id: int) -> tuple[torch.Tensor, torch.Tensor]:
    """Differentiable :func:`resample`: ``(s_id, dt)`` as torch tensors (same values, N_x >= 3)."""
    t = torch.cat([x.new_zeros(1), torch.cumsum(x, 0)])
    s = torch.linspace(0.0, 1.0, x.numel() + 1, dtype=x.dtype)
    d = _not_a_knot_slopes(t, s)
    t_id = torch.linspace(0.0, 1.0, n_id, dtype=x.dtype) * t[-1]
    i = torch.clamp(torch.searchsorted(t.detach(), t_id.detach(), right=True) - 1, 0, x.numel() - 1)
    h = x[i]
    u = (t_id - t[i]) / h
    h00, h10, h01, h11 = 2 * u**3 - 3 * u**2 + 1, u**3 - 2 * u**2 + u, -2 * u**3 + 3 * u**2, u**3 - u**2
    s_id = h00 * s[i] + h10 * h * d[i] + h01 * s[i + 1] + h11 * h * d[i + 1]
    return torch.clamp(s_id, 0.0, 1.0), t[-1] / (n_id - 1)


def _not_a_knot_slopes(t: torch.Tensor, s: torch.Tensor) -> torch.Tensor:
    """Knot slopes of the not-a-knot cubic spline through (t, s), shape (n,) (as scipy's CubicSpline).

    The system is tridiagonal; it is assembled from its three diagonals (cheap to differentiate).
    """
    h = t[1:] - t[:-1]
    delta = (s[1:] - s[:-1]) / h
    h0, h1, hl, hm = h[:1], h[1:2], h[-1:], h[-2:-1]
    diag = torch.cat([h1, 2 * (h[:-1] + h[1:]), hm])
    upper = torch.cat([h0 + h1, h[:-1]])
    lower = torch.cat([h[1:], hl + hm])
    A = torch.diag(diag) + torch.diag(upper, 1) + torch.diag(lower, -1)
    b = torch.cat([
        ((h0 + 2 * (h0 + h1)) * h1 * delta[:1] + h0**2 * delta[1:2]) / (h0 + h1),
        3 * (h[1:] * delta[:-1] + h[:-1] * delta[1:]),
        (hl**2 * delta[-2:-1] + (2 * (hm + hl) + hl) * hm * delta[-1:]) / (hm + hl),
    ])
    return torch.linalg.solve(A, b)
