"""Contact models and solves of the validation: floor and hold contacts, least-residual fallback.

The inverse dynamics itself is the shared core (:mod:`pipeline.dynamics`); this module only sets
up walking/vaulting contacts and, for frames where the core reports the QP infeasible (the measured
kinematics need a centre of pressure outside the feet), supplies the forces inside the friction
cones that come closest to the root Newton-Euler equations, so every frame gets a prediction and
its root residual is reported instead of the frame being dropped.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin
import quadprog

from pipeline.body import BodyModel, body_data
from pipeline.dynamics import INFEASIBLE, ContactSpec, DynamicsTerms, assemble_qp, availability_to_weight, solve_id
from pipeline.errors import InputError

__all__ = ["ValidationSolve", "com_wrench", "force_error_stats", "point_contacts", "solve_with_fallback"]

#: Weight of the root force rows against the moment rows in the fallback (1 N ~ 10 N m).
FORCE_ROW_WEIGHT = 100.0


@dataclass(frozen=True)
class ValidationSolve:
    """Forces of every frame: the core's solution, or the least-residual fallback where infeasible.

    Attributes
    ----------
    f : ndarray, shape (N, nc, 3)   forces on the body, N
    status : ndarray, shape (N,)    the core's status (0 ok, 1 infeasible, 2 unsupported)
    residual : ndarray, shape (N,)  max |root Newton-Euler residual| of the reported forces, N or N m
    """

    f: np.ndarray
    status: np.ndarray
    residual: np.ndarray


def point_contacts(
    alpha: np.ndarray, unilateral: np.ndarray, *, mu: float = 0.8, normal=(0.0, 1.0, 0.0)
) -> ContactSpec:
    """ContactSpec of points on level ground / level holds: eq. 3.8 weights, vertical cone normals.

    Parameters
    ----------
    alpha : ndarray, shape (N, nc)   availabilities in [0, 1]
    unilateral : ndarray, shape (nc,), bool   friction cone (True) or bilateral (False)
    """
    alpha = np.asarray(alpha, dtype=float)
    unilateral = np.asarray(unilateral, dtype=bool)
    if alpha.ndim != 2 or unilateral.shape != (alpha.shape[1],):
        raise InputError(f"point_contacts: alpha {alpha.shape} and unilateral {unilateral.shape} do not match")
    nc = alpha.shape[1]
    normals = np.tile(np.asarray(normal, dtype=float), (nc, 1))
    return ContactSpec(availability_to_weight(alpha), alpha > 0.0, normals, np.full(nc, mu), unilateral)


def solve_with_fallback(terms: DynamicsTerms, contacts: ContactSpec, w_tau: np.ndarray) -> ValidationSolve:
    """The core's QP per frame; where it is infeasible, the least-squares root residual in the cones."""
    res = solve_id(terms, contacts, w_tau)
    f = res.f.reshape(res.f.shape[0], -1).copy()
    bad = np.flatnonzero(res.status == INFEASIBLE)
    if bad.size:
        qp = assemble_qp(terms, contacts, w_tau)
        for k in bad:
            f[k] = _least_residual(qp.P[k], qp.g[k], qp.A[k], qp.b[k], qp.G[k], qp.u[k])
    qp_all = assemble_qp(terms, contacts, w_tau)
    residual = np.abs(np.einsum("krm,km->kr", qp_all.A, f) - qp_all.b).max(axis=1)
    return ValidationSolve(f.reshape(res.f.shape), res.status, residual)


def _least_residual(P, g, A, b, G, u) -> np.ndarray:
    """argmin |W (A f - b)|^2 + eps (f' P f / 2 + g' f) s.t. G f <= u (quadprog)."""
    w = np.r_[np.full(3, FORCE_ROW_WEIGHT), np.ones(3)]
    eps = 1e-6 * np.trace(A.T @ (w[:, None] * A)) / max(np.trace(P), 1e-12)
    H = A.T @ (w[:, None] * A) + eps * 0.5 * (P + P.T)
    a = A.T @ (w * b) - eps * g
    return quadprog.solve_qp(H, a, -G.T, -u, 0)[0]


def force_error_stats(pred: np.ndarray, measured: np.ndarray, weight_n: float) -> dict[str, float]:
    """Mean and RMS over all entries of |pred - measured| (norm over the last axis), in % of ``weight_n``."""
    err = np.linalg.norm(np.asarray(pred) - np.asarray(measured), axis=-1).ravel() / weight_n * 100.0
    if np.isnan(err).any():
        raise InputError("force_error_stats: NaN forces; every frame needs a prediction")
    return {"mean": float(err.mean()), "rms": float(np.sqrt(np.mean(err**2)))}


def com_wrench(body: BodyModel, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> np.ndarray:
    """m (a_CoM - g) per frame, (N, 3), N: the total external force the kinematics need (eq. 3.9)."""
    data = body_data(body)
    out = []
    for k in range(len(q)):
        pin.centerOfMass(body.model, data, q[k], v[k], a[k])
        out.append(body.mass * (data.acom[0] - body.model.gravity.linear))
    return np.array(out)
