"""One window of frames fitted at once: a sparse nonlinear least-squares problem (Levenberg-Marquardt).

The unknowns are tangent steps ``δ_k`` (nv each) from the window's current poses ``q̄_k``:
``q_k = integrate(q̄_k, δ_k)``, so rotations stay on the manifold. Besides each frame's own terms
(:mod:`pipeline.bodyfit._terms`), consecutive frames are tied by an acceleration penalty at the
clip's real timestamps: ``a_k = (d(q_k, q_{k+1}) / Δt_k - d(q_{k-1}, q_k) / Δt_{k-1}) / mean(Δt)``
with ``d`` pinocchio's ``difference``; the poses already fixed before the window (the last
window's) enter as constants, so windows join without a kink.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
from scipy.linalg import solveh_banded

from pipeline.bodyfit._terms import FitModel, FrameEvidence, frame_terms
from pipeline.bodyfit._torques import torque_rows

__all__ = ["WindowFit", "fit_window"]


@dataclass(frozen=True)
class WindowFit:
    """q (W, nq) of the window's frames; the solver's cost, evaluations and status."""

    q: np.ndarray
    cost: float
    nfev: int
    status: int


class _Problem:
    """The window's least-squares problem: its frames' evidence, the fixed poses before it, the timestamps."""

    def __init__(self, fm: FitModel, evidence: list[FrameEvidence], q_fixed: np.ndarray, t: np.ndarray) -> None:
        self.fm, self.ev, self.q_fixed = fm, evidence, q_fixed
        self.data = fm.model.createData()
        nv, w, nf = fm.model.nv, len(evidence), len(q_fixed)
        self.nv, self.w, self.nf = nv, w, nf
        dt = np.diff(t)
        # acceleration triples over the joined sequence [fixed..., window...]: centre index i
        self.centres = [i for i in range(1, nf + w - 1) if i + 1 >= nf]
        self.dt = dt
        self.acc_scale = 1.0 / fm.accel_sigma
        n = w * nv  # JᵀJ's lower band storage gathered from the dense matrix (flat index n*n: a zero)
        i, j = np.arange(3 * nv)[:, None] + np.arange(n)[None, :], np.broadcast_to(np.arange(n), (3 * nv, n))
        self.band_index = np.where(i < n, i * n + j, n * n)

    def evaluate(self, q: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
        """Cost, and the normal equations of the window's poses q (W, nq): ``JᵀJ`` in LAPACK's lower
        band storage (3 nv, W nv) and ``Jᵀr`` (W nv,), the Jacobian taken w.r.t. tangent steps at
        each frame's pose.

        Assembled block by block: a frame's own rows touch only its block, an acceleration row only
        its three frames', so ``JᵀJ`` is banded (two blocks either side) and is never formed densely.
        """
        fm, model, nv, nf, w = self.fm, self.fm.model, self.nv, self.nf, self.w
        dense = np.zeros(w * nv * w * nv + 1)
        A = dense[:-1].reshape(w, nv, w, nv)  # A[k1, :, k2, :] is block (k1, k2); only k1 >= k2 is filled
        g = np.zeros(w * nv)
        cost = 0.0
        for k in range(self.w):
            r, J = frame_terms(fm, self.data, q[k], self.ev[k])
            A[k, :, k, :] += J.T @ J
            g[k * nv : (k + 1) * nv] += J.T @ r
            cost += float(r @ r)
        joined = np.concatenate([self.q_fixed, q]) if nf else q
        last = None  # the previous centre's forward difference and its Jacobians: this centre's backward one
        for i in self.centres:
            dt0, dt1 = self.dt[i - 1], self.dt[i]
            mean = 0.5 * (dt0 + dt1)
            qa, qb, qc = joined[i - 1], joined[i], joined[i + 1]
            if last is not None and last[0] == i - 1:
                d0, d0_a, d0_b = last[1:]
            else:
                d0 = pin.difference(model, qa, qb)
                d0_a, d0_b = (pin.dDifference(model, qa, qb, arg) for arg in (pin.ARG0, pin.ARG1))
            d1 = pin.difference(model, qb, qc)
            d1_b, d1_c = (pin.dDifference(model, qb, qc, arg) for arg in (pin.ARG0, pin.ARG1))
            last = (i, d1, d1_b, d1_c)
            r = self.acc_scale * (d1 / dt1 - d0 / dt0) / mean
            s = self.acc_scale[:, None] / mean
            stencil = {i - 1: -d0_a / dt0, i: d1_b / dt1 - d0_b / dt0, i + 1: d1_c / dt1}  # d(a mean)/dq
            blocks = {j - nf: s * B for j, B in stencil.items() if j >= nf}  # fixed frames are constants
            ev = self.ev[i - nf] if i >= nf else None
            v, a = d0 / dt0, (d1 / dt1 - d0 / dt0) / mean
            if ev is not None and ev.momentum_rate is not None:  # the physics re-fit: the motion the forces give
                r_m, rows = self._momentum(qb, v, a, ev.momentum_rate)
                r = np.concatenate([r, r_m])
                blocks = {j - nf: np.vstack([blocks[j - nf], rows @ B / mean]) for j, B in stencil.items() if j >= nf}
            if ev is not None and ev.contact_forces is not None:  # ... and the joint torques they leave
                r_t, dq, dv, da = torque_rows(model, self.data, qb, v, a, fm.contact_frames, ev.contact_forces,
                                              ev.torque_scale)  # fmt: skip
                chain = {i - 1: dv @ d0_a / dt0, i: dq + dv @ d0_b / dt0, i + 1: 0.0}  # q and v of the centre
                r = np.concatenate([r, r_t])
                blocks = {j - nf: np.vstack([blocks[j - nf], da @ B / mean + chain[j]])
                          for j, B in stencil.items() if j >= nf}  # fmt: skip
            for k1, B1 in blocks.items():
                g[k1 * nv : (k1 + 1) * nv] += B1.T @ r
                for k2, B2 in blocks.items():
                    if k1 >= k2:
                        A[k1, :, k2, :] += B1.T @ B2
            cost += float(r @ r)
        return 0.5 * cost, dense[self.band_index], g

    def _momentum(self, q: np.ndarray, v: np.ndarray, a: np.ndarray, rate: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Rows (6,) of the centroidal momentum's rate at ``q`` (velocity ``v``, acceleration ``a``, as
        the dynamics stage differences them) against ``rate``, over their sigmas, and their Jacobian
        w.r.t. ``a`` (6, nv): the centroidal map (the velocity-dependent part is left out of it)."""
        cfg, model, data = self.fm.config, self.fm.model, self.data
        pin.computeCentroidalMomentumTimeVariation(model, data, q, v, a)
        sigma = np.r_[np.full(3, cfg.physics_force_balance_sigma_n), np.full(3, cfg.physics_moment_sigma_nm)]
        r = (data.dhg.vector - rate) / sigma
        return r, pin.computeCentroidalMap(model, data, q) / sigma[:, None]


