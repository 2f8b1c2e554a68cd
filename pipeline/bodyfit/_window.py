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
from pipeline.bodyfit._torques import force_rows, torque_rows

__all__ = ["WindowFit", "fit_window"]


@dataclass(frozen=True)
class WindowFit:
    """q (W, nq) of the window's frames; the solver's cost, evaluations and status; forces (W, 4, 3) the
    limbs' forces where they were unknowns (``FrameEvidence.force_model``; None without)."""

    q: np.ndarray
    cost: float
    nfev: int
    status: int
    forces: np.ndarray | None = None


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
        # the limbs' forces as unknowns too (12 per frame after its nv) where a frame has a force model
        self.free_forces = any(e.force_model is not None for e in evidence)
        nb = self.nb = nv + 12 if self.free_forces else nv
        n = w * nb  # JᵀJ's lower band storage gathered from the dense matrix (flat index n*n: a zero)
        i, j = np.arange(3 * nb)[:, None] + np.arange(n)[None, :], np.broadcast_to(np.arange(n), (3 * nb, n))
        self.band_index = np.where(i < n, i * n + j, n * n)

    def _padded(self, B: np.ndarray) -> np.ndarray:
        """A Jacobian block w.r.t. a frame's pose (R, nv) as one w.r.t. its whole block (R, nb)."""
        return B if self.nb == self.nv else np.hstack([B, np.zeros((len(B), self.nb - self.nv))])

    def evaluate(self, q: np.ndarray, forces: np.ndarray | None = None) -> tuple[float, np.ndarray, np.ndarray]:
        """Cost, and the normal equations of the window's poses q (W, nq) (and, with force models, its
        limbs' forces (W, 4, 3)): ``JᵀJ`` in LAPACK's lower band storage (3 nb, W nb) and ``Jᵀr``
        (W nb,), the Jacobian taken w.r.t. tangent steps at each frame's pose (then its forces).

        Assembled block by block: a frame's own rows touch only its block, an acceleration row only
        its three frames', so ``JᵀJ`` is banded (two blocks either side) and is never formed densely.
        """
        fm, model, nv, nf, w, nb = self.fm, self.fm.model, self.nv, self.nf, self.w, self.nb
        dense = np.zeros(w * nb * w * nb + 1)
        A = dense[:-1].reshape(w, nb, w, nb)  # A[k1, :, k2, :] is block (k1, k2); only k1 >= k2 is filled
        g = np.zeros(w * nb)
        cost = 0.0
        for k in range(self.w):
            r, J = frame_terms(fm, self.data, q[k], self.ev[k])
            J = self._padded(J)
            if self.free_forces:  # the forces' own cost (a frame without a force model keeps them at 0)
                model_k = self.ev[k].force_model
                r_f, J_f = force_rows(model_k, forces[k]) if model_k is not None else (forces[k].ravel(), np.eye(12))
                r = np.concatenate([r, r_f])
                J = np.vstack([J, np.hstack([np.zeros((len(J_f), nv)), J_f])])
            A[k, :, k, :] += J.T @ J
            g[k * nb : (k + 1) * nb] += J.T @ r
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
            blocks = {k: self._padded(B) for k, B in blocks.items()}
            if ev is not None and ev.contact_forces is not None:  # ... and the joint torques they leave
                free = ev.force_model is not None
                f_i = forces[i - nf] if free else ev.contact_forces
                r_t, dq, dv, da, df = torque_rows(model, self.data, qb, v, a, fm.contact_frames, f_i, ev.torque_scale)
                chain = {i - 1: dv @ d0_a / dt0, i: dq + dv @ d0_b / dt0, i + 1: 0.0}  # q and v of the centre
                r = np.concatenate([r, r_t])
                rows_t = {j - nf: self._padded(da @ B / mean + chain[j]) for j, B in stencil.items() if j >= nf}
                if free:  # the centre's own forces
                    rows_t[i - nf][:, nv:] = df
                blocks = {k: np.vstack([B, rows_t[k]]) for k, B in blocks.items()}
            for k1, B1 in blocks.items():
                g[k1 * nb : (k1 + 1) * nb] += B1.T @ r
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
    forces = None  # the limbs' forces where they are unknowns, from the physics re-fit's
    if problem.free_forces:
        forces = np.array([e.contact_forces if e.force_model is not None else np.zeros((4, 3)) for e in evidence])
    cost, band, g = problem.evaluate(q, forces)
    lam, nfev, status = 1e-3, 1, 0
    for _ in range(fm.config.max_nfev):
        damped = band.copy()
        damped[0] += lam * band[0] + 1e-9
        step = solveh_banded(damped, -g, lower=True).reshape(w, problem.nb)
        q_try = np.array([pin.integrate(model, qk, dk) for qk, dk in zip(q, step[:, :nv], strict=True)])
        f_try = None if forces is None else forces + step[:, nv:].reshape(w, 4, 3)
        cost_try, band_try, g_try = problem.evaluate(q_try, f_try)
        nfev += 1
        if cost_try < cost:
            done = cost - cost_try < fm.config.rtol * cost
            q, forces, band, g, cost, lam = q_try, f_try, band_try, g_try, cost_try, max(lam / 3.0, 1e-7)
            if done:
                status = 1
                break
        else:
            lam *= 4.0
            if lam > 1e8:
                status = 2
                break
    return WindowFit(q, cost, nfev, status, forces)
