"""What the overlay video draws, per video frame, from the upstream artefacts."""

from __future__ import annotations

import cv2
import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel, body_data, contact_points
from pipeline.report._build import Motion
from pipeline.report._moves import ObservedSets
from pipeline.report._overlay import ClipLayers, ReplayLayer
from pipeline.wall import WallModel, apply_homography, world_to_plane
from pipeline.wall._camera import pinhole

__all__ = ["body_bones", "clip_layers", "fitted_body_px", "move_labels", "replay_layer", "wall_image"]

WALL_PX_PER_M = 150.0

FORCE_M_PER_N = 0.4 / 500.0  # arrow length on the wall: 0.4 m for 500 N


def _to_pixels(wall: WallModel, k: int, xyz: np.ndarray) -> np.ndarray:
    if not wall.mapped[k]:
        return np.full((len(xyz), 2), np.nan)
    uv = world_to_plane(np.nan_to_num(xyz, nan=0.0), wall.tilt_deg)
    px = apply_homography(np.linalg.inv(wall.wall_H_image[k]), uv)
    px[~np.isfinite(xyz).all(axis=1)] = np.nan
    return px


def move_labels(t_video: np.ndarray, observed: ObservedSets) -> tuple[str, ...]:
    """ "set k" while set k is held, "move k→k+1" between, "" before and after."""
    labels = []
    for t in t_video:
        k = int(np.searchsorted(observed.t_start, t, side="right")) - 1
        if k < 0 or (k == len(observed.names) - 1 and t > observed.t_end[-1]):
            labels.append("")
        elif t <= observed.t_end[k]:
            labels.append(f"set {observed.names[k]}")
        else:
            labels.append(f"move {observed.names[k]}→{observed.names[k + 1]}")
    return tuple(labels)


def clip_layers(
    t_video: np.ndarray,
    landmarks: np.ndarray,
    limbs_px: np.ndarray,
    limb_xyz: np.ndarray,
    wall: WallModel,
    holds: np.ndarray,
    observed: ObservedSets,
    motion: Motion,
) -> ClipLayers:
    """Skeleton, holds, force arrows (observed dynamics, nearest frame) and labels per video frame."""
    n = len(t_video)
    nearest = np.clip(np.searchsorted(motion.t, t_video), 0, len(motion.t) - 1)
    active = (t_video >= motion.t[0]) & (t_video <= motion.t[-1])
    holds_px = np.stack([_to_pixels(wall, k, holds) for k in range(n)])
    tips = np.full((n, 4, 2), np.nan)
    for k in np.flatnonzero(active):
        f = motion.forces[nearest[k]]
        strong = np.linalg.norm(f, axis=1) > 20.0
        tip = np.where(strong[:, None], limb_xyz[k] + f * FORCE_M_PER_N, np.nan)
        tips[k] = _to_pixels(wall, k, tip)
    return ClipLayers(landmarks, holds_px, limbs_px[:, :, :2], tips, move_labels(t_video, observed))


def body_bones(body: BodyModel) -> tuple[tuple[int, int], ...]:
    """Parent-child pairs of the body's joints (indices into joints 1..njoints-1)."""
    return tuple((int(body.model.parents[j]) - 1, j - 1) for j in range(2, body.model.njoints))


def fitted_body_px(body: BodyModel, q: np.ndarray, fitted: np.ndarray, K: np.ndarray, R: np.ndarray,
                   t: np.ndarray) -> np.ndarray:  # fmt: skip
    """The fitted body's joints (N, J, 2) px in each frame's camera (``bodyfit.npz``); NaN where not fitted."""
    data = body_data(body)
    out = np.full((len(q), body.model.njoints - 1, 2), np.nan)
    for k in np.flatnonzero(fitted & np.isfinite(R).all(axis=(1, 2))):
        pin.forwardKinematics(body.model, data, q[k])
        out[k] = pinhole(K[k], R[k], t[k], np.array([data.oMi[j].translation for j in range(1, body.model.njoints)]))
    return out


def replay_layer(body: BodyModel, motion: Motion, holds: np.ndarray, t_offset: float) -> ReplayLayer:
    """The optimal motion as a stick figure on the wall plane, starting at video time ``t_offset``."""
    data = body_data(body)
    joints = []
    for q in motion.q:
        pin.forwardKinematics(body.model, data, q)
        joints.append([data.oMi[j].translation.copy() for j in range(1, body.model.njoints)])
    return ReplayLayer(motion.t, np.array(joints), contact_points(body, data, motion.q), body_bones(body), holds,
                       t_offset)  # fmt: skip


def wall_image(
    frame: np.ndarray, wall: WallModel, k: int, holds: np.ndarray, margin_m: float = 0.6
) -> tuple[np.ndarray, tuple[float, float, float, float]] | None:
    """Frame ``k`` rectified onto the wall around the holds: (RGB image, extent (x0, x1, y0, y1) m).

    The image is in wall-plane coordinates (u, v); its vertical extent is scaled by cos(tilt) so it
    lines up with the holds' wall-frame (x, y). None when the frame is unmapped, or the wall is not one
    plane (SfM: no wall-plane homography to rectify with).
    """
    if not wall.mapped[k] or wall.type == "sfm":
        return None
    uv = world_to_plane(holds, wall.tilt_deg)
    (u0, v0), (u1, v1) = uv.min(axis=0) - margin_m, uv.max(axis=0) + margin_m
    us = np.arange(u0, u1, 1.0 / WALL_PX_PER_M)
    vs = np.arange(v1, v0, -1.0 / WALL_PX_PER_M)  # top row = highest v
    grid_u, grid_v = np.meshgrid(us, vs)
    plane = np.stack([grid_u, grid_v, np.ones_like(grid_u)], axis=-1) @ np.linalg.inv(wall.wall_H_image[k]).T
    map_x, map_y = (plane[..., :2] / plane[..., 2:]).astype(np.float32).transpose(2, 0, 1)
    rect = cv2.remap(frame, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=(255, 255, 255))
    c = float(np.cos(np.radians(wall.tilt_deg)))
    return cv2.cvtColor(rect, cv2.COLOR_BGR2RGB), (float(u0), float(u1), float(v0) * c, float(v1) * c)
