"""Quantities precomputed once per path on a fine s grid, interpolated differentiably in s.

Along a fixed path q(s) the generalised forces are affine in the time law (§4.3.1):
``h = m(s) s'' + c(s) s'^2 + g(s)`` with ``m = M q'``, ``c = M q'' + C(q, q') q'`` and ``g`` the
gravity term. Sample points s_k(x) move with the timing, so m, c, g, the contact Jacobians and the
contact points are tabulated on a fine grid and interpolated by cubic splines (C^2 in s).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from scipy.interpolate import CubicSpline

__all__ = ["PathTables", "SplineTable"]


class SplineTable:
    """A cubic spline of an array-valued function of s, evaluated on torch tensors.

    Parameters
    ----------
    s : ndarray, shape (n_f,)
        Strictly increasing grid.
    values : ndarray, shape (n_f, *shape)
        Samples.
    """

    def __init__(self, s: np.ndarray, values: np.ndarray) -> None:
        s = np.asarray(s, float)
        if s.ndim != 1 or s.size < 4 or np.any(np.diff(s) <= 0):
            raise ValueError(f"Parameter 's' must be a strictly increasing grid of >= 4 points, got {s.shape}")
        if values.shape[0] != s.size:
            raise ValueError(f"Parameter 'values' must have {s.size} rows, got shape {values.shape}")
        self.s = torch.from_numpy(s)
        self.c = torch.from_numpy(np.ascontiguousarray(CubicSpline(s, values, axis=0).c))
        self.shape = values.shape[1:]

    def __call__(self, s: torch.Tensor) -> torch.Tensor:
        """Values at ``s`` (shape (N,)), shape (N, *shape); differentiable in ``s``."""
        i = torch.clamp(torch.searchsorted(self.s, s.detach(), right=True) - 1, 0, self.s.numel() - 2)
        u = (s - self.s[i]).reshape(-1, *([1] * len(self.shape)))
        c = self.c[:, i]
        return ((c[0] * u + c[1]) * u + c[2]) * u + c[3]


@dataclass(frozen=True)
class PathTables:
    """Fine-grid tables of one path (all in the wall frame W, SI).

    Attributes
    ----------
    s : ndarray, shape (n_f,)
        Grid.
    m, c, g : ndarray, shape (n_f, nv)
        Affine decomposition of h (N m or N per unit s'' and s'^2).
    J : ndarray, shape (n_f, 3 n_c, nv)
        Stacked linear contact Jacobians (world-aligned), RF, LF, RH, LH.
    p : ndarray, shape (n_f, n_c, 3)
        Contact points, m.
    """

    s: np.ndarray
    m: np.ndarray
    c: np.ndarray
    g: np.ndarray
    J: np.ndarray
    p: np.ndarray

    def splines(self) -> dict[str, SplineTable]:
        """One :class:`SplineTable` per table."""
        return {k: SplineTable(self.s, getattr(self, k)) for k in ("m", "c", "g", "J", "p")}
