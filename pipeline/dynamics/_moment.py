"""The moment a pose lacks: per frame, the smallest extra moment about the centre of mass that the
limbs in contact (their friction cones as the dynamics models them) need to hold the pose still, or
to move it as the fitted motion does.

The contact forces f_i at points p_i must give sum f_i = dP/dt - m g and
sum (p_i - c) x f_i = dL/dt about the centre of mass c (the centroidal momentum's rate; 0 and m g
up when still): the root rows of the equation of motion, which joint torques do not enter. This
solves min |M|^2 subject to those with + M on the moment rows and the cones (quadprog; a 1e-8
weight on f keeps it strictly convex).
M = 0: the contacts can carry the still pose (an unsupported frame is then the QP's choice between
force at a free limb and joint torques); M != 0: no forces at those limbs can. A shift dc of the
centre of mass changes the contact forces' moment about it by m g (dc_z, 0, -dc_x) (W: y up), so
M_x / (m g n_z) is the move along a wall normal n = (0, n_y, n_z) that would do the same (negative:
towards the wall).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import quadprog

from pipeline.body import BodyModel, body_data, com, contact_points
from pipeline.dynamics._inverse import ContactSpec

__all__ = ["moment_needed"]

G = 9.81


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _one(p: np.ndarray, c: np.ndarray, rate: np.ndarray, on: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """M (3,) for one frame: contact points p (4, 3), CoM c, the root wrench to supply ``rate`` (6,),
    limbs on (4,), cone facet rows (4, F, 3) (NaN rows: bilateral)."""
    limbs = np.flatnonzero(on)
    nf = 3 * len(limbs)
    n = nf + 3
    H = np.eye(n) * 1e-8
    H[nf:, nf:] = np.eye(3)
    A = np.zeros((6, n))
    b = rate
    A[3:, nf:] = np.eye(3)
    G_rows = []
    for j, i in enumerate(limbs):
        A[:3, 3 * j : 3 * j + 3] = np.eye(3)
        A[3:, 3 * j : 3 * j + 3] = _skew(p[i] - c)
        for facet in rows[i]:
            if np.isfinite(facet).all():
                g = np.zeros(n)
                g[3 * j : 3 * j + 3] = facet
                G_rows.append(g)
    Gm = np.array(G_rows).reshape(-1, n)
    try:
        x = quadprog.solve_qp(H, np.zeros(n), np.hstack([A.T, -Gm.T]), np.concatenate([b, np.zeros(len(Gm))]), 6)[0]
    except ValueError:
        return np.full(3, np.nan)
    return x[nf:]


def moment_needed(body: BodyModel, q: np.ndarray, contacts: ContactSpec, v: np.ndarray | None = None,
                  a: np.ndarray | None = None) -> np.ndarray:  # fmt: skip
    """(N, 3) N m, W: the extra moment each pose of ``q`` (N, nq) needs with the contacts' available
    limbs and cones (module docstring): held still, or with velocities and accelerations ``v``, ``a``
    (N, nv)."""
    data = body_data(body)
    c, p = com(body, data, q), contact_points(body, data, q)
    rate = np.zeros((len(q), 6))
    if v is not None and a is not None:
        for k in range(len(q)):
            pin.computeCentroidalMomentumTimeVariation(body.model, data, q[k], v[k], a[k])
            rate[k] = data.dhg.vector  # linear, then angular about the centre of mass, W axes
    rate[:, 1] += body.mass * G
    cone = contacts.cone_rows(len(q))  # (N, n_unilateral, F, 3)
    rows = np.full((len(q), 4, cone.shape[2], 3), np.nan)
    rows[:, np.flatnonzero(contacts.unilateral)] = cone
    return np.array([_one(p[k], c[k], rate[k], contacts.available[k], rows[k]) for k in range(len(q))])
