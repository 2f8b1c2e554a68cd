"""One timing problem on a fixed path: the faithful cost (reference) and its fast exact-gradient twin.

The physics comes from an adapter (:class:`FramePhysics`) wrapping :mod:`pipeline.dynamics`:
it evaluates the thesis's cost on regular frames (finite-difference velocities, the per-frame QP
in synthesis mode) and provides the fine-grid tables and the QP's active sets for the fast cost.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pipeline.timing._adjoint import FrameState, TableSplines, cost_backward, cost_forward
from pipeline.timing._cones import FrameCones
from pipeline.timing._cost import CostBreakdown, cost_terms, total_cost
from pipeline.timing._kkt import ActiveSetQP
from pipeline.timing._sampling import resample, resample_jacobian
from pipeline.timing._tables import PathTables
from pipeline.timing._tangent import frame_jacobian

__all__ = ["FramePhysics", "FrameTerms", "TimingProblem"]


@dataclass(frozen=True)
class FrameTerms:
    """Per-frame dynamics of one timing: torques (N, n_tau), N m; forces (N, 3 n_c), N; alpha (N, n_c)."""

    tau: np.ndarray
    f: np.ndarray
    alpha: np.ndarray


class FramePhysics(Protocol):
    """What the timing problem needs from the physics core for one path."""

    tables: PathTables
    holds: np.ndarray  # (n_h, 3) hold points, m
    w_tau: np.ndarray  # (n_tau,) diagonal of W_tau
    n_root: int

    def frames(self, s: np.ndarray, dt: float) -> FrameTerms:
        """The thesis's per-frame inverse dynamics at path coordinates ``s`` (N,), step ``dt``."""

    cones: FrameCones  # friction-cone rows of each frame, from the hold each foot is nearest

    def active_sets(self, h: np.ndarray, J: np.ndarray, w_f: np.ndarray, G: np.ndarray) -> np.ndarray:
        """Active facets (N, m) of the frame QPs solved by the dynamics core."""


