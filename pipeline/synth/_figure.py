"""The climber as shaded primitives placed by the body model's forward kinematics, and its landmarks.

Sizes are for a 1.75 m climber and scale with height. Every body frame has x = climber's right,
y = along the segment (up in the neutral pose), z = backwards (towards the camera), so the camera
sees the climber's back: hair, shirt, chalk bag.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel, forward_kinematics
from pipeline.synth._raycast import Primitive
from pipeline.synth._scene import Appearance

__all__ = ["BODY_GROUP", "LANDMARKS_EXTRA", "Figure", "figure_primitives", "landmark_names", "landmarks", "make_figure"]

#: Truth landmark names: the 18 joint origins, then head top and heels (rendering landmarks).
LANDMARKS_EXTRA = ("head_top", "r_heel", "l_heel")

# (body frame, centre (body frame, m), radii (m), colour key) for ellipsoids
_ELLIPSOIDS = (
    ("lower_trunk", (0.0, 0.03, 0.0), (0.165, 0.10, 0.105), "pants"),
    ("mid_trunk", (0.0, 0.10, 0.0), (0.15, 0.155, 0.10), "shirt"),
    ("upper_trunk", (0.0, 0.06, 0.0), (0.17, 0.16, 0.11), "shirt"),
    ("head", (0.0, 0.17, -0.015), (0.078, 0.112, 0.095), "skin"),
    ("head", (0.0, 0.185, 0.006), (0.083, 0.104, 0.094), "hair"),
    ("r_hand", (0.0, -0.06, 0.0), (0.042, 0.068, 0.021), "skin"),
    ("l_hand", (0.0, -0.06, 0.0), (0.042, 0.068, 0.021), "skin"),
    ("r_foot", (0.0, -0.035, -0.07), (0.048, 0.045, 0.135), "shoes"),
    ("l_foot", (0.0, -0.035, -0.07), (0.048, 0.045, 0.135), "shoes"),
    ("r_foot", (0.0, -0.058, -0.07), (0.051, 0.016, 0.139), "shoe_rand"),
    ("l_foot", (0.0, -0.058, -0.07), (0.051, 0.016, 0.139), "shoe_rand"),
)
# (from joint, to joint, fraction of the way, radius m, colour key) for capsules
_CAPSULES = (
    ("r_sc", "r_shoulder", 1.0, 0.055, "shirt"), ("l_sc", "l_shoulder", 1.0, 0.055, "shirt"),
    ("r_shoulder", "r_elbow", 1.0, 0.045, "skin"), ("l_shoulder", "l_elbow", 1.0, 0.045, "skin"),
    ("r_shoulder", "r_elbow", 0.45, 0.054, "shirt"), ("l_shoulder", "l_elbow", 0.45, 0.054, "shirt"),
    ("r_elbow", "r_wrist", 1.0, 0.037, "skin"), ("l_elbow", "l_wrist", 1.0, 0.037, "skin"),
    ("r_hip", "r_knee", 1.0, 0.07, "pants"), ("l_hip", "l_knee", 1.0, 0.07, "pants"),
    ("r_knee", "r_ankle", 1.0, 0.05, "pants"), ("l_knee", "l_ankle", 1.0, 0.05, "pants"),
)  # fmt: skip
_NECK = (0.0, 0.09, -0.01), 0.048
_CHALK_BAG = ("lower_trunk", (0.0, 0.02, 0.13), (0.055, 0.07, 0.05))
_REF_HEIGHT_M = 1.75
#: Group ids of the figure's primitives in the render's id buffer start here.
BODY_GROUP = 1


@dataclass(frozen=True)
class Figure:
    """Body model + appearance + derived local landmarks (head top, heels in their body frames)."""

    body: BodyModel
    appearance: Appearance
    scale: float
    head_top_local: np.ndarray
    heel_local: np.ndarray


def make_figure(body: BodyModel, appearance: Appearance) -> Figure:
    """Measure the local landmarks on the neutral pose: sole-to-vertex = the climber's height."""
    data = body.model.createData()
    forward_kinematics(body, data, pin.neutral(body.model))
    sole_y = data.oMf[body.contact_frame_ids[0]].translation[1]
    neck_y = data.oMi[body.model.getJointId("neck")].translation[1]
    toe = body.model.frames[body.contact_frame_ids[0]].placement.translation
    head_top = np.array([0.0, body.climber.height_m + sole_y - neck_y, 0.0])
    heel = np.array([0.0, toe[1], -0.33 * toe[2]])
    return Figure(body, appearance, body.climber.height_m / _REF_HEIGHT_M, head_top, heel)


def landmark_names(body: BodyModel) -> tuple[str, ...]:
    """Names of the rows of :func:`landmarks`: joint origins (pinocchio order), head_top, heels."""
    return (*body.joint_names, *LANDMARKS_EXTRA)


def landmarks(fig: Figure, data: pin.Data) -> np.ndarray:
    """Landmark positions (L, 3) in W of the configuration already in ``data`` (after FK)."""
    model = fig.body.model
    joints = [data.oMi[model.getJointId(n)].translation for n in fig.body.joint_names]
    head = data.oMf[model.getFrameId("head")].act(fig.head_top_local)
    heels = [data.oMf[model.getFrameId(f"{s}_foot")].act(fig.heel_local) for s in "rl"]
    return np.array([*joints, head, *heels])


def _bgr(rgb: tuple[int, int, int]) -> np.ndarray:
    return np.array(rgb[::-1], dtype=np.float32)


def figure_primitives(fig: Figure, data: pin.Data) -> list[Primitive]:
    """The climber's primitives (W) for the configuration already in ``data`` (after FK)."""
    model, s, look = fig.body.model, fig.scale, fig.appearance
    colours = {k: _bgr(getattr(look, k)) for k in ("skin", "hair", "shirt", "pants", "shoes", "shoe_rand")}
    prims, group = [], BODY_GROUP
    for frame, centre, radii, key in _ELLIPSOIDS:
        prims.append(_ellipsoid(data.oMf[model.getFrameId(frame)], centre, radii, s, colours[key], group))
        group += 1
    for a, b, frac, radius, key in _CAPSULES:
        pa = data.oMi[model.getJointId(a)].translation
        pb = data.oMi[model.getJointId(b)].translation
        prims.append(Primitive("capsule", pa.copy(), np.array([radius * s] * 3), colours[key], group,
                               b=pa + frac * (pb - pa)))  # fmt: skip
        group += 1
    head = data.oMf[model.getFrameId("head")]
    neck = data.oMi[model.getJointId("neck")].translation
    prims.append(Primitive("capsule", neck.copy(), np.array([_NECK[1] * s] * 3), colours["skin"], group,
                           b=head.act(np.array(_NECK[0]) * s)))  # fmt: skip
    if look.chalk_bag:
        frame, centre, radii = _CHALK_BAG
        prims.append(_ellipsoid(data.oMf[model.getFrameId(frame)], centre, radii, s, _bgr(look.chalk_bag_colour),
                                group + 1))  # fmt: skip
    return prims


def _ellipsoid(M: pin.SE3, centre, radii, s: float, colour: np.ndarray, group: int) -> Primitive:
    return Primitive("ellipsoid", M.act(np.asarray(centre) * s), np.asarray(radii) * s, colour, group,
                     axes=M.rotation.copy())  # fmt: skip
