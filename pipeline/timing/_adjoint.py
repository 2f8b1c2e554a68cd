"""The fast timing cost on the path tables: forward pass and hand-written adjoint, batched in numpy.

Given the frames' path coordinates ``s`` (N,) and the step ``dt``, this is the thesis's cost
(eq. 4.16-4.28) on the affine time-law model (``_tables``): chart finite differences,
h = M a + c_cor s'^2 + g, availability alpha = sigma(d) sigma(|v|), W_k = 10^{4(1 - 2 alpha)}, the
contact QP restricted to its active facets (one KKT solve per frame), and the cost vectors. The
backward pass is the chain rule written out (one adjoint KKT solve), so one evaluation is a few
dozen batched array operations instead of an autograd graph of hundreds of small ones.

Every array is per frame (leading axis N); ``nv`` velocity dofs, the first ``n_root`` of them the
floating base; contact forces are limb-major (RF xyz, LF xyz, RH xyz, LH xyz).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.timing._cost import contact_weights, cost_terms, dsigmoid, sigmoid
from pipeline.timing._kkt import solve_kkt
from pipeline.timing._tables import TableSplines

__all__ = ["FrameState", "cost_backward", "cost_forward"]

_LN10 = float(np.log(10.0))
_EPS = 1e-12  # inside the square roots of distances and speeds, as in the faithful cost


@dataclass
class FrameState:
    """Everything the backward pass needs from one forward evaluation (per frame, leading axis N)."""

    s: np.ndarray
    dt: float
    tab: dict[str, np.ndarray]
    der: dict[str, np.ndarray]
    v: np.ndarray
    a: np.ndarray
    sd: np.ndarray
    h: np.ndarray
    pv: np.ndarray
    d: np.ndarray
    near: np.ndarray
    speed: np.ndarray
    sig_d: np.ndarray
    sig_v: np.ndarray
    alpha: np.ndarray
    w_f: np.ndarray
    K: np.ndarray
    f: np.ndarray
    lam: np.ndarray
    mu: np.ndarray
    tau: np.ndarray
    tt: np.ndarray
    tf: np.ndarray


def cost_forward(
    splines: TableSplines, s: np.ndarray, dt: float, holds: np.ndarray, w_tau: np.ndarray, n_root: int, qp
) -> FrameState:
    """Forward pass. ``qp(h, J, w_f, near) -> (K, f, lam, mu)`` solves the frame QPs (active-set KKT)
    with each foot's cone that of its nearest hold."""
    tab, der = splines(s)
    phi, p = tab["phi"], tab["p"]
    v = np.concatenate([np.zeros((1, phi.shape[1])), np.diff(phi, axis=0) / dt])
    a = np.concatenate([np.diff(v, axis=0) / dt, np.zeros((1, phi.shape[1]))])
    sd = np.concatenate([[0.0], np.diff(s) / dt])
    h = _mv(tab["M"], a) + tab["c_cor"] * (sd**2)[:, None] + tab["g"]
    pv = np.concatenate([np.zeros((1, *p.shape[1:])), np.diff(p, axis=0) / dt])
    d2 = ((p[:, :, None, :] - holds) ** 2).sum(-1) + _EPS  # (N, n_c, n_h)
    near = d2.argmin(-1)
    d = np.sqrt(np.take_along_axis(d2, near[..., None], -1)[..., 0])
    speed = np.sqrt((pv**2).sum(-1) + _EPS)
    sig_d, sig_v = sigmoid(d), sigmoid(speed)
    alpha = sig_d * sig_v  # eq. 4.17
    w_f = np.repeat(contact_weights(alpha), 3, axis=1)
    K, f, lam, mu = qp(h, tab["J"], w_f, near)
    tau = h[:, n_root:] - _mtv(tab["J"][:, :, n_root:], f)
    tt, tf = cost_terms(tau, f, alpha, dt, w_tau)
    return FrameState(
        s, dt, tab, der, v, a, sd, h, pv, d, near, speed, sig_d, sig_v, alpha, w_f, K, f, lam, mu, tau, tt, tf
    )


