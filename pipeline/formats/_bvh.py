"""BVH export of a body-model motion (for Blender, MotionBuilder and friends).

BVH needs Euler angles: they are produced here, at the export boundary only, from the model's
quaternions. Channel order ``Zrotation Xrotation Yrotation`` (R = Rz Rx Ry, intrinsic), offsets
and root position in centimetres, the hierarchy and offsets of the pinocchio model (its joint
placements have identity rotations, so a joint's local rotation is its motion).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
from scipy.spatial.transform import Rotation

from pipeline.body import BodyModel, body_data

__all__ = ["BVH_SCALE", "write_bvh"]

BVH_SCALE = 100.0  # metres -> centimetres
_ROT = "Zrotation Xrotation Yrotation"


def write_bvh(path: Path, body: BodyModel, t: np.ndarray, q: np.ndarray) -> None:
    """Write the motion ``q`` (N, nq) sampled at ``t`` (N,) s (regular) as a BVH file."""
    if q.ndim != 2 or q.shape[1] != body.nq or t.shape != (q.shape[0],):
        raise ValueError(f"expected t (N,) and q (N, {body.nq}), got {t.shape} and {q.shape}")
    frame_time = float(np.median(np.diff(t))) if t.size > 1 else 1.0 / 30.0
    lines = ["HIERARCHY", *_hierarchy(body, 1, 0), "MOTION", f"Frames: {q.shape[0]}", f"Frame Time: {frame_time:.6f}"]
    lines += [" ".join(f"{v:.6f}" for v in frame) for frame in _channels(body, q).tolist()]
    Path(path).write_text("\n".join(lines) + "\n")


def _children(model: pin.Model, joint: int) -> list[int]:
    return [j for j in range(1, model.njoints) if model.parents[j] == joint]


def _hierarchy(body: BodyModel, joint: int, depth: int) -> list[str]:
    model, pad = body.model, "  " * depth
    offset = model.jointPlacements[joint].translation * BVH_SCALE if joint > 1 else np.zeros(3)
    head = "ROOT" if joint == 1 else "JOINT"
    channels = f"6 Xposition Yposition Zposition {_ROT}" if joint == 1 else f"3 {_ROT}"
    out = [f"{pad}{head} {model.names[joint]}", f"{pad}{{"]
    out += [f"{pad}  OFFSET {_vec(offset)}", f"{pad}  CHANNELS {channels}"]
    kids = _children(model, joint)
    for child in kids:
        out += _hierarchy(body, child, depth + 1)
    if not kids:
        out += [f"{pad}  End Site", f"{pad}  {{", f"{pad}    OFFSET {_vec(_end_offset(body, joint))}", f"{pad}  }}"]
    return [*out, f"{pad}}}"]


def _end_offset(body: BodyModel, joint: int) -> np.ndarray:
    # The contact point (hands, feet) or the body's CoM doubled (head) marks the segment's end.
    for fid in body.contact_frame_ids:
        frame = body.model.frames[fid]
        if frame.parentJoint == joint:
            return frame.placement.translation * BVH_SCALE
    return 2.0 * body.model.inertias[joint].lever * BVH_SCALE


def _channels(body: BodyModel, q: np.ndarray) -> np.ndarray:
    """(N, 3 + 3 J) channel values of each frame: the root position (cm), then each joint's ZXY
    Euler angles (degrees) in depth-first order; the angles of all frames in one batched call
    (the same numbers as frame by frame, at a fraction of the cost)."""
    data, joints = body_data(body), _depth_first(body.model, 1)
    root = np.empty((len(q), 3))
    rotations = np.empty((len(q), len(joints), 3, 3))
    for k, qk in enumerate(q):
        pin.forwardKinematics(body.model, data, qk)
        root[k] = data.oMi[1].translation * BVH_SCALE
        for i, joint in enumerate(joints):
            rotations[k, i] = data.liMi[joint].rotation if joint > 1 else data.oMi[1].rotation
    angles = _euler_zxy(rotations.reshape(-1, 3, 3)).reshape(len(q), 3 * len(joints))
    return np.hstack([root, angles])


def _depth_first(model: pin.Model, joint: int) -> list[int]:
    order = [joint]
    for child in _children(model, joint):
        order += _depth_first(model, child)
    return order


def _euler_zxy(rotations: np.ndarray) -> np.ndarray:
    """(M, 3) ZXY Euler angles (degrees) of (M, 3, 3) rotation matrices."""
    return Rotation.from_matrix(rotations).as_euler("ZXY", degrees=True)


def _vec(v: np.ndarray) -> str:
    return " ".join(f"{x:.6f}" for x in v)
