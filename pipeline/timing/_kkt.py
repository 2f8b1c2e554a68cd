"""Exact derivatives of the per-frame contact-force QP (eq. 4.12-4.14) through its active set.

The QP itself is solved by :mod:`pipeline.dynamics`; given the facets it found active, the optimum
is the solution of one linear KKT system, so forces and torques are smooth functions of
(h, J, W_k) for a fixed active set; ``_adjoint`` differentiates through that system (piecewise:
the gradient changes where the active set changes).
"""

from __future__ import annotations

import numpy as np

__all__ = ["ActiveSetQP", "cone_rays", "independent_active_rows", "kkt_solve", "optimality_violated", "solve_kkt"]


def independent_active_rows(G: np.ndarray, active: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Make the active facet rows of each frame linearly independent.

    A contact with three or more active facets of its pyramid carries no force (the facets only
    meet at the apex), so its active rows are replaced by the three rows ``f_i = 0``.

    Parameters
    ----------
    G : ndarray, shape (N, m, 3 n_c)
        Facet rows; each row touches one contact's three columns.
    active : ndarray of bool, shape (N, m)

    Returns
    -------
    (G, active) : the same shapes, with independent active rows.
    """
    G, active = G.copy(), active.copy()
    contact = np.abs(G).argmax(-1) // 3  # (N, m): contact of each facet row
    for k, i in zip(*np.nonzero(_n_active_per_contact(contact, active) >= 3), strict=True):
        rows = np.nonzero(contact[k] == i)[0]
        active[k, rows] = False
        G[k, rows[:3]] = 0.0
        G[k, rows[:3], 3 * i : 3 * i + 3] = np.eye(3)
        active[k, rows[:3]] = True
    return G, active


def _n_active_per_contact(contact: np.ndarray, active: np.ndarray) -> np.ndarray:
    n_c = int(contact.max()) + 1
    return np.stack([(active & (contact == i)).sum(1) for i in range(n_c)], 1)


def kkt_solve(
    h: np.ndarray, J: np.ndarray, w_f: np.ndarray, w_tau: np.ndarray, G: np.ndarray, active: np.ndarray, n_root: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Frame QPs on their active facets: ``(K, f, lam, mu)``.

    min_f (h_t - J_t^T f)^T W_tau (h_t - J_t^T f) + f^T diag(w_f) f  s.t.  J_r^T f = h_r,
    G_j f = 0 on the active facets. K (N, n, n) is the (symmetric) KKT matrix, kept for the adjoint
    (n = 3 n_c + n_root + the largest number of active facets); mu (N, m) the facets' multipliers.
    """
    n, nf, _ = J.shape
    m = G.shape[1]
    # only the active rows enter the system: each frame's active facets first, padded to the
    # largest count with rows mu_j = 0 (a 34x34 system becomes ~22x22 on typical frames)
    order = np.argsort(~active, axis=1, kind="stable")[:, : int(active.sum(1).max(initial=0))]
    valid = np.take_along_axis(active, order, 1)
    p = order.shape[1]
    Jr, Jt = J[:, :, :n_root], J[:, :, n_root:]
    K = np.zeros((n, nf + n_root + p, nf + n_root + p))
    K[:, :nf, :nf] = (Jt * w_tau) @ Jt.transpose(0, 2, 1)
    K[:, np.arange(nf), np.arange(nf)] += w_f
    K[:, :nf, nf : nf + n_root] = Jr
    K[:, nf : nf + n_root, :nf] = Jr.transpose(0, 2, 1)
    Ga = np.take_along_axis(G, order[:, :, None], 1) * valid[:, :, None]
    K[:, :nf, nf + n_root :] = Ga.transpose(0, 2, 1)
    K[:, nf + n_root :, :nf] = Ga
    idx = nf + n_root + np.arange(p)
    K[:, idx, idx] = ~valid
    rhs = np.zeros((n, nf + n_root + p))
    rhs[:, :nf] = (Jt @ (w_tau * h[:, n_root:])[:, :, None])[:, :, 0]
    rhs[:, nf : nf + n_root] = h[:, :n_root]
    sol = solve_kkt(K, rhs)
    mu = np.zeros((n, m))
    np.put_along_axis(mu, order, np.where(valid, sol[:, nf + n_root :], 0.0), 1)
    return K, sol[:, :nf], sol[:, nf : nf + n_root], mu


def solve_kkt(K: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Batched K x = rhs, (N, n, n) and (N, n) or (N, n, D); a frame whose K is singular (dependent
    active rows from an active-set guess) gets the least-squares solution instead of failing the batch."""
    b = rhs[:, :, None] if rhs.ndim == 2 else rhs
    try:
        out = np.linalg.solve(K, b)
    except np.linalg.LinAlgError:
        out = np.stack([_solve_one(k, r) for k, r in zip(K, b, strict=True)])
    return out[:, :, 0] if rhs.ndim == 2 else out


def _solve_one(K: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.solve(K, rhs)
    except np.linalg.LinAlgError:
        return np.linalg.lstsq(K, rhs, rcond=None)[0]


def optimality_violated(
    G: np.ndarray,
    active: np.ndarray,
    replaced: np.ndarray,
    f: np.ndarray,
    mu: np.ndarray,
    rays: dict[int, np.ndarray] | None = None,
) -> np.ndarray:
    """Frames (N,) bool where an assumed active set is not optimal.

    Violations: an inactive facet with G f > 0, a negative multiplier on an active facet, or a
    contact held at its cone apex (rows ``replaced`` by f_i = 0) whose multiplier vector nu is not
    in the polar cone (some extreme ray r of the cone with nu . r > 0: the force would rather leave
    the apex). ``rays``: contact -> (n_r, 3) extreme rays (:func:`cone_rays`), or (N, n_r, 3) when
    the cones differ from frame to frame; without them every apex frame counts as violated.
    """
    scale = 1e-6 * (1.0 + np.abs(f).max(1, keepdims=True))
    primal = ((np.einsum("kpm,km->kp", G, f) > scale) & ~active).any(1)
    mu_scale = 1e-9 * (1.0 + np.abs(mu).max(1, keepdims=True))
    dual = ((mu < -mu_scale) & active & ~replaced).any(1)
    if rays is None:
        return primal | dual | replaced.any(1)
    apex = np.zeros_like(primal)
    contact = np.abs(G[0]).argmax(-1) // 3
    for i, r in rays.items():
        rows = np.flatnonzero(contact == i)[:3]
        held = replaced[:, rows[0]]
        nu = mu[:, rows]
        along = nu @ r.T if r.ndim == 2 else np.einsum("kj,krj->kr", nu, r)  # one cone, or one per frame
        apex |= held & (along.max(1) > 1e3 * mu_scale[:, 0])
    return primal | dual | apex


def cone_rays(G: np.ndarray) -> dict[int, np.ndarray]:
    """Extreme rays (unit, (n_r, 3)) of each contact's polyhedral cone ``{f : G f <= 0}``.

    ``G`` (m, 3 n_c): facet rows, each touching one contact's three columns; contacts without
    facets (bilateral) are absent from the result.
    """
    contact = np.abs(G).argmax(-1) // 3
    out = {}
    for i in np.unique(contact):
        g = np.stack([G[j, 3 * i : 3 * i + 3] for j in np.flatnonzero(contact == i)])
        cand = [
            c * sgn
            for a in range(len(g))
            for b in range(a + 1, len(g))
            for sgn in (1.0, -1.0)
            if np.linalg.norm(c := np.cross(g[a], g[b])) > 1e-9
        ]
        ok = [r / np.linalg.norm(r) for r in cand if (g @ r <= 1e-9 * np.linalg.norm(r)).all()]
        if ok:
            out[int(i)] = np.unique(np.round(np.array(ok), 12), axis=0)
    return out


class ActiveSetQP:
    """Frame QPs through cached active sets: KKT solves, optimality checks, re-solves where needed.

    Parameters
    ----------
    cones : FrameCones
        Friction-cone facet rows and rays of each frame, from the hold each foot is nearest.
    w_tau : ndarray, shape (nv - n_root,)
    n_root : int
    resolve : callable
        ``resolve(h, J, w_f, G) -> active (n, m)``: the dynamics core's QP on the frames given.
    """

    def __init__(self, cones, w_tau: np.ndarray, n_root: int, resolve) -> None:
        self.cones, self.w_tau, self.n_root, self.resolve = cones, w_tau, n_root, resolve
        self.active: np.ndarray | None = None
        self.n_resolved = 0
        self.repair_rounds = 2

    def __call__(self, h: np.ndarray, J: np.ndarray, w_f: np.ndarray, near: np.ndarray):
        """``(K, f, lam, mu)`` of every frame (see :func:`kkt_solve`), each foot's cone that of the
        hold ``near`` (N, n_c) it is nearest."""
        G, rays = self.cones.rows(near), self.cones.rays(near)
        active = self.active if self.active is not None and self.active.shape == G.shape[:2] else None
        active = self.resolve(h, J, w_f, G) if active is None else active.copy()
        out = self._solve(h, J, w_f, G, active, rays)
        for attempt in range(self.repair_rounds + 1):
            bad = out[-1]
            if not bad.any():
                break
            if attempt < self.repair_rounds:  # cheap: swap the offending facets and solve the KKT again
                active[bad] = self._swap(G[bad], active[bad], out[1][bad], out[3][bad])
            else:  # still not optimal: the dynamics core's QP decides
                active[bad] = self.resolve(h[bad], J[bad], w_f[bad], G[bad])
                self.n_resolved += int(bad.sum())
            sub = self._solve(h[bad], J[bad], w_f[bad], G[bad], active[bad], _frames(rays, bad))
            size = max(out[0].shape[1], sub[0].shape[1])
            out = (_pad_kkt(out[0], size), *out[1:])
            for full, part in zip(out, (_pad_kkt(sub[0], size), *sub[1:]), strict=True):
                full[bad] = part
        self.active = active
        return out[:-1]

    @staticmethod
    def _swap(G: np.ndarray, active: np.ndarray, f: np.ndarray, mu: np.ndarray) -> np.ndarray:
        """One primal-dual active-set step: violated facets join, facets with negative multipliers leave."""
        scale = 1e-6 * (1.0 + np.abs(f).max(1, keepdims=True))
        add = (np.einsum("kpm,km->kp", G, f) > scale) & ~active
        drop = (mu < -1e-9 * (1.0 + np.abs(mu).max(1, keepdims=True))) & active
        return (active | add) & ~drop

    def _solve(self, h, J, w_f, G, active, rays):
        G2, act2 = independent_active_rows(G, active)
        K, f, lam, mu = kkt_solve(h, J, w_f, self.w_tau, G2, act2, self.n_root)
        bad = optimality_violated(G, active, act2 & (G2 != G).any(-1), f, mu, rays)
        return K, f, lam, mu, bad


def _frames(rays: dict[int, np.ndarray], idx: np.ndarray) -> dict[int, np.ndarray]:
    """The rays of frames ``idx`` (per-frame rays are sliced; one cone for all frames is kept)."""
    return {i: (r if r.ndim == 2 else r[idx]) for i, r in rays.items()}


def _pad_kkt(K: np.ndarray, size: int) -> np.ndarray:
    """K (N, n, n) embedded in (N, size, size) with an identity block: extra unknowns stay 0."""
    n = K.shape[1]
    if n == size:
        return K
    out = np.zeros((K.shape[0], size, size))
    out[:, :n, :n] = K
    out[:, np.arange(n, size), np.arange(n, size)] = 1.0
    return out