def fit_window(fm: FitModel, evidence: list[FrameEvidence], q_init: np.ndarray, q_fixed: np.ndarray,
               t: np.ndarray) -> WindowFit:  # fmt: skip
    """Fit the window's poses, starting from ``q_init`` (W, nq), after the fixed poses ``q_fixed`` (F, nq).

    ``t`` (F + W,) s are the real timestamps of the fixed frames and then the window's. Levenberg-
    Marquardt: each step solves ``(JᵀJ + λ diag(JᵀJ)) δ = -Jᵀr``, banded (a frame couples only with
    its two neighbours on each side), and moves every frame on the manifold by its ``δ_k``.
    """
    problem = _Problem(fm, evidence, q_fixed, t)
    model, nv, w = fm.model, problem.nv, problem.w
    q = q_init.copy()
    cost, band, g = problem.evaluate(q)
    lam, nfev, status = 1e-3, 1, 0
    for _ in range(fm.config.max_nfev):
        damped = band.copy()
        damped[0] += lam * band[0] + 1e-9
        step = solveh_banded(damped, -g, lower=True).reshape(w, nv)
        q_try = np.array([pin.integrate(model, qk, dk) for qk, dk in zip(q, step, strict=True)])
        cost_try, band_try, g_try = problem.evaluate(q_try)
        nfev += 1
        if cost_try < cost:
            done = cost - cost_try < fm.config.rtol * cost
            q, band, g, cost, lam = q_try, band_try, g_try, cost_try, max(lam / 3.0, 1e-7)
            if done:
                status = 1
                break
        else:
            lam *= 4.0
            if lam > 1e8:
                status = 2
                break
    return WindowFit(q, cost, nfev, status)
