"""Keypose inverse kinematics: weighted residuals solved by the body's manifold Levenberg–Marquardt."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from pipeline.body import HINGE_RANGES, BodyModel, solve_dense
from pipeline.route import height_in_front

__all__ = ["IKResult", "IKTask", "solve_ik"]

#: Frames kept off the wall (z >= clearance) besides the free contact points.
CLEARANCE_FRAMES = ("r_knee", "l_knee", "r_elbow", "l_elbow", "head", "r_ankle", "l_ankle")
_LWA = pin.LOCAL_WORLD_ALIGNED


@dataclass
class IKTask:
    """What one IK solve asks for.

    Attributes
    ----------
    targets : ndarray, shape (4, 3)
        Contact-point targets in W (RF, LF, RH, LH), m; NaN rows are free limbs.
    q_ref : ndarray, shape (nq,)
        Posture the solution stays close to (root excluded).
    com : ndarray, shape (3,) or None
        CoM target in W, m.
    dof_mask : ndarray of bool, shape (nv,) or None
        Velocity dofs allowed to move (None: all).
    weights : dict
        ``contact, com, posture, wall`` weights, ``clearance`` (m) and optionally ``root``, the
        weight of the root orientation's distance to ``q_ref`` (default 0: free).
    planes : (ndarray (n_p, 3), ndarray (n_p,)) or None
        A wall of several faces (``Route.planes``): frames are kept ``clearance`` in front of the
        face each is least in front of; None: the plane z = 0.
    """

    targets: np.ndarray
    q_ref: np.ndarray
    com: np.ndarray | None = None
    dof_mask: np.ndarray | None = None
    weights: dict = field(
        default_factory=lambda: {"contact": 10.0, "com": 1.0, "posture": 0.1, "wall": 10.0, "clearance": 0.03}
    )
    planes: tuple[np.ndarray, np.ndarray] | None = None


@dataclass(frozen=True)
class IKResult:
    """An IK solution and how far each limb is from its target (NaN for free limbs), m."""

    q: np.ndarray
    distance: np.ndarray
    iterations: int
    success: bool
    reason: str


def solve_ik(
    body: BodyModel, data: pin.Data, q_init: np.ndarray, task: IKTask, *, max_iter: int = 200, tol: float = 1e-3
) -> IKResult:
    """Levenberg–Marquardt (:func:`pipeline.body.solve_dense`) on the weighted residuals of ``task``.

    Steps are taken on the configuration manifold (``pinocchio.integrate``) and hinges are clamped
    to ``HINGE_RANGES`` after each; the solve stops when a step lowers the cost by less than 1e-12
    of it or is shorter than 1e-9. Success = every constrained limb within ``tol`` of its target.
    """
    fit = solve_dense(
        body.model,
        _clamp_hinges(body, np.array(q_init, dtype=float)),
        lambda q: _residuals(body, data, q, task),
        max_iter=max_iter,
        rtol=1e-12,
        step_tol=1e-9,
        project=lambda q: _clamp_hinges(body, q),
    )
    q, it = fit.q, fit.iterations
    dist = _distances(body, data, q, task.targets)
    ok = bool(np.all(np.nan_to_num(dist, nan=0.0) <= tol))
    reason = "converged" if ok else f"limb(s) off target by up to {np.nanmax(dist):.3f} m (solver: {fit.reason})"
    return IKResult(q, dist, it, ok, reason)


def _residuals(body: BodyModel, data: pin.Data, q: np.ndarray, task: IKTask):
    model, w = body.model, task.weights
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    rows, jacs = [], []
    for i, fid in enumerate(body.contact_frame_ids):
        Jf = pin.getFrameJacobian(model, data, fid, _LWA)[:3]
        p = data.oMf[fid].translation
        if not np.isnan(task.targets[i, 0]):
            rows.append(w["contact"] * (p - task.targets[i]))
            jacs.append(w["contact"] * Jf)
        else:
            _clearance(rows, jacs, *height_in_front(p, Jf, task.planes), w)
    for name in CLEARANCE_FRAMES:
        fid = body.frame_id(name)
        Jz = pin.getFrameJacobian(model, data, fid, _LWA)[:3]
        _clearance(rows, jacs, *height_in_front(data.oMf[fid].translation, Jz, task.planes), w)
    if task.com is not None and w["com"] > 0:
        rows.append(w["com"] * (pin.centerOfMass(model, data, q) - task.com))
        jacs.append(w["com"] * pin.jacobianCenterOfMass(model, data, q))
    post = pin.difference(model, task.q_ref, q)
    scale = np.full(body.nv, w["posture"])
    scale[:3], scale[3:6] = 0.0, w.get("root", 0.0)  # root position free, orientation by its own weight
    rows.append(scale * post)
    jacs.append(np.diag(scale))
    r, J = np.concatenate([np.atleast_1d(x) for x in rows]), np.vstack([np.atleast_2d(j) for j in jacs])
    if task.dof_mask is not None:
        J = J * task.dof_mask[None, :]
    return r, J


def _clearance(rows, jacs, z, Jz, w) -> None:
    gap = z - w["clearance"]
    rows.append(np.array([w["wall"] * min(gap, 0.0)]))
    jacs.append(w["wall"] * Jz[None, :] * (gap < 0.0))


def _clamp_hinges(body: BodyModel, q: np.ndarray) -> np.ndarray:
    for joint, (lo, hi) in HINGE_RANGES.items():
        sl = body.idx_q[joint]
        q[sl] = np.clip(q[sl], lo, hi)
    return q


def _distances(body: BodyModel, data: pin.Data, q: np.ndarray, targets: np.ndarray) -> np.ndarray:
    pin.framesForwardKinematics(body.model, data, q)
    p = np.stack([data.oMf[fid].translation for fid in body.contact_frame_ids])
    return np.linalg.norm(p - targets, axis=1)
