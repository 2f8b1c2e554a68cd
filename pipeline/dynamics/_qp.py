"""The per-frame contact-force QP (eq. 3.5-3.7 / 4.12-4.14), batched, and its solvers.

min_f  1/2 f^T P f + g^T f   s.t.  A f = b  (root Newton-Euler, 6 rows),  G f <= u  (cones, bounds)

with P = J_tau W_tau J_tau^T + W_lambda and g = -J_tau W_tau h_tau (eq. 4.10 injected into 4.12),
A = J_r^T, b = h_r. ``solve_reference`` loops over frames with quadprog (or proxsuite); ``solve_fast``
eliminates the equality through a null-space basis (batched QR), takes the unconstrained optimum
where it satisfies the cones, and otherwise runs a batched primal-dual interior-point method on the
(<= 6)-dimensional reduced problem; frames it cannot certify fall back to quadprog.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import proxsuite
import quadprog

__all__ = ["INFEASIBLE", "OK", "UNSUPPORTED", "QPBatch", "solve_fast", "solve_reference"]

OK, INFEASIBLE, UNSUPPORTED = 0, 1, 2


@dataclass(frozen=True)
class QPBatch:
    """K independent QPs of the same size (m unknowns, 6 equalities, p inequalities).

    Attributes
    ----------
    P : (K, m, m)  g : (K, m)  A : (K, 6, m)  b : (K, 6)  G : (K, p, m)  u : (K, p)
    """

    P: np.ndarray
    g: np.ndarray
    A: np.ndarray
    b: np.ndarray
    G: np.ndarray
    u: np.ndarray

    def take(self, idx: np.ndarray) -> QPBatch:
        """The sub-batch of frames ``idx``."""
        return QPBatch(*(x[idx] for x in (self.P, self.g, self.A, self.b, self.G, self.u)))


def _quadprog_one(P, g, A, b, G, u) -> tuple[np.ndarray, int]:
    C = np.hstack([A.T, -G.T])
    rhs = np.concatenate([b, -u])
    try:
        return quadprog.solve_qp(0.5 * (P + P.T), -g, C, rhs, A.shape[0])[0], OK
    except ValueError:
        return np.full(P.shape[0], np.nan), INFEASIBLE


def _proxsuite_one(P, g, A, b, G, u) -> tuple[np.ndarray, int]:
    lower = np.full(G.shape[0], -1e20)
    res = proxsuite.proxqp.dense.solve(
        0.5 * (P + P.T),
        g,
        A,
        b,
        G if G.size else None,
        lower if G.size else None,
        u if G.size else None,
        eps_abs=1e-8,
        eps_rel=0.0,
        max_iter=100000,
    )
    ok = res.info.status == proxsuite.proxqp.QPSolverOutput.PROXQP_SOLVED
    return (res.x.copy(), OK) if ok else (np.full(P.shape[0], np.nan), INFEASIBLE)


def solve_reference(qp: QPBatch, solver: str = "quadprog") -> tuple[np.ndarray, np.ndarray]:
    """Solve frame by frame with a maintained QP solver ("quadprog" or "proxsuite").

    Returns
    -------
    f : ndarray, shape (K, m)   (NaN where infeasible)
    status : ndarray, shape (K,), int8   OK or INFEASIBLE
    """
    one = _quadprog_one if solver == "quadprog" else _proxsuite_one
    f = np.empty(qp.g.shape)
    status = np.empty(qp.g.shape[0], dtype=np.int8)
    for k in range(qp.g.shape[0]):
        f[k], status[k] = one(qp.P[k], qp.g[k], qp.A[k], qp.b[k], qp.G[k], qp.u[k])
    return f, status


def _nullspace(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """f = f_p + Z z parameterises A f = b; ``full_rank`` False where A is rank-deficient."""
    Q, R = np.linalg.qr(np.swapaxes(A, 1, 2), mode="complete")
    r = A.shape[1]
    diag = np.abs(np.diagonal(R[:, :r, :r], axis1=1, axis2=2))
    full_rank = diag.min(axis=1) > 1e-10 * np.maximum(diag.max(axis=1), 1e-300)
    R6 = np.where(full_rank[:, None, None], R[:, :r, :r], np.eye(r))
    y = np.linalg.solve(np.swapaxes(R6, 1, 2), b[..., None])[..., 0]
    f_p = np.einsum("kmr,kr->km", Q[:, :, :r], y)
    return f_p, Q[:, :, r:], full_rank


def _step(x: np.ndarray, dx: np.ndarray) -> np.ndarray:
    """Largest alpha in (0, 1] keeping x + alpha dx >= 0, per frame."""
    ratio = np.where(dx < 0.0, -x / np.where(dx < 0.0, dx, -1.0), np.inf)
    return np.minimum(1.0, ratio.min(axis=1))


def _ipm(H, g, C, d, z, *, iters: int = 30, tol: float = 1e-12):
    """Batched Mehrotra predictor-corrector for min 1/2 z'Hz + g'z s.t. Cz <= d. Returns z, converged."""
    z = z.copy()
    h_scale = np.abs(np.diagonal(H, axis1=1, axis2=2)).max(axis=1)[:, None]
    H, g = H / h_scale[..., None], g / h_scale  # multipliers in force units
    s = np.maximum(d - np.einsum("kpn,kn->kp", C, z), 1.0)
    lam = np.ones_like(s)
    scale = 1.0 + np.abs(g).max(axis=1) + np.abs(d).max(axis=1)
    converged = np.zeros(len(z), dtype=bool)
    for _ in range(iters):
        k = np.flatnonzero(~converged)
        if not k.size:
            break
        try:
            done, z[k], s[k], lam[k] = _ipm_step(H[k], g[k], C[k], d[k], z[k], s[k], lam[k], tol * scale[k])
        except np.linalg.LinAlgError:  # numerically singular Newton system: leave these to the fallback
            break
        converged[k] = done
    return z, converged


def _ipm_step(H, g, C, d, z, s, lam, tol):
    """One predictor-corrector iteration; frames already within ``tol`` are returned unchanged."""
    Ct = np.swapaxes(C, 1, 2)
    rd = np.einsum("kmn,kn->km", H, z) + g + np.einsum("knp,kp->kn", Ct, lam)
    rp = np.einsum("kpn,kn->kp", C, z) + s - d
    mu = (s * lam).mean(axis=1)
    done = (np.abs(rd).max(1) < tol) & (np.abs(rp).max(1) < tol) & (mu < tol)
    D = np.clip(lam / s, 0.0, 1e10)  # H is scaled to O(1): keep H visible next to C^T D C
    Hs = H + np.einsum("knp,kp,kpm->knm", Ct, D, C)
    dz, ds, dl = _newton(Hs, Ct, C, D, s, lam, rd, rp, s * lam)
    a_aff = np.minimum(_step(s, ds), _step(lam, dl))[:, None]
    mu_aff = ((s + a_aff * ds) * (lam + a_aff * dl)).mean(axis=1)
    sigma = ((mu_aff / np.maximum(mu, 1e-300)) ** 3)[:, None]
    dz, ds, dl = _newton(Hs, Ct, C, D, s, lam, rd, rp, s * lam + ds * dl - sigma * mu[:, None])
    alpha = np.where(done, 0.0, 0.95 * np.minimum(_step(s, ds), _step(lam, dl)))[:, None]
    return done, z + alpha * dz, s + alpha * ds, lam + alpha * dl


def _newton(Hs, Ct, C, D, s, lam, rd, rp, rc):
    rhs = -rd - np.einsum("knp,kp->kn", Ct, D * rp - rc / s)
    dz = np.linalg.solve(Hs, rhs[..., None])[..., 0]
    dl = D * (np.einsum("kpn,kn->kp", C, dz) + rp) - rc / s
    ds = -(rc + s * dl) / lam
    return dz, ds, dl


def _degenerate_one(P, g, A, b, G, u, eq_tol: float) -> tuple[np.ndarray, int]:
    """Rank-deficient equality: least-squares particular solution, consistency check, reduced QP."""
    U, sv, Vt = np.linalg.svd(A)
    rank = int((sv > 1e-10 * max(sv.max(initial=0.0), 1e-300)).sum())
    f_p = Vt[:rank].T @ ((U[:, :rank].T @ b) / sv[:rank])
    if np.abs(A @ f_p - b).max(initial=0.0) > eq_tol:
        return np.full(P.shape[0], np.nan), INFEASIBLE
    Z = Vt[rank:].T
    if Z.shape[1] == 0:
        ok = G.shape[0] == 0 or (G @ f_p - u).max() <= 1e-9
        return (f_p, OK) if ok else (np.full(P.shape[0], np.nan), INFEASIBLE)
    H, gz = Z.T @ P @ Z, Z.T @ (P @ f_p + g)
    if G.shape[0] == 0:
        return f_p - Z @ np.linalg.solve(H, gz), OK
    try:
        z = quadprog.solve_qp(0.5 * (H + H.T), -gz, -(G @ Z).T, G @ f_p - u, 0)[0]
    except ValueError:
        return np.full(P.shape[0], np.nan), INFEASIBLE
    return f_p + Z @ z, OK


def solve_fast(qp: QPBatch, *, tol: float = 1e-9, eq_tol: float = 1e-6) -> tuple[np.ndarray, np.ndarray, int]:
    """Batched exact solve: null-space elimination + unconstrained step + interior point + fallback.

    Returns
    -------
    f : ndarray, shape (K, m)
    status : ndarray, shape (K,), int8
    n_fallback : int
        Frames handed to quadprog (rank-deficient equality or interior point not converged).
    """
    if qp.A.shape[2] < qp.A.shape[1]:  # fewer unknowns than root equations: always degenerate
        return _solve_degenerate(qp, np.arange(len(qp.g)), eq_tol)
    f_p, Z, full_rank = _nullspace(qp.A, qp.b)
    PZ = np.einsum("kmn,knj->kmj", qp.P, Z)
    H = np.einsum("kmi,kmj->kij", Z, PZ)
    gz = np.einsum("kmi,km->ki", Z, np.einsum("kmn,kn->km", qp.P, f_p) + qp.g)
    z = -np.linalg.solve(H, gz[..., None])[..., 0]
    f = f_p + np.einsum("kmi,ki->km", Z, z)
    status = np.zeros(len(f), dtype=np.int8)
    need = ~full_rank
    if qp.G.shape[1]:
        C = np.einsum("kpm,kmi->kpi", qp.G, Z)
        d = qp.u - np.einsum("kpm,km->kp", qp.G, f_p)
        viol = (np.einsum("kpi,ki->kp", C, z) - d).max(axis=1) > tol
        hard = np.flatnonzero(viol & full_rank)
        if hard.size and Z.shape[2] == 0:  # no freedom left: the unique solution violates
            f[hard], status[hard] = np.nan, INFEASIBLE
        elif hard.size:
            z_h, conv = _ipm(H[hard], gz[hard], C[hard], d[hard], z[hard])
            f[hard] = f_p[hard] + np.einsum("kmi,ki->km", Z[hard], z_h)
            need[hard[~conv]] = True
    degenerate = np.flatnonzero(need & ~full_rank)
    if degenerate.size:
        f[degenerate], status[degenerate], _ = _solve_degenerate(qp, degenerate, eq_tol)
    fallback = np.flatnonzero(need & full_rank)
    if fallback.size:
        f[fallback], status[fallback] = solve_reference(qp.take(fallback))
    return f, status, int(degenerate.size + fallback.size)


def _solve_degenerate(qp: QPBatch, idx: np.ndarray, eq_tol: float) -> tuple[np.ndarray, np.ndarray, int]:
    f = np.empty((idx.size, qp.g.shape[1]))
    status = np.empty(idx.size, dtype=np.int8)
    for j, k in enumerate(idx):
        f[j], status[j] = _degenerate_one(qp.P[k], qp.g[k], qp.A[k], qp.b[k], qp.G[k], qp.u[k], eq_tol)
    return f, status, int(idx.size)
