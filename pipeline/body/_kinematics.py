"""Kinematics on the body model: working memory, FK, contact points, CoM, poses."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from pipeline.body._model import BodyModel
from pipeline.errors import InputError

__all__ = [
    "body_data",
    "check_q",
    "com",
    "contact_points",
    "default_pose",
    "forward_kinematics",
    "pose_from_rotations",
    "rotated_body",
]

#: Default climbing pose: joint -> rotation vector (ball, rad, parent axes) or angle (hinge, rad).
_DEFAULT_ROTATIONS: Mapping[str, object] = {
    "r_shoulder": (-0.2, 0.02, 2.98),
    "l_shoulder": (-0.2, -0.02, -2.98),
    "r_elbow": 1.04,
    "l_elbow": 1.04,
    "r_hip": (1.57, 0.0, 0.47),
    "l_hip": (1.57, 0.0, -0.47),
    "r_knee": 2.14,
    "l_knee": 2.14,
    "r_ankle": (-0.07, 0.14, -0.08),
    "l_ankle": (-0.07, -0.14, 0.08),
    "lumbar": (0.01, 0.0, 0.0),
}
#: Root (mid hip joint centres) of the default pose in the wall frame, m.
_DEFAULT_ROOT = (0.0, 1.0, 0.35)


def body_data(body: BodyModel) -> pin.Data:
    """Fresh pinocchio working memory for ``body`` (one per thread / per trajectory)."""
    return body.model.createData()


def check_q(body: BodyModel, q: np.ndarray) -> np.ndarray:
    """``q`` as a float array of shape (..., nq); a wrong shape is an InputError naming it."""
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (body.nq,):
        raise InputError(f"q has shape {q.shape}; expected (..., {body.nq}) for this body model")
    return q


def forward_kinematics(body: BodyModel, data: pin.Data, q: np.ndarray) -> None:
    """Joint and frame placements of configuration ``q`` (nq,) into ``data`` (oMi, oMf)."""
    pin.framesForwardKinematics(body.model, data, check_q(body, q))


def contact_points(body: BodyModel, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """World (wall-frame) positions of the contact points, m.

    Parameters
    ----------
    q : ndarray, shape (nq,) or (N, nq)

    Returns
    -------
    ndarray, shape (nc, 3) or (N, nc, 3)
        One row per contact point in ``body.contact_names`` order (RF, LF, RH, LH).
    """
    q = check_q(body, q)
    if q.ndim == 2:
        return np.stack([contact_points(body, data, qk) for qk in q])
    forward_kinematics(body, data, q)
    return np.stack([data.oMf[fid].translation.copy() for fid in body.contact_frame_ids])


def com(body: BodyModel, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """Whole-body centre of mass in the wall frame, m; shape (3,) or (N, 3) like ``q``."""
    q = check_q(body, q)
    if q.ndim == 2:
        return np.stack([com(body, data, qk) for qk in q])
    return pin.centerOfMass(body.model, data, q).copy()


def pose_from_rotations(
    body: BodyModel, root_xyz, rotations: Mapping[str, object], root_rotation=(0.0, 0.0, 0.0)
) -> np.ndarray:
    """Configuration from a root position and per-joint rotations; unnamed joints stay neutral.

    Parameters
    ----------
    root_xyz : array_like, shape (3,)
        Root (mid hip joint centres) in the wall frame, m.
    rotations : Mapping[str, object]
        Ball joint -> rotation vector (3,), rad, in the parent body's axes; hinge -> angle, rad.
    root_rotation : array_like, shape (3,)
        Rotation vector of the pelvis in the wall frame, rad.
    """
    q = pin.neutral(body.model)
    q[:3] = root_xyz
    q[3:7] = pin.Quaternion(pin.exp3(np.asarray(root_rotation, float))).coeffs()
    for joint, value in rotations.items():
        if joint not in body.idx_q:
            raise InputError(f"pose: unknown joint {joint!r}; known joints: {list(body.idx_q)}")
        sl = body.idx_q[joint]
        if sl.stop - sl.start == 4:
            q[sl] = pin.Quaternion(pin.exp3(np.asarray(value, float))).coeffs()
        else:
            q[sl] = float(value)
    return q


def default_pose(body: BodyModel) -> np.ndarray:
    """Default climbing pose q0 (nq,): facing the wall (front towards -z), hands up, frog legs.

    The climber's back faces the camera (+z), root 0.35 m out from the wall at 1 m height. For the
    default 1.75 m climber the hands are at (+-0.30, 1.95, 0.03) m and the toes at
    (+-0.30, 0.50, 0.06) m: arms raised, elbows bent 60 deg, hips flexed 90 deg, knees 123 deg.
    """
    return pose_from_rotations(body, _DEFAULT_ROOT, _DEFAULT_ROTATIONS)


def rotated_body(q: np.ndarray, R: np.ndarray, shift: np.ndarray | None = None) -> np.ndarray:
    """Configurations ``q`` (nq,) or (N, nq) with the whole body rotated by ``R`` (3, 3) about W's
    origin, then shifted by ``shift`` (3,) m: the root's placement moved, the joints unchanged."""
    q = np.array(q, dtype=float)
    flat = np.atleast_2d(q)
    R, shift = np.asarray(R, float), np.zeros(3) if shift is None else np.asarray(shift, float)
    for row in flat:
        row[:3] = R @ row[:3] + shift
        turned = pin.Quaternion(R) * pin.Quaternion(row[6], row[3], row[4], row[5])  # (w, x, y, z)
        row[3:7] = turned.normalized().coeffs()  # (x, y, z, w), pinocchio's order
    return flat.reshape(q.shape)
