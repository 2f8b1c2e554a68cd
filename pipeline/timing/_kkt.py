"""Exact derivatives of the per-frame contact-force QP (eq. 4.12-4.14) through its active set.

The QP itself is solved by :mod:`pipeline.dynamics`; given the facets it found active, the optimum
is the solution of one linear KKT system, so forces and torques are smooth functions of
(h, J, W_k) for a fixed active set and autograd through a batched ``torch.linalg.solve`` gives the
exact gradient of the timing cost (piecewise: it changes where the active set changes).
"""

from __future__ import annotations

import numpy as np
import torch

__all__ = ["independent_active_rows", "kkt_forces", "optimality_violated"]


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


def kkt_forces(
    h: torch.Tensor,
    J: torch.Tensor,
    w_f: torch.Tensor,
    w_tau: torch.Tensor,
    G: torch.Tensor,
    active: torch.Tensor,
    *,
    n_root: int = 6,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Forces and torques of the frame QPs restricted to their active facets (batched).

    min_f (h_tau - J_tau^T f)^T W_tau (h_tau - J_tau^T f) + f^T diag(w_f) f
    s.t. J_r^T f = h_r and G_j f = 0 for every active facet j.

    Parameters
    ----------
    h : Tensor, shape (N, nv)
        Generalised forces M a + C (root part first), per frame.
    J : Tensor, shape (N, 3 n_c, nv)
        Stacked contact Jacobians (linear, world-aligned), per frame.
    w_f : Tensor, shape (N, 3 n_c)
        Diagonal of W_k per frame.
    w_tau : Tensor, shape (nv - n_root,)
        Diagonal of W_tau.
    G : Tensor, shape (N, m, 3 n_c)
        Friction-cone facet rows (F f <= 0), per frame.
    active : Tensor of bool, shape (N, m)
        Facets active at the optimum (from the QP solver).

    Returns
    -------
    (f, tau, mu) : Tensors of shapes (N, 3 n_c), (N, nv - n_root) and (N, m): forces, torques and
        the multipliers of the active rows (>= 0 at a true optimum; 0 on inactive rows).
    """
    n, nf, _ = J.shape
    m = G.shape[1]
    Jr, Jt = J[:, :, :n_root], J[:, :, n_root:]
    ht, hr = h[:, n_root:], h[:, :n_root]
    H = Jt @ (w_tau[:, None] * Jt.transpose(1, 2)) + torch.diag_embed(w_f)
    Ga = G * active[:, :, None].to(G.dtype)
    eye = torch.diag_embed((~active).to(G.dtype))
    K = torch.cat([torch.cat([H, Jr, Ga.transpose(1, 2)], 2),
                   torch.cat([Jr.transpose(1, 2), h.new_zeros(n, n_root, n_root + m)], 2),
                   torch.cat([Ga, h.new_zeros(n, m, n_root), eye], 2)], 1)
    rhs = torch.cat([(Jt @ (w_tau * ht)[:, :, None])[:, :, 0], hr, h.new_zeros(n, m)], 1)
    sol = torch.linalg.solve(K, rhs)
    f, mu = sol[:, :nf], sol[:, nf + n_root :]
    tau = ht - (Jt.transpose(1, 2) @ f[:, :, None])[:, :, 0]
    return f, tau, mu


def optimality_violated(G: np.ndarray, active: np.ndarray, replaced: np.ndarray, f: np.ndarray,
                        mu: np.ndarray) -> np.ndarray:
    """Frames (N,) bool where an assumed active set is not optimal: an inactive facet violated, a
    negative multiplier on an active facet, or a contact at the cone apex (not checked: re-solve)."""
    scale = 1e-6 * (1.0 + np.abs(f).max(1, keepdims=True))
    primal = ((np.einsum("kpm,km->kp", G, f) > scale) & ~active).any(1)
    dual = ((mu < -1e-9 * (1.0 + np.abs(mu).max(1, keepdims=True))) & active & ~replaced).any(1)
    return primal | dual | replaced.any(1)
