"""The 33 BlazePose landmarks and the limb end points derived from them (limb order RF, LF, RH, LH).

Left/right are the person's own sides, as BlazePose labels them.

End points (the point of the limb that touches a hold):

- foot: the mean of heel and foot tip ("foot index") -- the middle of the sole, where a foot
  stands on a hold whether it is edging with the toe or heel-hooking;
- hand: the mean of the index and pinky points (BlazePose places them at the fingers, beyond
  the knuckles) -- the middle of the fingers that wrap a hold; the wrist is further from the
  hold and the thumb often points away from it.

An end point's confidence is the lower of its two landmarks' confidences (an end point is only
as reliable as its least visible landmark).

Contact points (:func:`contact_points`, what the ``contacts`` stage maps onto the wall) are the
point of the limb that presses on the hold, extrapolated from the limb's last joint (ankle,
wrist) through its end point by a *reach* factor: ``joint + reach (end point - joint)``. A reach
of 1 is the end point itself. The sole is below the malleolus by the ankle height (3.9 % of
stature, 6.8 cm for a 1.75 m climber, ``pipeline.body`` ``ANKLE_HEIGHT``), while BlazePose's heel
and foot-index points lie about half-way between ankle and sole (measured on the synthetic
fixture clips, `fixtures/scenes`; on the MoonBoard hand labels reach 2 moved foot agreement
RF 0.83 -> 0.80, LF 0.56 -> 0.60) in a view
of the climber's back (the toe, pointing into the wall, is hidden behind the heel): a reach of
about 2 puts the foot's point on the sole. Hands need none: the fingers wrapping a hold are where
BlazePose's index and pinky points are.

Joint points (:func:`joint_points`, what the ``contacts`` stage times a limb's moves by) are the
limb's last joint: ankle, wrist. They move rigidly with the foot or hand from hold to hold, and
BlazePose places them better than the small, often hidden fingers, heel and toe: on the synthetic
clips the hand and foot points lead the true contact point by up to 0.5 frame along a move and jump
by up to 23 cm for a frame or two. (Knee and elbow are no substitute: they move while the limb
holds on, as the body shifts its weight.)
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "LANDMARK_NAMES", "LIMB_JOINTS", "LIMB_LANDMARKS", "LIMB_NAMES", "contact_points", "joint_points",
    "limb_points",
]  # fmt: skip

LANDMARK_NAMES = (
    "nose", "left_eye_inner", "left_eye", "left_eye_outer", "right_eye_inner", "right_eye",
    "right_eye_outer", "left_ear", "right_ear", "mouth_left", "mouth_right", "left_shoulder",
    "right_shoulder", "left_elbow", "right_elbow", "left_wrist", "right_wrist", "left_pinky",
    "right_pinky", "left_index", "right_index", "left_thumb", "right_thumb", "left_hip", "right_hip",
    "left_knee", "right_knee", "left_ankle", "right_ankle", "left_heel", "right_heel",
    "left_foot_index", "right_foot_index",
)  # fmt: skip
LIMB_NAMES = ("RF", "LF", "RH", "LH")
# The two landmarks averaged for each limb, in LIMB_NAMES order.
LIMB_LANDMARKS = ((30, 32), (29, 31), (20, 18), (19, 17))
# The limb's last joint (right ankle, left ankle, right wrist, left wrist), in LIMB_NAMES order.
LIMB_JOINTS = (28, 27, 16, 15)


def _checked(landmarks: np.ndarray) -> np.ndarray:
    landmarks = np.asarray(landmarks, float)
    if landmarks.shape[-2:] != (33, 3):
        raise ValueError(f"landmarks must have shape (..., 33, 3), got {landmarks.shape}")
    return landmarks


def limb_points(landmarks: np.ndarray) -> np.ndarray:
    """Limb end points (..., 4, 3) [x_px, y_px, conf] from landmarks (..., 33, 3) [x_px, y_px, conf].

    NaN positions (frames without a person) stay NaN.
    """
    landmarks = _checked(landmarks)
    pairs = np.array(LIMB_LANDMARKS)
    a, b = landmarks[..., pairs[:, 0], :], landmarks[..., pairs[:, 1], :]
    xy = (a[..., :2] + b[..., :2]) / 2.0
    conf = np.minimum(a[..., 2], b[..., 2])
    return np.concatenate([xy, conf[..., None]], axis=-1)


def joint_points(landmarks: np.ndarray) -> np.ndarray:
    """Joint points (..., 4, 3) [x_px, y_px, conf]: each limb's last joint (ankles, wrists; :data:`LIMB_JOINTS`).

    NaN positions stay NaN.

    Raises
    ------
    ValueError
        If ``landmarks`` is not (..., 33, 3).
    """
    return _checked(landmarks)[..., list(LIMB_JOINTS), :]


def contact_points(landmarks: np.ndarray, *, foot_reach: float = 1.0, hand_reach: float = 1.0) -> np.ndarray:
    """Contact points (..., 4, 3) [x_px, y_px, conf] from landmarks (..., 33, 3) [x_px, y_px, conf].

    Each limb's point is ``joint + reach * (end point - joint)`` (module docstring): the ankle
    (wrist) and :func:`limb_points`' end point, ``foot_reach`` for the feet, ``hand_reach`` for
    the hands; reach 1 gives :func:`limb_points`. With a reach other than 1 the confidence also
    takes the joint's (the lowest of the three landmarks).

    Raises
    ------
    ValueError
        If ``landmarks`` is not (..., 33, 3) or a reach is not positive.
    """
    if not (foot_reach > 0 and hand_reach > 0):
        raise ValueError(f"foot_reach and hand_reach must be > 0, got {foot_reach}, {hand_reach}")
    ends = limb_points(landmarks)
    joints = joint_points(landmarks)
    reach = np.array([foot_reach, foot_reach, hand_reach, hand_reach])
    xy = joints[..., :2] + reach[:, None] * (ends[..., :2] - joints[..., :2])
    conf = np.where(reach == 1.0, ends[..., 2], np.minimum(ends[..., 2], joints[..., 2]))
    return np.concatenate([xy, conf[..., None]], axis=-1)
