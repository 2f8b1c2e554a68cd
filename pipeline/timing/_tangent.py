"""Forward-mode derivatives of the fast cost's per-frame terms: the local Jacobians of Gauss-Newton.

Frame k of the fast cost depends on the path coordinates of frames k-1, k, k+1 only (chart finite
differences, the contact points' speed) and on the step ``dt``. So the derivatives of every
frame's torques, forces and cost terms are four columns per frame ("slots": s_{k-1}, s_k,
s_{k+1}, dt), all exact, in one batched pass with four right-hand sides per frame KKT system.

Shapes: N frames, 4 slots (last axis), nv velocity dofs, n_c contacts. Batched products use
``@`` (matmul), not einsum: these are thousands of tiny products, where einsum's overhead dominates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.timing._adjoint import _LN10, FrameState, _mtv, _mv
from pipeline.timing._cost import dsigmoid
from pipeline.timing._kkt import solve_kkt

__all__ = ["FrameJacobian", "frame_jacobian"]


@dataclass(frozen=True)
class FrameJacobian:
    """Per-frame terms and their derivatives w.r.t. (s_{k-1}, s_k, s_{k+1}, dt).

    Attributes
    ----------
    u : ndarray, shape (N, n_u)
        Torques then forces, [tau (n_tau), f (3 n_c)] (N m, N).
    q : ndarray, shape (N, n_u)
        Their cost integrands: w_tau dt tau^2 and (1 - alpha) dt f^2; ``q.sum(0)`` = [tt, tf].
    weight : ndarray, shape (N, n_u)
        ``q / u^2`` (w_tau dt, (1 - alpha) dt).
    du, dq : ndarray, shape (N, n_u, 4)
        Derivatives of ``u`` and ``q`` w.r.t. s_{k-1}, s_k, s_{k+1} and dt.
    """

    u: np.ndarray
    q: np.ndarray
    weight: np.ndarray
    du: np.ndarray
    dq: np.ndarray


def frame_jacobian(st: FrameState, holds: np.ndarray, w_tau: np.ndarray, n_root: int) -> FrameJacobian:
    """Local Jacobians of the frames of one forward evaluation ``st`` (see the module docstring)."""
    d_tau, d_f, d_alpha = _tangent(st, holds, w_tau, n_root)
    u = np.concatenate([st.tau, st.f], 1)
    air3 = np.repeat(1.0 - st.alpha, 3, axis=1)
    weight = np.concatenate([np.broadcast_to(w_tau * st.dt, st.tau.shape), st.dt * air3], 1)
    du = np.concatenate([d_tau, d_f], 1)
    e_dt = np.array([0.0, 0.0, 0.0, 1.0])
    dq = np.concatenate(
        [
            w_tau[None, :, None] * (e_dt * st.tau[..., None] ** 2 + 2.0 * st.dt * st.tau[..., None] * d_tau),
            e_dt * (air3 * st.f**2)[..., None]
            + st.dt * (-np.repeat(d_alpha, 3, axis=1) * st.f[..., None] ** 2 + 2.0 * (air3 * st.f)[..., None] * d_f),
        ],
        1,
    )
    return FrameJacobian(u, weight * u**2, weight, du, dq)


def _tangent(
    st: FrameState, holds: np.ndarray, w_tau: np.ndarray, n_root: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Slot derivatives of tau (N, n_tau, 4), f (N, 3 n_c, 4) and alpha (N, n_c, 4)."""
    dh = _dynamics_tangent(st)
    d_alpha = _availability_tangent(st, holds)
    J, dJ = st.tab["J"], st.der["J"]  # only slot s_k moves J
    Jt, dJt, dJr = J[:, :, n_root:], dJ[:, :, n_root:], dJ[:, :, :n_root]
    nf = st.f.shape[1]
    d_wf = (st.w_f * (-8.0 * _LN10))[..., None] * np.repeat(d_alpha, 3, axis=1)
    dJt_f = _mtv(dJt, st.f)
    # K dz = d(rhs) - dK z; only the force and root blocks move (h_t - J_t^T f = tau)
    ht = dh[:, n_root:].copy()
    ht[:, :, 1] -= dJt_f
    r_f = (Jt * w_tau) @ ht - d_wf * st.f[..., None]
    r_f[:, :, 1] += _mv(dJt, w_tau * st.tau) - _mv(dJr, st.lam)
    rhs = np.zeros((*st.K.shape[:2], 4))
    rhs[:, :nf], rhs[:, nf : nf + n_root] = r_f, dh[:, :n_root]
    rhs[:, nf : nf + n_root, 1] -= _mtv(dJr, st.f)
    d_f = solve_kkt(st.K, rhs)[:, :nf]
    d_tau = ht - Jt.transpose(0, 2, 1) @ d_f
    return d_tau, d_f, d_alpha


def _fd_slots(der: np.ndarray, value: np.ndarray, dt: float, second: bool) -> np.ndarray:
    """Slot derivatives of the chart finite differences of a tabulated quantity X(s) (N, *shape).

    ``second=False``: v_k = (X_k - X_{k-1}) / dt (v_0 = 0); ``True``: a_k = (v_{k+1} - v_k) / dt
    (a_{N-1} = 0). ``der`` = dX/ds per frame, ``value`` = v or a itself (for the dt slot).
    """
    out = np.zeros((*der.shape, 4))
    if not second:
        out[1:, ..., 0], out[1:, ..., 1] = -der[:-1] / dt, der[1:] / dt
        out[1:, ..., 3] = -value[1:] / dt
        return out
    dt2 = dt * dt
    out[1:-1, ..., 0], out[1:-1, ..., 1] = der[:-2] / dt2, -2.0 * der[1:-1] / dt2
    out[:-1, ..., 2] = der[1:] / dt2
    out[0, ..., 1] = -der[0] / dt2
    out[:-1, ..., 3] = -2.0 * value[:-1] / dt
    return out


def _dynamics_tangent(st: FrameState) -> np.ndarray:
    """dh (N, nv, 4) of h = M a + c_cor s'^2 + g with the chart finite differences."""
    der, tab = st.der, st.tab
    da = _fd_slots(der["phi"], st.a, st.dt, second=True)
    dsd = _fd_slots(np.ones_like(st.s), st.sd, st.dt, second=False)
    dh = tab["M"] @ da + 2.0 * (tab["c_cor"] * st.sd[:, None])[..., None] * dsd[:, None, :]
    dh[:, :, 1] += _mv(der["M"], st.a) + der["c_cor"] * (st.sd**2)[:, None] + der["g"]
    return dh


def _availability_tangent(st: FrameState, holds: np.ndarray) -> np.ndarray:
    """d alpha (N, n_c, 4) of alpha = sigma(d) sigma(|v|) (eq. 4.17)."""
    dp = st.der["p"]
    dpv = _fd_slots(dp, st.pv, st.dt, second=False)  # (N, n_c, 3, 4)
    dd = ((st.tab["p"] - holds[st.near]) * dp).sum(-1) / st.d
    dspeed = (st.pv[..., None] * dpv).sum(2) / st.speed[..., None]
    out = (st.sig_d * dsigmoid(st.speed))[..., None] * dspeed
    out[:, :, 1] += dsigmoid(st.d) * st.sig_v * dd
    return out
