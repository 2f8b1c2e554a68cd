"""One timing problem on a fixed path: the faithful cost (reference) and its fast exact-gradient twin.

The physics comes from an adapter (:class:`FramePhysics`) wrapping :mod:`pipeline.dynamics`:
it evaluates the thesis's cost on regular frames (finite-difference velocities, the per-frame QP
in synthesis mode) and provides the fine-grid tables and the QP's active sets for the fast cost.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import torch

from pipeline.timing._cost import CostBreakdown, availability, contact_weights, cost_terms, total_cost
from pipeline.timing._kkt import independent_active_rows, kkt_forces, optimality_violated
from pipeline.timing._sampling import resample, torch_resample
from pipeline.timing._tables import PathTables, StackedSplines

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

    def cones(self, p: np.ndarray) -> np.ndarray:
        """Friction-cone rows G (F f <= 0) for contact points ``p`` (N, n_c, 3): (N, m, 3 n_c)."""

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
        self._splines = StackedSplines(physics.tables)
        self._holds = torch.from_numpy(np.asarray(physics.holds, float))
        self._w_tau = torch.from_numpy(np.asarray(physics.w_tau, float))
        self._ref2 = 1.0
        self.n_faithful = 0
        self.n_fast = 0
        self.n_resolved = 0
        self._active = None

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
        """Objective on the affine time-law model and its exact gradient (autograd + active-set KKT)."""
        self.n_fast += 1
        xt = torch.tensor(np.asarray(x, float), requires_grad=True)
        tt, tf, _ = self._terms(xt)
        val2 = (tt**2).sum() + (tf**2).sum()
        if self.drift:
            val2 = val2 + self._drift_t(xt)
        val = torch.sqrt(val2)
        (g,) = torch.autograd.grad(val, xt)
        return float(val.detach()), g.numpy()

    def fast_breakdown(self, x: np.ndarray) -> CostBreakdown:
        """Eq. 4.28 on the affine model (to compare with :meth:`breakdown`)."""
        with torch.no_grad():
            tt, tf, _ = self._terms(torch.tensor(np.asarray(x, float)))
        return total_cost(tt.numpy(), tf.numpy())

    def _terms(self, xt: torch.Tensor):
        s_unit, dt = torch_resample(xt, self.n_id)
        s = self.s0 + (self.s1 - self.s0) * s_unit
        tab = self._splines(s)
        v, a = _differences(tab["phi"], dt)
        sd = torch.cat([s.new_zeros(1), s[1:] - s[:-1]]) / dt
        h = (tab["M"] @ a[:, :, None])[:, :, 0] + tab["c_cor"] * (sd**2)[:, None] + tab["g"]
        J, p = tab["J"], tab["p"]
        v = torch.cat([p.new_zeros(1, *p.shape[1:]), (p[1:] - p[:-1]) / dt], 0)
        d = torch.sqrt(((p[:, :, None, :] - self._holds) ** 2).sum(-1) + 1e-12).amin(-1)
        alpha = availability(d, torch.sqrt((v**2).sum(-1) + 1e-12))
        w_f = contact_weights(alpha).repeat_interleave(3, 1)
        f, tau = self._kkt(h, J, w_f, self.physics.cones(p.detach().numpy()))
        tt, tf = cost_terms(tau, f, alpha, dt, self._w_tau)
        return tt, tf, dt

    def _kkt(self, h, J, w_f, G):
        """Forces and torques (differentiable) on the active sets: the cached ones where they are
        still optimal (checked on the KKT conditions), the dynamics core's QP solution elsewhere."""
        hn, Jn, wn = h.detach().numpy(), J.detach().numpy(), w_f.detach().numpy()
        active = self._active if self._active is not None and self._active.shape == G.shape[:2] else None
        if active is None:
            active = self.physics.active_sets(hn, Jn, wn, G)
        G2, act2 = independent_active_rows(G, active)
        f, tau, mu = kkt_forces(h, J, w_f, self._w_tau, torch.from_numpy(G2), torch.from_numpy(act2),
                                n_root=self.physics.n_root)
        bad = optimality_violated(G, active, act2 & (G2 != G).any(-1), f.detach().numpy(), mu.detach().numpy())
        if bad.any():
            active = active.copy()
            active[bad] = self.physics.active_sets(hn[bad], Jn[bad], wn[bad], G[bad])
            self.n_resolved += int(bad.sum())
            G2, act2 = independent_active_rows(G, active)
            f, tau, _ = kkt_forces(h, J, w_f, self._w_tau, torch.from_numpy(G2), torch.from_numpy(act2),
                                   n_root=self.physics.n_root)
        self._active = active
        return f, tau

    def _drift_np(self, x: np.ndarray) -> float:
        return float(self.drift * self._ref2 * np.sum(np.diff(x) ** 2) / np.mean(x) ** 2 / x.size)

    def _drift_t(self, x: torch.Tensor) -> torch.Tensor:
        return self.drift * self._ref2 * ((x[1:] - x[:-1]) ** 2).sum() / x.mean() ** 2 / x.numel()


def _differences(phi: torch.Tensor, dt: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The reference's finite differences in the path chart: backward v (v_0 = 0), central a (a_{N-1} = 0)."""
    v = torch.cat([phi.new_zeros(1, phi.shape[1]), (phi[1:] - phi[:-1]) / dt])
    a = torch.cat([(v[1:] - v[:-1]) / dt, phi.new_zeros(1, phi.shape[1])])
    return v, a
