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
"""

from __future__ import annotations

import numpy as np

__all__ = ["LANDMARK_NAMES", "LIMB_LANDMARKS", "LIMB_NAMES", "limb_points"]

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


def limb_points(landmarks: np.ndarray) -> np.ndarray:
    """Limb end points (..., 4, 3) [x_px, y_px, conf] from landmarks (..., 33, 3) [x_px, y_px, conf].

    NaN positions (frames without a person) stay NaN.
    """
    landmarks = np.asarray(landmarks, float)
    if landmarks.shape[-2:] != (33, 3):
        raise ValueError(f"landmarks must have shape (..., 33, 3), got {landmarks.shape}")
    pairs = np.array(LIMB_LANDMARKS)
    a, b = landmarks[..., pairs[:, 0], :], landmarks[..., pairs[:, 1], :]
    xy = (a[..., :2] + b[..., :2]) / 2.0
    conf = np.minimum(a[..., 2], b[..., 2])
    return np.concatenate([xy, conf[..., None]], axis=-1)
