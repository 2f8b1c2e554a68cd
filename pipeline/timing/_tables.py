"""Quantities precomputed once per path on a fine s grid, interpolated differentiably in s.

The path q(s) does not depend on the timing, so everything the inverse dynamics needs along it is
tabulated once: the mass matrix M(s), the Coriolis term per unit s'^2 ``c_cor = C(q, q') q'``,
gravity g(s), contact Jacobians and points, and a Euclidean chart of the path, the development
``phi(s) = sum of pinocchio.difference`` between successive grid configurations. The fast cost
then reproduces the reference's finite differences exactly in the chart (v = dphi / dt,
a = d2phi / dt^2) and h = M a + c_cor s'^2 + g, affine in the time law (§4.3.1). The sample points
s_k(x) move with x, hence cubic-spline interpolation with its s-derivative for the gradient.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

__all__ = ["PathTables", "TableSplines"]


@dataclass(frozen=True)
class PathTables:
    """Fine-grid tables of one path (all in the wall frame W, SI).

    Attributes
    ----------
    s : ndarray, shape (n_f,)
        Grid.
    M : ndarray, shape (n_f, nv, nv)
        Joint-space mass matrix.
    c_cor, g : ndarray, shape (n_f, nv)
        Coriolis/centrifugal term per unit s'^2 and gravity term (N m or N).
    J : ndarray, shape (n_f, 3 n_c, nv)
        Stacked linear contact Jacobians (world-aligned), RF, LF, RH, LH.
    p : ndarray, shape (n_f, n_c, 3)
        Contact points, m.
    phi : ndarray, shape (n_f, nv)
        Development of the path: phi(s_j) - phi(s_i) ~ pinocchio.difference(q(s_i), q(s_j)).
    """

    s: np.ndarray
    M: np.ndarray
    c_cor: np.ndarray
    g: np.ndarray
    J: np.ndarray
    p: np.ndarray
    phi: np.ndarray


class TableSplines:
    """Cubic splines of every path table, evaluated with their s-derivative (numpy).

    Only the columns that are nonzero somewhere on the path are interpolated, and of the
    symmetric mass matrix only its upper triangle (mirrored on output).
    """

    NAMES = ("M", "c_cor", "g", "J", "p", "phi")

    def __init__(self, tables: PathTables) -> None:
        grid = np.asarray(tables.s, float)
        if grid.ndim != 1 or grid.size < 4 or np.any(np.diff(grid) <= 0):
            raise ValueError(f"PathTables.s must be a strictly increasing grid of >= 4 points, got {grid.shape}")
        vals = [getattr(tables, k) for k in self.NAMES]
        self.shapes = [v.shape[1:] for v in vals]
        self.sizes = [int(np.prod(sh)) for sh in self.shapes]
        flat = np.concatenate([v.reshape(v.shape[0], -1) for v in vals], 1)
        self.width = flat.shape[1]
        nv = vals[0].shape[1]
        lower = np.zeros(self.width, bool)
        lower[: nv * nv] = np.tril(np.ones((nv, nv), bool), -1).ravel()
        self.cols = np.flatnonzero((flat != 0).any(0) & ~lower)
        mirror = np.arange(nv * nv).reshape(nv, nv).T.ravel()  # column of M[j, i] for column of M[i, j]
        upper_off = self.cols[(self.cols < nv * nv) & (self.cols != mirror[np.minimum(self.cols, nv * nv - 1)])]
        # dense column j of the output = interpolated column take[j] (the last one is all zeros)
        self.take = np.full(self.width, self.cols.size)
        self.take[self.cols] = np.arange(self.cols.size)
        self.take[mirror[upper_off]] = np.searchsorted(self.cols, upper_off)
        c = CubicSpline(tables.s, flat[:, self.cols], axis=0).c  # (4, n_f - 1, nnz)
        self.grid = np.asarray(tables.s, float)
        self.c = np.ascontiguousarray(c.transpose(1, 0, 2))

    def __call__(self, s: np.ndarray) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
        """Values and s-derivatives at ``s`` (N,): two dicts name -> (N, *shape)."""
        i = np.clip(np.searchsorted(self.grid, s, side="right") - 1, 0, self.grid.size - 2)
        u = s - self.grid[i]
        U = np.zeros((s.size, 2, 4))
        U[:, 0] = np.stack([u**3, u**2, u, np.ones_like(u)], 1)
        U[:, 1, :3] = np.stack([3.0 * u**2, 2.0 * u, np.ones_like(u)], 1)
        vd = np.concatenate([U @ self.c[i], np.zeros((s.size, 2, 1))], 2)  # values and derivatives
        full = np.take(vd, self.take, axis=2)
        return self._split(full[:, 0]), self._split(full[:, 1])

    def _split(self, flat: np.ndarray) -> dict[str, np.ndarray]:
        parts = np.split(flat, np.cumsum(self.sizes)[:-1], axis=1)
        return {k: p.reshape(-1, *sh) for k, p, sh in zip(self.NAMES, parts, self.shapes, strict=True)}
