"""What each frame gives the fit: landmark pixels and weights, the pinned limbs, the camera, the wall."""

from __future__ import annotations

import numpy as np

from pipeline.bodyfit._config import BodyFitConfig
from pipeline.bodyfit._terms import FitModel, FrameEvidence
from pipeline.wall._camera import WallCameras

__all__ = ["frame_evidence", "torso_length_px", "torso_scale"]

_SHOULDERS, _HIPS = (11, 12), (23, 24)


def torso_length_px(landmarks: np.ndarray, min_visibility: float) -> float:
    """Median image distance (px) between mid-shoulders and mid-hips over frames that see all four.

    ``landmarks`` (N, 33, 3) [x, y, visibility]; NaN when no frame sees them.
    """
    idx = list(_SHOULDERS + _HIPS)
    seen = (landmarks[:, idx, 2] >= min_visibility).all(1)
    if not seen.any():
        return float("nan")
    lm = landmarks[seen]
    d = np.linalg.norm(lm[:, _SHOULDERS, :2].mean(1) - lm[:, _HIPS, :2].mean(1), axis=1)
    return float(np.median(d))


def torso_scale(landmarks: np.ndarray, min_visibility: float) -> float:
    """The clip's torso length (px) the fit's pixel sigmas and reprojection shares are relative to:
    :func:`torso_length_px`, else the median shoulder-hip distance over every frame, else 1 (nothing
    is seen anywhere, so every weight is 0 whatever the scale)."""
    torso = torso_length_px(landmarks, min_visibility)
    if np.isfinite(torso) and torso > 0:
        return torso
    d = np.linalg.norm(np.diff(landmarks[:, [11, 23], :2], axis=1)[:, 0], axis=1)
    torso = float(np.nanmedian(d)) if np.isfinite(d).any() else 0.0
    return torso if torso > 0 else 1.0


def frame_evidence(fm: FitModel, landmarks: np.ndarray, world: np.ndarray | None, cameras: WallCameras,
                   pins: np.ndarray, normal: np.ndarray, offset: float, config: BodyFitConfig
                   ) -> tuple[list[FrameEvidence], np.ndarray]:  # fmt: skip
    """Per-frame evidence and the number of landmarks each frame sees (N,).

    ``landmarks`` (N, 33, 3) BlazePose [x px, y px, visibility]; ``pins`` (N, 4, 3) the hold of each
    limb in contact, NaN when free; ``world`` (N, 33, 3) the pose model's 3D landmarks (m, z away
    from the camera) or None. A landmark's weight is ``sqrt(visibility) / (sigma · torso)``; the
    face landmarks count half (the face is mostly hidden from a camera behind the climber). A
    segment's depth weight is ``sqrt(min visibility of its ends) / depth_sigma_m``.
    """
    torso = torso_scale(landmarks, config.min_visibility)
    lm = landmarks[:, fm.landmark_index]
    vis = np.nan_to_num(lm[..., 2])
    seen = (vis >= config.min_visibility) & np.isfinite(lm[..., :2]).all(-1)
    weight = np.where(seen, np.sqrt(vis) / (config.landmark_sigma * torso), 0.0)
    weight[:, fm.landmark_index <= 10] *= 0.5
    pairs = fm.landmark_index[fm.depth_pairs]  # (D, 2) BlazePose indices
    depth = np.full((len(landmarks), len(pairs)), np.nan)
    depth_weight = np.zeros_like(depth)
    if world is not None:
        depth = world[:, pairs[:, 1], 2] - world[:, pairs[:, 0], 2]
        both = np.minimum(vis[:, fm.depth_pairs[:, 0]], vis[:, fm.depth_pairs[:, 1]])
        ok = np.isfinite(depth) & (both >= config.min_visibility)
        depth_weight = np.where(ok, np.sqrt(both) / config.depth_sigma_m, 0.0)
    valid = np.flatnonzero(cameras.valid)
    if not len(valid):
        raise ValueError("no frame has a camera")
    weight[~cameras.valid] = 0.0  # an unmapped frame borrows its neighbour's camera but shows nothing
    depth_weight[~cameras.valid] = 0.0
    seen[~cameras.valid] = False
    px = np.where(weight[..., None] > 0, np.nan_to_num(lm[..., :2]), 0.0)  # unseen: 0 px at weight 0
    depth = np.where(depth_weight > 0, np.nan_to_num(depth), 0.0)
    out = []
    for k in range(len(landmarks)):
        c = valid[np.argmin(np.abs(valid - k))]
        out.append(FrameEvidence(px[k], weight[k], pins[k], depth[k], depth_weight[k], cameras.K[c],
                                 cameras.camera_R_world[c], cameras.camera_t_world[c], normal, offset))  # fmt: skip
    return out, seen.sum(1)
