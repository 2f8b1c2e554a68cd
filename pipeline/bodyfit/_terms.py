"""One frame's residuals and their Jacobian in the tangent space at q: what the fit asks of a pose.

Every residual is divided by its standard deviation (``BodyFitConfig``), so the fit minimises one
sum of squares. Rows, per frame, in this order (a fixed count; rows that do not apply are 0):

- ``2 M`` reprojection rows: each landmark's pixel error, robustly down-weighted (soft-L1 of its
  norm) and scaled by ``sqrt(visibility) / sigma``; zero when the landmark is not seen;
- ``12`` pin rows: each limb's contact point minus its hold while the contacts say it is on one;
- ``D`` depth rows: along each limb segment, the camera-depth difference of its two ends against
  the pose model's own 3D landmarks (BlazePose's world landmarks), where both ends are seen;
- ``M`` clearance rows: how far a landmark is behind the surface it must stay in front of;
- ``1`` depth row: the pelvis's distance out from the wall against its prior;
- ``nv - 6`` posture rows: the joints' distance from the default pose;
- ``4`` hinge rows: elbow and knee angles beyond their range;
- ``4`` cone rows: the upper arms and thighs inside their forbidden limit cones (``LIMIT_CONES``);
- ``3`` centre-of-mass rows, only in a frame with a ``com_target`` (the physics re-fit, ``_physics.py``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.body import (
    HINGE_RANGES,
    LIMIT_CONES,
    BodyModel,
    MarkerSet,
    default_pose,
    pose_landmark_markers,
    with_contact_points,
)
from pipeline.bodyfit._config import BodyFitConfig
from pipeline.bodyfit._torques import ForceModel

__all__ = ["FitModel", "FrameEvidence", "frame_terms", "make_fit_model", "point_jacobians", "point_positions"]

_HINGES = ("r_elbow", "l_elbow", "r_knee", "l_knee")
_LIMB_AXIS = np.array([0.0, -1.0, 0.0])  # upper arm / thigh direction in its own frame (body._limits)
#: Segments (BlazePose index pairs) whose depth difference the pose model's 3D landmarks inform.
DEPTH_PAIRS = ((11, 13), (13, 15), (12, 14), (14, 16), (23, 25), (25, 27), (24, 26), (26, 28), (11, 12), (23, 24),
               (11, 23), (12, 24))  # fmt: skip
#: Landmarks (BlazePose indices) that may touch the wall: hands and feet.
_END_POINTS = frozenset({15, 16, 17, 18, 19, 20, 27, 28, 29, 30, 31, 32})


@dataclass(frozen=True)
class FitModel:
    """The body with one frame per landmark, per contact point and at the pelvis; fixed fit data."""

    body: BodyModel
    model: pin.Model
    landmark_index: np.ndarray  # (M,) BlazePose indices
    landmark_frames: tuple[int, ...]
    contact_frames: tuple[int, ...]
    clearance: np.ndarray  # (M,) m, minimum distance from the surface per landmark
    depth_pairs: np.ndarray  # (D, 2) rows of the landmark frames (positions in landmark_index)
    point_frames: tuple[int, ...]  # landmarks, then contact points, then the pelvis
    point_dofs: np.ndarray  # (P, nv) bool: the velocity coordinates that move each point (its joint's ancestors)
    accel_sigma: np.ndarray  # (nv,) the acceleration prior's sigma per velocity coordinate
    q_default: np.ndarray
    hinge_q: np.ndarray  # (4,) q indices of the hinges
    hinge_v: np.ndarray  # (4,) v indices
    hinge_lo: np.ndarray  # (4,) rad
    hinge_hi: np.ndarray  # (4,) rad
    config: BodyFitConfig
    cone_q: np.ndarray  # (C, 4) q indices of each cone joint's quaternion (x, y, z, w)
    cone_v: np.ndarray  # (C, 3) its v indices
    cone_axis: np.ndarray  # (C, 3) forbidden cone axes, parent frame
    cone_half_angle: np.ndarray  # (C,) rad

    @property
    def n_landmarks(self) -> int:
        return len(self.landmark_frames)


def make_fit_model(body: BodyModel, config: BodyFitConfig, landmark_offsets: np.ndarray | None = None) -> FitModel:
    """The fit's carrier model: ``body`` plus frames for the pose model's landmarks and the pelvis.

    ``landmark_offsets`` (M, 3) m move each landmark from its body-model point, in its body's frame
    (where the pose model marks it on this climber, :mod:`pipeline.bodyfit._calibrate`).
    """
    markers, index = pose_landmark_markers(body.climber)
    if landmark_offsets is not None:
        markers = MarkerSet(markers.names, markers.bodies, markers.offsets + landmark_offsets)
    contact_points = {n: _contact_spec(body, n) for n in body.contact_names}
    points = {
        **{f"lm_{n}": (b, o) for n, b, o in zip(markers.names, markers.bodies, markers.offsets, strict=True)},
        **contact_points,
        "pelvis": ("lower_trunk", np.zeros(3)),
    }
    carrier = with_contact_points(body, points)
    ids = carrier.contact_frame_ids
    m = len(markers.names)
    clearance = np.array([0.0 if i in _END_POINTS else config.clearance_m for i in index])
    row = {int(i): r for r, i in enumerate(index)}
    pairs = np.array([[row[a], row[b]] for a, b in DEPTH_PAIRS])
    model = carrier.model
    dofs = np.zeros((len(ids), model.nv), bool)
    for p, f in enumerate(ids):
        for j in model.supports[model.frames[f].parentJoint]:
            if j > 0:
                dofs[p, model.joints[j].idx_v : model.joints[j].idx_v + model.joints[j].nv] = True
    return FitModel(
        body, carrier.model, index, tuple(ids[:m]), tuple(ids[m : m + 4]), clearance, pairs, tuple(ids),
        dofs, _accel_sigma(model.nv, config),
        default_pose(body), np.array([body.idx_q[j].start for j in _HINGES]),
        np.array([body.idx_v[j].start for j in _HINGES]), np.array([HINGE_RANGES[j][0] for j in _HINGES]),
        np.array([HINGE_RANGES[j][1] for j in _HINGES]), config,
        np.array([np.arange(body.idx_q[j].start, body.idx_q[j].stop) for j in LIMIT_CONES]),
        np.array([np.arange(body.idx_v[j].start, body.idx_v[j].stop) for j in LIMIT_CONES]),
        np.array([c.axis for c in LIMIT_CONES.values()]), np.array([c.half_angle for c in LIMIT_CONES.values()]),
    )  # fmt: skip


def _accel_sigma(nv: int, config: BodyFitConfig) -> np.ndarray:
    """Sigma of each velocity coordinate's acceleration: the root's translation, then every rotation."""
    sigma = np.full(nv, config.accel_sigma_angular)
    sigma[:3] = config.accel_sigma_linear
    return sigma


def _contact_spec(body: BodyModel, name: str) -> tuple[str, np.ndarray]:
    frame = body.model.frames[body.frame_id(f"contact_{name}")]
    return body.model.frames[frame.parentFrame].name, frame.placement.translation.copy()


def point_positions(fm: FitModel, data: pin.Data, q: np.ndarray) -> np.ndarray:
    """Positions (P, 3) in W of the fit's points (landmarks, contact points, pelvis) at ``q``."""
    pin.framesForwardKinematics(fm.model, data, q)
    return np.array([data.oMf[f].translation for f in fm.point_frames])


