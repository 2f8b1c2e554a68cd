"""Quantities precomputed once per path on a fine s grid, interpolated differentiably in s.

The path q(s) does not depend on the timing, so everything the inverse dynamics needs along it is
tabulated once: the mass matrix M(s), the Coriolis term per unit s'^2 ``c_cor = C(q, q') q'``,
gravity g(s), contact Jacobians and points, and a Euclidean chart of the path, the development
``phi(s) = sum of pinocchio.difference`` between successive grid configurations. The fast cost
then reproduces the reference's finite differences exactly in the chart (v = dphi / dt,
a = d2phi / dt^2) and h = M a + c_cor s'^2 + g, affine in the time law (§4.3.1). The sample points
s_k(x) move with x, hence cubic-spline interpolation, differentiable in s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from scipy.interpolate import CubicSpline

__all__ = ["PathTables", "SplineTable", "StackedSplines"]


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

    def splines(self) -> dict[str, SplineTable]:
        """One :class:`SplineTable` per table."""
        return {k: SplineTable(self.s, getattr(self, k)) for k in ("M", "c_cor", "g", "J", "p", "phi")}


class StackedSplines:
    """All the tables of one path as a single flat cubic spline, evaluated once per call.

    Same values as one :class:`SplineTable` per table (each column is its own spline), but one
    gather and one polynomial evaluation; the gradient in s is the analytic derivative of the
    pieces (a custom autograd function), so autograd never traces the (N, D) intermediates.

    Parameters
    ----------
    tables : PathTables
    names : tuple of str
        Attributes of ``tables`` stacked, in order.
    """

    def __init__(self, tables: PathTables, names=("M", "c_cor", "g", "J", "p", "phi")) -> None:
        vals = [getattr(tables, k) for k in names]
        self.shapes = {k: v.shape[1:] for k, v in zip(names, vals, strict=True)}
        flat = np.concatenate([v.reshape(v.shape[0], -1) for v in vals], 1)
        self._cols = torch.from_numpy(np.flatnonzero((flat != 0).any(0)))  # zero columns stay zero
        self._flat = SplineTable(tables.s, flat[:, self._cols.numpy()])
        self._width = flat.shape[1]
        c = self._flat.c.numpy()
        self._c = torch.from_numpy(np.ascontiguousarray(c.transpose(1, 0, 2)))  # (n_f - 1, 4, nnz)
        self._dc = torch.from_numpy(np.ascontiguousarray(np.stack([3 * c[0], 2 * c[1], c[2]], 1)))

    def __call__(self, s: torch.Tensor) -> dict[str, torch.Tensor]:
        """Every table at ``s`` (N,): name -> (N, *shape); differentiable in ``s``."""
        out = _SplineEval.apply(s, self._flat.s, self._c, self._dc, self._cols, self._width)
        parts = torch.split(out, [int(np.prod(shape)) for shape in self.shapes.values()], 1)
        return {k: v.reshape(-1, *shape) for (k, shape), v in zip(self.shapes.items(), parts, strict=True)}


class _SplineEval(torch.autograd.Function):
    """Piecewise cubic (N, D) at s (N,) and its s-derivative for the backward pass."""

    @staticmethod
    def forward(ctx, s, grid, c, dc, cols, width):
        i = torch.clamp(torch.searchsorted(grid, s.detach(), right=True) - 1, 0, grid.numel() - 2)
        u = (s.detach() - grid[i])[:, None]
        ci = c.index_select(0, i)
        ctx.save_for_backward(u, dc.index_select(0, i), cols)
        out = s.new_zeros(s.numel(), width)
        out[:, cols] = ((ci[:, 0] * u + ci[:, 1]) * u + ci[:, 2]) * u + ci[:, 3]
        return out

    @staticmethod
    def backward(ctx, grad):
        u, di, cols = ctx.saved_tensors
        ds = (di[:, 0] * u + di[:, 1]) * u + di[:, 2]
        return (grad[:, cols] * ds).sum(1), None, None, None, None, None
