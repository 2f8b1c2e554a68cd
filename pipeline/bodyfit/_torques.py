"""The joint torques (and root wrench) a frame's motion needs under given contact forces: re-fit terms.

With the centroidal fit's force ``f_i`` (W, N) on each limb applied at its contact point as an
external force, the actuated rows of the inverse dynamics ``tau = RNEA(q, v, a, f_ext)[6:]`` are the
torques the limbs in contact would have to give for the body to move as fitted; the dynamics stage
computes the same torques (``tau = h_tau - J_tau^T f``, ``pipeline.dynamics``). Each row is divided by
its joint's table 3.1 bound (``pipeline.dynamics.torque_bounds``) and a sigma, so the re-fit prefers
poses whose motion the limbs in contact can carry within the limits, rather than leave the dynamics'
QP to put force on a free limb instead (README, step 6). The 6 root rows of the same inverse dynamics
are the wrench the forces leave unbalanced (``physics_root_rows``: the momentum rows' balance with an
exact Jacobian); a row whose scale is 0 is left out.

Jacobians w.r.t. tangent steps of q, v and a: pinocchio's ``computeRNEADerivatives`` with the
external forces, which holds each force fixed in its joint's local frame; a force fixed in the wall
frame at a point fixed on the body differs from that by the term ``-J_p^T [f]x J_w`` (the force
does not turn with the body; J_p the point's linear and J_w its joint's angular Jacobian, W).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

__all__ = ["ForceModel", "force_rows", "torque_rows"]


@dataclass(frozen=True)
class ForceModel:
    """The limbs' forces of one frame as unknowns of the fit, costed as the dynamics' QP costs them:
    ``weight`` (4,) 1/N per limb (RF, LF, RH, LH; a free limb's is eq. 3.8's 10^4, relative), ``facets``
    (4, F, 3) each unilateral limb's cone facets (a force f is inside where every ``facet . f <= 0``;
    zero rows for a bilateral hand), ``cone_sigma_n`` the sigma of a force outside a facet, N."""

    weight: np.ndarray
    facets: np.ndarray
    cone_sigma_n: float


def force_rows(model: ForceModel, forces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rows of the forces' own cost and their Jacobian (R, 12) w.r.t. the forces (4, 3): each limb's
    force over its weight, then each cone facet it is outside of (a penalty)."""
    out = np.einsum("ifa,ia->if", model.facets, forces)
    active = out > 0.0
    rows = np.r_[(model.weight[:, None] * forces).ravel(), np.where(active, out, 0.0).ravel() / model.cone_sigma_n]
    J_cone = np.zeros((*out.shape, 4, 3))
    limb = np.arange(4)
    J_cone[limb, :, limb, :] = model.facets * active[..., None] / model.cone_sigma_n
    return rows, np.vstack([np.diag(np.repeat(model.weight, 3)), J_cone.reshape(out.size, 12)])


_LWA = pin.LOCAL_WORLD_ALIGNED


def torque_rows(model: pin.Model, data: pin.Data, q: np.ndarray, v: np.ndarray, a: np.ndarray,
                frames: Sequence[int], forces: np.ndarray,
                scale: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """The scaled generalised forces ``scale * RNEA(q, v, a, f_ext)`` with the forces ``forces`` (C, 3)
    (W, N) on the body at the frames ``frames`` (C,) of ``model``, in the rows where ``scale`` (nv,) is
    not 0 (R,), and their Jacobians (R, nv) w.r.t. a tangent step of q, and w.r.t. v and a, and
    (R, 3 C) w.r.t. the forces.

    The 6 root rows are the wrench the forces leave unbalanced (in the root joint's frame: N, then N m
    about its origin), the others the joint torques; ``scale`` is e.g. 1 / (torque bound x sigma).
    """
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    fext = pin.StdVec_Force()
    for _ in range(model.njoints):
        fext.append(pin.Force.Zero())
    correction = np.zeros((model.nv, model.nv))
    J_c = np.zeros((3 * len(frames), model.nv))
    for c, (frame, f) in enumerate(zip(frames, np.asarray(forces, float), strict=True)):
        J_p = pin.getFrameJacobian(model, data, frame, _LWA)[:3]
        J_c[3 * c : 3 * c + 3] = J_p
        if not np.any(f):
            continue
        joint = model.frames[frame].parentJoint
        p = data.oMf[frame].translation
        fext[joint] += data.oMi[joint].actInv(pin.Force(f, np.cross(p, f)))
        J_w = pin.getJointJacobian(model, data, joint, pin.WORLD)[3:]
        correction -= J_p.T @ pin.skew(f) @ J_w
    tau = pin.rnea(model, data, q, v, a, fext)
    dq, dv, da = pin.computeRNEADerivatives(model, data, q, v, a, fext)  # da: the (symmetric) mass matrix
    rows = np.flatnonzero(scale)
    s = scale[rows, None]
    return scale[rows] * tau[rows], s * (dq + correction)[rows], s * dv[rows], s * da[rows], -s * J_c.T[rows]