@dataclass(frozen=True)
class FrameEvidence:
    """What one frame shows: landmark pixels and their weights, pins, the camera and the wall plane.

    px : (M, 2) px (0 where not seen).  weight : (M,) 1/px (0: not seen).  pins : (4, 3) m W (NaN: free).
    depth : (D,) m, the pose model's depth difference along each of ``DEPTH_PAIRS`` (0 where unknown); depth_weight
    (D,) 1/m (0: unknown).
    K, R, t : the camera (``x = K (R X + t)``).  normal : (3,), offset : float, the wall ``n·X = offset``.
    com_target : (3,) m W, where the physics re-fit draws the body's centre of mass (None: nowhere).
    momentum_rate : (6,) the centroidal momentum rate (N, then N m about the centre of mass, W) the
    contact forces of the physics re-fit give this frame, which its motion must have (None: free).
    contact_forces : (4, 3) N W, the physics re-fit's force on each limb (RF, LF, RH, LH), with which
    the frame's motion is asked for small joint torques and/or a balanced root (``_torques.py``; None:
    neither); torque_scale (nv,): what each generalised force's row is multiplied by, 0: left out
    (``_refine.torque_scale``). force_model: the limbs' forces are unknowns of the fit, costed so
    (``_torques.ForceModel``), from ``contact_forces``; None: held at ``contact_forces``.
    """

    px: np.ndarray
    weight: np.ndarray
    pins: np.ndarray
    depth: np.ndarray
    depth_weight: np.ndarray
    K: np.ndarray
    R: np.ndarray
    t: np.ndarray
    normal: np.ndarray
    offset: float
    com_target: np.ndarray | None = None
    momentum_rate: np.ndarray | None = None
    contact_forces: np.ndarray | None = None
    torque_scale: np.ndarray | None = None
    force_model: ForceModel | None = None