class TimingProblem:
    """Cost of the intervals ``x`` on the sub-path ``s_range`` of one path (eq. 4.3-4.28).

    Parameters
    ----------
    physics : FramePhysics
        The physics adapter of the path.
    n_x, n_id : int
        Number of intervals and of inverse-dynamics frames.
    s_range : (float, float)
        Sub-path optimised (a window of the segmented optimisation); default the whole path.
    drift_weight : float
        Weight of the drift regulariser, used only when ``n_id <= n_x`` (§4.4.2).
    """

    def __init__(self, physics: FramePhysics, n_x: int, n_id: int, *, s_range=(0.0, 1.0), drift_weight=0.0):
        if n_x < 3 or n_id < 3:
            raise ValueError(f"need n_x >= 3 and n_id >= 3, got n_x={n_x}, n_id={n_id}")
        self.physics, self.n_x, self.n_id = physics, n_x, n_id
        self.s0, self.s1 = float(s_range[0]), float(s_range[1])
        self.drift = drift_weight if n_id <= n_x else 0.0
        self._splines = TableSplines(physics.tables)
        self._holds = np.asarray(physics.holds, float)
        self._w_tau = np.asarray(physics.w_tau, float)
        self._qp = ActiveSetQP(physics.cones, self._w_tau, physics.n_root, physics.active_sets)
        self._ref2 = 1.0
        self._last: tuple[np.ndarray, FrameState] | None = None  # x and forward state of the last fast_value
        self.n_faithful = 0
        self.n_fast = 0

    def set_drift_scale(self, x0: np.ndarray) -> None:
        """Scale the drift regulariser by the cost at ``x0`` (so its weight is relative)."""
        self._ref2 = self.breakdown(x0).total ** 2

    # -- faithful (reference) cost ---------------------------------------------------------------
    def breakdown(self, x: np.ndarray) -> CostBreakdown:
        """Eq. 4.28 and its parts, with the thesis's per-frame dynamics."""
        self.n_faithful += 1
        ts = resample(x, self.n_id)
        fr = self.physics.frames(self.s0 + (self.s1 - self.s0) * ts.s_id, ts.dt)
        return total_cost(*cost_terms(fr.tau, fr.f, fr.alpha, ts.dt, self.physics.w_tau))

    def cost(self, x: np.ndarray) -> float:
        """Objective of the reference solver: eq. 4.28 (+ the drift term when active)."""
        c = self.breakdown(x).total
        return float(np.sqrt(c**2 + self._drift_np(x))) if self.drift else c

    # -- fast twin with exact gradients --------------------------------------------------------------
    def value_and_grad(self, x: np.ndarray) -> tuple[float, np.ndarray]:
        """Objective on the affine time-law model and its exact gradient (hand-written adjoint,
        chained with the exact resampling Jacobian)."""
        self.n_fast += 1
        s_unit, ds_dx = resample_jacobian(x, self.n_id)
        st = self._forward(self.s0 + (self.s1 - self.s0) * s_unit, float(np.sum(x)) / (self.n_id - 1))
        g_s, g_dt = cost_backward(st, self._holds, self._w_tau, self.physics.n_root)
        val2 = float((st.tt**2).sum() + (st.tf**2).sum())
        grad2 = (self.s1 - self.s0) * (ds_dx.T @ g_s) + g_dt / (self.n_id - 1)
        if self.drift:
            val2, grad2 = val2 + self._drift_np(x), grad2 + self._drift_grad(x)
        val = np.sqrt(val2)
        return float(val), grad2 / (2.0 * val)

    def fast_value(self, x: np.ndarray) -> float:
        """Objective on the affine time-law model, without its gradient (line searches, scalings)."""
        self.n_fast += 1
        s_unit, _ = resample_jacobian(x, self.n_id, jacobian=False)
        st = self._forward(self.s0 + (self.s1 - self.s0) * s_unit, float(np.sum(x)) / (self.n_id - 1))
        self._last = (np.array(x, float), st)
        val2 = float((st.tt**2).sum() + (st.tf**2).sum())
        return float(np.sqrt(val2 + self._drift_np(x))) if self.drift else float(np.sqrt(val2))

    def gauss_newton(self, x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Squared objective F = c^2 (+ drift), its exact gradient and a Gauss-Newton Hessian.

        c^2 = sum_j r_j^2 with r_j = sum_k q_kj (q: a frame's weighted squared torque or air-contact
        force, :mod:`_tangent`), so d2F ~ 2 Jr^T Jr + 2 sum_j r_j d2r_j, d2r_j ~ 2 sum_k w_kj du_kj du_kj^T:
        the inner squares linearised, positive semi-definite. Frame k depends on s_{k-1..k+1} and dt
        only, so the frames' 4x4 blocks are contracted with the resampling Jacobian.
        """
        s_unit, ds_dx = resample_jacobian(x, self.n_id)
        if self._last is not None and np.array_equal(self._last[0], x):
            st = self._last[1]  # a solver's accepted trial point: its forward pass is already done
        else:
            self.n_fast += 1
            st = self._forward(self.s0 + (self.s1 - self.s0) * s_unit, float(np.sum(x)) / (self.n_id - 1))
        self._last = None
        fj = frame_jacobian(st, self._holds, self._w_tau, self.physics.n_root)
        S = _stencil(ds_dx * (self.s1 - self.s0), self.n_id)  # (N, 4, N_x)
        r = fj.q.sum(0)
        n, n_x = S.shape[0], S.shape[2]
        Jr = fj.dq.transpose(1, 0, 2).reshape(r.size, 4 * n) @ S.reshape(4 * n, n_x)
        B = (fj.du * (4.0 * r * fj.weight)[..., None]).transpose(0, 2, 1) @ fj.du  # (N, 4, 4)
        F, g = float(r @ r), 2.0 * Jr.T @ r
        H = 2.0 * Jr.T @ Jr + 2.0 * S.reshape(4 * n, n_x).T @ (B @ S).reshape(4 * n, n_x)
        if self.drift:
            F, g, H = F + self._drift_np(x), g + self._drift_grad(x), H + self._drift_hess(x)
        return F, g, H

    def fast_breakdown(self, x: np.ndarray) -> CostBreakdown:
        """Eq. 4.28 on the affine model (to compare with :meth:`breakdown`)."""
        ts = resample(x, self.n_id)
        st = self._forward(self.s0 + (self.s1 - self.s0) * ts.s_id, ts.dt)
        return total_cost(st.tt, st.tf)

    @property
    def n_resolved(self) -> int:
        """Frame QPs re-solved by the dynamics core because a cached active set was not optimal."""
        return self._qp.n_resolved

    def _forward(self, s: np.ndarray, dt: float) -> FrameState:
        return cost_forward(self._splines, s, dt, self._holds, self._w_tau, self.physics.n_root, self._qp)

    def _drift_np(self, x: np.ndarray) -> float:
        return float(self.drift * self._ref2 * np.sum(np.diff(x) ** 2) / np.mean(x) ** 2 / x.size)

    def _drift_grad(self, x: np.ndarray) -> np.ndarray:
        m, dx = np.mean(x), np.diff(x)
        return (
            2.0
            * self.drift
            * self._ref2
            * (np.diff(-dx, prepend=0.0, append=0.0) / m**2 - np.sum(dx**2) / (m**3 * x.size))
            / x.size
        )

    def _drift_hess(self, x: np.ndarray) -> np.ndarray:
        """Gauss-Newton part (the mean's change along x is neglected)."""
        D = np.diff(np.eye(x.size), axis=0)
        return 2.0 * self.drift * self._ref2 * (D.T @ D) / np.mean(x) ** 2 / x.size


def _stencil(ds_dx: np.ndarray, n_id: int) -> np.ndarray:
    """(N, 4, N_x): derivatives of (s_{k-1}, s_k, s_{k+1}, dt) of every frame k w.r.t. x (0 beyond the ends)."""
    pad = np.pad(ds_dx, ((1, 1), (0, 0)))
    return np.stack([pad[:-2], pad[1:-1], pad[2:], np.full_like(ds_dx, 1.0 / (n_id - 1))], 1)
