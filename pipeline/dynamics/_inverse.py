"""Inverse dynamics with contact-force disambiguation (thesis ch. 3, §4.3.4), batched over frames."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel
from pipeline.dynamics._cones import cone_facets, foot_normal
from pipeline.dynamics._qp import INFEASIBLE, OK, UNSUPPORTED, QPBatch, solve_fast, solve_reference
from pipeline.dynamics._terms import N_ROOT, DynamicsTerms, dynamics_terms
from pipeline.errors import InputError

__all__ = ["ContactSpec", "IDResult", "assemble_qp", "climbing_contacts", "inverse_dynamics", "solve_id"]


@dataclass(frozen=True)
class ContactSpec:
    """Per-frame contact weights and per-contact friction model.

    Attributes
    ----------
    weights : ndarray, shape (N, nc)
        Diagonal of W_lambda per contact point (applied to its 3 force components).
    available : ndarray, shape (N, nc), bool
        Whether each point may carry force (alpha > 0); force at an unavailable point is reported.
    normals : ndarray, shape (nc, 3) or (N, nc, 3)
        Unit cone normals, wall frame (direction of a push from the hold on the limb).
    mu : ndarray, shape (nc,) or (N, nc)
        Friction coefficients.
    unilateral : ndarray, shape (nc,), bool
        True: force constrained to the polyhedral cone; False: bilateral, unconstrained.
    n_facets : int
        Facets per cone (3..8).
    """

    weights: np.ndarray
    available: np.ndarray
    normals: np.ndarray
    mu: np.ndarray
    unilateral: np.ndarray
    n_facets: int = 8

    def cone_rows(self, n_frames: int) -> np.ndarray:
        """Facet normals (N, n_unilateral, n_facets, 3) of the unilateral contacts."""
        normals = np.broadcast_to(self.normals, (n_frames, *np.shape(self.normals)[-2:]))
        mu = np.broadcast_to(self.mu, (n_frames, np.shape(self.mu)[-1]))
        rows = [cone_facets(normals[:, i], mu[:, i], self.n_facets) for i in np.flatnonzero(self.unilateral)]
        return np.stack(rows, axis=1) if rows else np.zeros((n_frames, 0, self.n_facets, 3))


def climbing_contacts(
    alpha: np.ndarray,
    weights: np.ndarray | None = None,
    *,
    mu: float = 0.8,
    foot_tilt_deg: float = 30.0,
    n_facets: int = 8,
    wall_normal: np.ndarray = (0.0, 0.0, 1.0),
) -> ContactSpec:
    """The thesis' climbing contact model for limbs RF, LF, RH, LH (§4.4.3).

    Feet: unilateral, friction ``mu``, normal tilted ``foot_tilt_deg`` from up along the wall
    towards the wall's outward ``wall_normal`` (``foot_normal``); hands: bilateral. Weights
    default to 10^(4(1 - 2 alpha)) (eq. 3.8).

    Parameters
    ----------
    alpha : ndarray, shape (N, 4)
        Contact availability in [0, 1].
    """
    from pipeline.dynamics._weights import availability_to_weight

    alpha = np.atleast_2d(np.asarray(alpha, dtype=float))
    if alpha.shape[1] != 4:
        raise InputError(f"climbing_contacts: alpha must be (N, 4) for RF, LF, RH, LH; got {alpha.shape}")
    normals = np.array([foot_normal(foot_tilt_deg, wall_normal)] * 2 + [[0.0, 1.0, 0.0]] * 2)
    w = availability_to_weight(alpha) if weights is None else np.asarray(weights, dtype=float)
    return ContactSpec(w, alpha > 0.0, normals, np.full(4, mu), np.array([True, True, False, False]), n_facets)


@dataclass(frozen=True)
class IDResult:
    """Per-frame inverse-dynamics result (a failed frame is reported, never patched).

    Attributes
    ----------
    f : (N, nc, 3)  contact forces on the body, wall frame, N (NaN where infeasible).
    tau : (N, nv - 6)  joint torques (eq. 4.10), N m, pinocchio joint axes.
    residual : (N,)  max |root Newton-Euler residual| of eq. 3.1, N or N m.
    friction_violation : (N,)  max distance outside a friction cone facet, N (0 inside).
    unsupported_force : (N,)  sum of force norms at unavailable contact points, N.
    status : (N,) int8  0 ok, 1 infeasible (QP has no solution), 2 unsupported (needs force
        at points not in contact).
    cost : (N,)  tau' W_tau tau + f' W_lambda f.
    n_fallback : int  frames solved by the reference solver inside the fast path.
    """

    f: np.ndarray
    tau: np.ndarray
    residual: np.ndarray
    friction_violation: np.ndarray
    unsupported_force: np.ndarray
    status: np.ndarray
    cost: np.ndarray
    n_fallback: int = 0

    @property
    def success(self) -> np.ndarray:
        """(N,) bool: status == 0."""
        return self.status == OK


def _weights_2d(w_tau: np.ndarray, n: int, n_tau: int) -> np.ndarray:
    w = np.asarray(w_tau, dtype=float)
    if w.shape[-1] != n_tau or w.ndim > 2:
        raise InputError(f"torque weights have shape {w.shape}; expected ({n_tau},) or (N, {n_tau})")
    return np.broadcast_to(w, (n, n_tau))


def assemble_qp(
    terms: DynamicsTerms, contacts: ContactSpec, w_tau: np.ndarray, tau_max: np.ndarray | None = None
) -> QPBatch:
    """Build the K = N per-frame QPs of eq. 4.12-4.14 (exposed for path-parameterised optimisers).

    Parameters
    ----------
    w_tau : ndarray, shape (nv - 6,) or (N, nv - 6)
        Diagonal of W_tau.
    tau_max : ndarray, shape (nv - 6,), optional
        Symmetric torque bounds, N m (adds 2 (nv - 6) inequality rows).
    """
    Jc = terms.Jc
    n, m, nv = Jc.shape
    if contacts.weights.shape != (n, m // 3):
        raise InputError(f"contact weights have shape {contacts.weights.shape}; expected ({n}, {m // 3})")
    J_tau, J_r = Jc[:, :, N_ROOT:], Jc[:, :, :N_ROOT]
    w = _weights_2d(w_tau, n, nv - N_ROOT)
    JW = J_tau * w[:, None, :]
    P = np.einsum("kmj,knj->kmn", JW, J_tau)
    P[:, np.arange(m), np.arange(m)] += np.repeat(contacts.weights, 3, axis=1)
    g = -np.einsum("kmj,kj->km", JW, terms.h_tau)
    G, u = _cone_constraints(contacts, n, m)
    if tau_max is not None:
        bound = np.asarray(tau_max, dtype=float)
        G = np.concatenate([G, np.swapaxes(-J_tau, 1, 2), np.swapaxes(J_tau, 1, 2)], axis=1)
        u = np.concatenate([u, bound - terms.h_tau, bound + terms.h_tau], axis=1)
    return QPBatch(P, g, np.swapaxes(J_r, 1, 2), terms.h_r, G, u)


def _cone_constraints(contacts: ContactSpec, n: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    rows = contacts.cone_rows(n)
    nf = contacts.n_facets
    G = np.zeros((n, rows.shape[1] * nf, m))
    for j, i in enumerate(np.flatnonzero(contacts.unilateral)):
        G[:, j * nf : (j + 1) * nf, 3 * i : 3 * i + 3] = rows[:, j]
    return G, np.zeros((n, G.shape[1]))


def solve_id(
    terms: DynamicsTerms,
    contacts: ContactSpec,
    w_tau: np.ndarray,
    *,
    solver: str = "fast",
    tau_max: np.ndarray | None = None,
    unsupported_tol_n: float = np.inf,
) -> IDResult:
    """Solve the contact-force QP for precomputed terms and build the per-frame report.

    Parameters
    ----------
    solver : {"fast", "quadprog", "proxsuite"}
    unsupported_tol_n : float
        A frame needing more than this force (N, summed norms) at unavailable points is status 2.
    """
    qp = assemble_qp(terms, contacts, w_tau, tau_max)
    n_fallback = 0
    if solver == "fast" and tau_max is None:
        f, status, n_fallback = solve_fast(qp)
    elif solver in ("fast", "quadprog", "proxsuite"):
        f, status = solve_reference(qp, "proxsuite" if solver == "proxsuite" else "quadprog")
    else:
        raise InputError(f"unknown QP solver {solver!r}; valid: fast, quadprog, proxsuite")
    return _report(terms, contacts, w_tau, qp, f, status, unsupported_tol_n, n_fallback)


def _report(terms, contacts, w_tau, qp, f, status, unsupported_tol_n, n_fallback) -> IDResult:
    n, m = f.shape
    tau = terms.h_tau - np.einsum("kmj,km->kj", terms.Jc[:, :, N_ROOT:], f)
    residual = np.abs(np.einsum("krm,km->kr", qp.A, f) - qp.b).max(axis=1)
    viol = np.einsum("kpm,km->kp", qp.G, f) - qp.u
    viol = np.maximum(viol.max(axis=1, initial=0.0), 0.0)
    forces = f.reshape(n, m // 3, 3)
    unsupported = (np.linalg.norm(forces, axis=2) * ~contacts.available).sum(axis=1)
    w = _weights_2d(w_tau, n, tau.shape[1])
    cost = (w * tau**2).sum(1) + (np.repeat(contacts.weights, 3, axis=1) * f**2).sum(1)
    status = status.copy()
    status[(status == OK) & (unsupported > unsupported_tol_n)] = UNSUPPORTED
    bad = status == INFEASIBLE
    for x in (residual, viol, unsupported, cost):
        x[bad] = np.nan
    return IDResult(forces, tau, residual, viol, unsupported, status, cost, n_fallback)


def inverse_dynamics(
    body: BodyModel,
    data: pin.Data,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    contacts: ContactSpec,
    w_tau: np.ndarray,
    **options,
) -> IDResult:
    """Inverse dynamics of N frames: h and Jacobians with pinocchio, then the batched QP.

    Parameters
    ----------
    q : ndarray, shape (N, nq)
    v, a : ndarray, shape (N, nv)
    contacts : ContactSpec
        One column per ``body.contact_names`` point.
    w_tau : ndarray, shape (nv - 6,) or (N, nv - 6)
    **options
        ``solver``, ``tau_max``, ``unsupported_tol_n`` of :func:`solve_id`.
    """
    return solve_id(dynamics_terms(body, data, q, v, a), contacts, w_tau, **options)