def _soft_l1(r2: np.ndarray, scale: float) -> np.ndarray:
    """sqrt(rho(s) / s) for squared norms ``r2``: the factor that turns a residual's square into soft-L1."""
    s = r2 / scale**2
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.sqrt(2.0 * (np.sqrt(1.0 + s) - 1.0) / s)
    return np.where(s > 1e-12, f, 1.0)


def point_jacobians(fm: FitModel, data: pin.Data, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Positions (P, 3) of the fit's points in W and their translational Jacobians (P, 3, nv).

    One ``computeJointJacobians`` pass: a point ``p`` on a joint moves with ``J_lin + J_ang × p``
    (world-frame joint Jacobians), over the joint's ancestors' coordinates only.
    """
    pin.computeJointJacobians(fm.model, data, q)
    pin.updateFramePlacements(fm.model, data)
    P = np.array([data.oMf[f].translation for f in fm.point_frames])
    (wx, wy, wz), px, py, pz = data.J[3:], P[:, 0:1], P[:, 1:2], P[:, 2:3]
    # J_ang × p written out (np.cross's own products, without its axis shuffling: the fit's hot loop)
    cross = np.stack([wy * pz - wz * py, wz * px - wx * pz, wx * py - wy * px], axis=1)  # (P, 3, nv)
    return P, (data.J[:3][None] + cross) * fm.point_dofs[:, None, :]


def frame_terms(fm: FitModel, data: pin.Data, q: np.ndarray, ev: FrameEvidence) -> tuple[np.ndarray, np.ndarray]:
    """Residuals (R,) and their Jacobian (R, nv) w.r.t. a tangent step at ``q`` (rows: module docstring)."""
    cfg, model, m = fm.config, fm.model, fm.n_landmarks
    P_all, J_all = point_jacobians(fm, data, q)
    P, JP = P_all[:m], J_all[:m]
    rows, jac = [], []

    # reprojection (px and weights of unseen landmarks are 0, see frame_evidence)
    xc = P @ ev.R.T + ev.t
    J_cam = np.matmul(ev.R, JP)  # (M, 3, nv): the points' Jacobians in camera axes
    z = np.maximum(xc[:, 2], 1e-3)
    f = np.array([ev.K[0, 0], ev.K[1, 1]])
    uv = f * xc[:, :2] / z[:, None] + ev.K[:2, 2]
    err = (uv - ev.px) * ev.weight[:, None]
    robust = _soft_l1((err**2).sum(1), cfg.robust_scale)
    scale = ev.weight * robust
    J_uv = (f / z[:, None])[:, :, None] * (J_cam[:, :2] - (xc[:, :2] / z[:, None])[:, :, None] * J_cam[:, 2:3])
    rows.append((err * robust[:, None]).ravel())
    jac.append((scale[:, None, None] * J_uv).reshape(2 * m, -1))

    # pins: the limbs in contact on their holds
    pinned = np.isfinite(ev.pins).all(1)
    pc, Jc = P_all[m : m + 4], J_all[m : m + 4]
    err_pin = np.where(pinned[:, None], pc - np.nan_to_num(ev.pins), 0.0) / cfg.pin_sigma_m
    robust_pin = _soft_l1((err_pin**2).sum(1), cfg.robust_scale)  # a limb put on the wrong hold lets go
    rows.append((err_pin * robust_pin[:, None]).ravel())
    jac.append((Jc * (pinned * robust_pin)[:, None, None]).reshape(12, -1) / cfg.pin_sigma_m)

    # depth differences along segments, from the pose model's 3D landmarks
    a, b = fm.depth_pairs[:, 0], fm.depth_pairs[:, 1]
    dz = xc[b, 2] - xc[a, 2]
    err_z = (dz - ev.depth) * ev.depth_weight
    robust_z = _soft_l1(err_z**2, cfg.robust_scale)
    Jz = J_cam[:, 2]
    rows.append(err_z * robust_z)
    jac.append((Jz[b] - Jz[a]) * (ev.depth_weight * robust_z)[:, None])

    # clearance from the wall
    depth = P @ ev.normal - ev.offset
    behind = depth < fm.clearance
    rows.append(np.where(behind, fm.clearance - depth, 0.0) / cfg.clearance_sigma_m)
    jac.append(-(ev.normal @ JP) * behind[:, None] / cfg.clearance_sigma_m)

    # pelvis depth prior
    mu, sigma = cfg.wall_distance_m
    p_pelvis, J_pelvis = P_all[m + 4], J_all[m + 4]
    rows.append(np.array([(p_pelvis @ ev.normal - ev.offset - mu) / sigma]))
    jac.append((ev.normal @ J_pelvis)[None, :] / sigma)

    # posture prior
    rows.append(pin.difference(model, fm.q_default, q)[6:] / cfg.posture_sigma_rad)
    jac.append(pin.dDifference(model, fm.q_default, q, pin.ARG1)[6:] / cfg.posture_sigma_rad)

    # hinge ranges
    angle = q[fm.hinge_q]
    lo, hi = fm.hinge_lo, fm.hinge_hi
    over, under = angle > hi, angle < lo
    rows.append(np.where(over, angle - hi, np.where(under, lo - angle, 0.0)) / cfg.hinge_sigma_rad)
    J_h = np.zeros((len(_HINGES), model.nv))
    J_h[np.arange(len(_HINGES)), fm.hinge_v] = np.where(over, 1.0, np.where(under, -1.0, 0.0)) / cfg.hinge_sigma_rad
    jac.append(J_h)

    # limit cones: the limb's long axis l = R l0 (R the ball joint's rotation) at least the half angle
    # from the cone axis a; a tangent step w turns l by R (w x l0), so d angle = (a . R [l0]x w) / sin
    r_cone, J_cone = np.zeros(len(fm.cone_half_angle)), np.zeros((len(fm.cone_half_angle), model.nv))
    for c, (iq, iv) in enumerate(zip(fm.cone_q, fm.cone_v, strict=True)):
        R = pin.Quaternion(q[iq]).toRotationMatrix()
        limb = R @ _LIMB_AXIS
        cos = float(np.clip(limb @ fm.cone_axis[c], -1.0, 1.0))
        angle = np.arccos(cos)
        if angle < fm.cone_half_angle[c]:
            r_cone[c] = (fm.cone_half_angle[c] - angle) / cfg.hinge_sigma_rad
            d_angle = fm.cone_axis[c] @ R @ pin.skew(_LIMB_AXIS) / max(np.sqrt(1.0 - cos**2), 1e-6)
            J_cone[c, iv] = -d_angle / cfg.hinge_sigma_rad
    rows.append(r_cone)
    jac.append(J_cone)

    if ev.com_target is not None:  # the physics re-fit: the centre of mass the contacts can carry
        c = pin.centerOfMass(model, data, q)
        rows.append((c - ev.com_target) / cfg.physics_target_sigma_m)
        jac.append(pin.jacobianCenterOfMass(model, data, q) / cfg.physics_target_sigma_m)
    return np.concatenate(rows), np.vstack(jac)