def cost_backward(st: FrameState, holds: np.ndarray, w_tau: np.ndarray, n_root: int) -> tuple[np.ndarray, float]:
    """Gradient of c^2 = |tt|^2 + |tf|^2 w.r.t. the frames' ``s`` (N,) and ``dt``."""
    dt, J, n_f = st.dt, st.tab["J"], st.f.shape[1]
    Jt = J[:, :, n_root:]
    g_dt = 2.0 * ((st.tt**2).sum() + (st.tf**2).sum()) / dt  # tt and tf are both proportional to dt
    g_tau = 2.0 * st.tt * w_tau * dt * 2.0 * st.tau
    air3 = np.repeat(1.0 - st.alpha, 3, axis=1)
    g_f = 2.0 * st.tf * dt * air3 * 2.0 * st.f - _mv(Jt, g_tau)
    g_alpha = -(2.0 * st.tf * dt * st.f**2).reshape(st.f.shape[0], -1, 3).sum(-1)
    y = solve_kkt(st.K, np.concatenate([g_f, np.zeros((g_f.shape[0], st.K.shape[1] - n_f))], 1))
    y_f, y_l = y[:, :n_f], y[:, n_f : n_f + n_root]
    wy = w_tau * _mtv(Jt, y_f)
    g_h = np.concatenate([y_l, g_tau + wy], 1)
    # d/ds through J (rhs J_t W h_t, H = J_t W J_t^T + diag w_f, the J_r blocks and tau = h_t - J_t^T f),
    # contracted with J'(s) directly instead of forming the (N, 3 n_c, nv) gradient
    dJ = st.der["J"]
    dJt, dJr = dJ[:, :, n_root:], dJ[:, :, :n_root]
    g_s_J = (
        (y_f * _mv(dJt, w_tau * st.tau)).sum(1)
        - (st.f * _mv(dJt, g_tau + wy)).sum(1)
        - (y_f * _mv(dJr, st.lam)).sum(1)
        - (st.f * _mv(dJr, y_l)).sum(1)
    )
    g_wf = -(y_f * st.f)
    g_alpha += (g_wf * st.w_f * (-8.0 * _LN10)).reshape(g_wf.shape[0], -1, 3).sum(-1)
    g_p, g_dt2 = _availability_backward(st, g_alpha, holds)
    g_s, g_dt3 = _dynamics_backward(st, g_h)
    g_s += g_s_J + (g_p * st.der["p"]).sum((1, 2))
    return g_s, g_dt + g_dt2 + g_dt3


def _availability_backward(st: FrameState, g_alpha: np.ndarray, holds: np.ndarray) -> tuple[np.ndarray, float]:
    """alpha = sigma(d) sigma(|v|) -> gradient w.r.t. the contact points p (N, n_c, 3) and dt."""
    g_d = g_alpha * st.sig_v * dsigmoid(st.d)
    g_speed = g_alpha * st.sig_d * dsigmoid(st.speed)
    p = st.tab["p"]
    g_p = g_d[..., None] * (p - holds[st.near]) / st.d[..., None]
    g_pv = g_speed[..., None] * st.pv / st.speed[..., None]
    g_p[1:] += g_pv[1:] / st.dt
    g_p[:-1] -= g_pv[1:] / st.dt
    return g_p, float(-(g_pv * st.pv).sum() / st.dt)


def _dynamics_backward(st: FrameState, g_h: np.ndarray) -> tuple[np.ndarray, float]:
    """h = M a + c_cor s'^2 + g with chart finite differences -> gradient w.r.t. s (N,) and dt."""
    dt, tab, der = st.dt, st.tab, st.der
    g_a = _mtv(tab["M"], g_h)
    g_sd = 2.0 * st.sd * (g_h * tab["c_cor"]).sum(1)
    g_dt = -float((g_a * st.a).sum() + (g_sd * st.sd).sum()) / dt
    g_v = np.zeros_like(st.v)
    g_v[1:] += g_a[:-1] / dt
    g_v[:-1] -= g_a[:-1] / dt
    g_dt -= float((g_v * st.v).sum()) / dt
    g_phi = np.zeros_like(st.v)
    g_phi[1:] += g_v[1:] / dt
    g_phi[:-1] -= g_v[1:] / dt
    g_s = np.zeros_like(st.s)
    g_s[1:] += g_sd[1:] / dt
    g_s[:-1] -= g_sd[1:] / dt
    g_s += (
        (g_phi * der["phi"]).sum(1)
        + (g_h * _mv(der["M"], st.a)).sum(1)
        + (g_h * der["c_cor"]).sum(1) * st.sd**2
        + (g_h * der["g"]).sum(1)
    )
    return g_s, g_dt


def _mv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched A x: (N, m, n) @ (N, n) -> (N, m)."""
    return (A @ x[:, :, None])[:, :, 0]


def _mtv(A: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Batched A^T x: (N, m, n), (N, m) -> (N, n)."""
    return (x[:, None, :] @ A)[:, 0, :]
