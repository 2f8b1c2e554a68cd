"""The known terms of the equation of motion (eq. 3.1, 4.9-4.11), batched over frames."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel, check_q
from pipeline.errors import InputError

__all__ = ["DynamicsTerms", "dynamics_terms"]

N_ROOT = 6


@dataclass(frozen=True)
class DynamicsTerms:
    """h = M a + C(q, v) (gravity included) and the contact-point Jacobians, per frame.

    Attributes
    ----------
    h : ndarray, shape (N, nv)
        Generalised forces needed without contacts (``pinocchio.rnea``); root rows in the
        pelvis frame (pinocchio's free-flyer convention), N and N m.
    J : ndarray, shape (N, nc, 3, nv)
        Linear Jacobians of the contact points in world-aligned axes: J[k, i] maps v to the
        wall-frame velocity of contact point i, so J[k, i].T @ f maps a wall-frame force f (N) to
        generalised forces.
    """

    h: np.ndarray
    J: np.ndarray

    @property
    def h_r(self) -> np.ndarray:
        """Root part of h, (N, 6) (eq. 4.11)."""
        return self.h[:, :N_ROOT]

    @property
    def h_tau(self) -> np.ndarray:
        """Actuated part of h, (N, nv - 6) (eq. 4.10)."""
        return self.h[:, N_ROOT:]

    @property
    def Jc(self) -> np.ndarray:  # noqa: N802 (thesis notation J_c)
        """Stacked contact Jacobian, (N, 3 nc, nv): rows = contact points x (x, y, z)."""
        n, nc, _, nv = self.J.shape
        return self.J.reshape(n, 3 * nc, nv)


def _check_va(body: BodyModel, name: str, x: np.ndarray, n: int) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.shape != (n, body.nv):
        raise InputError(f"{name} has shape {x.shape}; expected ({n}, {body.nv})")
    return x


def dynamics_terms(body: BodyModel, data: pin.Data, q: np.ndarray, v: np.ndarray, a: np.ndarray) -> DynamicsTerms:
    """Compute h and the contact Jacobians for every frame.

    Parameters
    ----------
    q : ndarray, shape (N, nq)
    v, a : ndarray, shape (N, nv)

    Returns
    -------
    DynamicsTerms
    """
    q = check_q(body, np.atleast_2d(q))
    n = q.shape[0]
    v, a = _check_va(body, "v", np.atleast_2d(v), n), _check_va(body, "a", np.atleast_2d(a), n)
    model, frames = body.model, body.contact_frame_ids
    h = np.empty((n, body.nv))
    J = np.empty((n, len(frames), 3, body.nv))
    world = pin.LOCAL_WORLD_ALIGNED
    for k in range(n):
        h[k] = pin.rnea(model, data, q[k], v[k], a[k])
        pin.computeJointJacobians(model, data, q[k])
        for i, fid in enumerate(frames):
            J[k, i] = pin.getFrameJacobian(model, data, fid, world)[:3]
    return DynamicsTerms(h, J)
