"""The spatial path q(s), s in [0, 1]: fine IK-corrected samples and their smooth interpolation."""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin
from scipy.interpolate import CubicSpline

from pipeline.body import BodyModel

__all__ = ["Path"]


@dataclass(frozen=True)
class Path:
    """q(s) for one route.

    Attributes
    ----------
    s : ndarray, shape (n_f,)
        Fine grid of [0, 1].
    q : ndarray, shape (n_f, nq)
        Configurations on the grid (quaternion signs made continuous).
    s_keys : ndarray, shape (N_keys,)
        Parametric coordinates of the keyposes (regular).
    quat_slices : tuple[slice, ...]
        q slices holding unit quaternions (root orientation and ball joints).
    """

    s: np.ndarray
    q: np.ndarray
    s_keys: np.ndarray
    quat_slices: tuple[slice, ...]

    @classmethod
    def from_samples(cls, body: BodyModel, s: np.ndarray, q: np.ndarray, s_keys: np.ndarray) -> Path:
        """Build from samples; quaternion signs are flipped so successive samples agree."""
        slices = tuple([slice(3, 7)] + [sl for j, sl in body.idx_q.items() if j != "root" and sl.stop - sl.start == 4])
        q = np.array(q, float)
        for sl in slices:
            dots = np.sum(q[1:, sl] * q[:-1, sl], axis=1)
            sign = np.cumprod(np.where(dots < 0, -1.0, 1.0))
            q[1:, sl] *= sign[:, None]
        return cls(np.asarray(s, float), q, np.asarray(s_keys, float), slices)

    @cached_property
    def _spline(self) -> CubicSpline:
        return CubicSpline(self.s, self.q, axis=0)

    def __call__(self, s: np.ndarray) -> np.ndarray:
        """q at ``s`` (N,) -> (N, nq); s is clipped to [0, 1], quaternions renormalised."""
        q = self._spline(np.clip(np.asarray(s, float), 0.0, 1.0))
        for sl in self.quat_slices:
            q[..., sl] /= np.linalg.norm(q[..., sl], axis=-1, keepdims=True)
        return q

    def derivatives(self, body: BodyModel, s: np.ndarray, eps: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
        """Tangent-space dq/ds and d2q/ds2 at ``s`` (N, nv) each, by central differences on the group."""
        lo, hi = np.clip(s - eps, 0.0, 1.0), np.clip(s + eps, 0.0, 1.0)
        mid = 0.5 * (lo + hi)
        qm, q0, qp = self(lo), self(mid), self(hi)
        model = body.model
        d1 = np.stack([pin.difference(model, a, b) for a, b in zip(qm, q0, strict=True)]) / (mid - lo)[:, None]
        d2 = np.stack([pin.difference(model, a, b) for a, b in zip(q0, qp, strict=True)]) / (hi - mid)[:, None]
        return 0.5 * (d1 + d2), (d2 - d1) / (0.5 * (hi - lo))[:, None]
