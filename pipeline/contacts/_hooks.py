"""Heel hooks: a foot on a hold at or above the climber's hips pulls on it (issue 17).

A foot standing on a hold pushes up and out; a heel hooked over a hold at hip height or higher
pulls the body towards it (``pipeline.dynamics.hook_normal``). A foot contact is a hook when its
hold is at or above the climber's mid-hip, the median over the contact's frames of the hips seen
by the pose model (visibility >= ``HIP_VISIBILITY``) mapped onto the wall like the limbs, in W's
vertical (y). Toe hooks and hooks below the hips are not told apart from standing feet.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np

from pipeline.contacts._intervals import Interval

__all__ = ["HIP_VISIBILITY", "contact_kinds", "hips_px"]

#: The hips count where the pose model sees both at this visibility or more.
HIP_VISIBILITY = 0.5


def hips_px(landmarks: np.ndarray) -> np.ndarray:
    """(N, 1, 2) pixels of the mid-hip (BlazePose 23, 24), NaN where either hip is unseen."""
    lm = np.asarray(landmarks, float)
    mid = lm[:, [23, 24], :2].mean(axis=1)
    seen = (np.nan_to_num(lm[:, [23, 24], 2]) >= HIP_VISIBILITY).all(axis=1)
    return np.where(seen[:, None], mid, np.nan)[:, None, :]


def contact_kinds(
    intervals: Sequence[Interval], hold_of: np.ndarray, holds: np.ndarray, hips_y: np.ndarray
) -> list[str]:
    """Per contact: ``hand``, ``foot`` or ``hook`` (a foot whose hold is at or above the median
    mid-hip height ``hips_y`` (N,) m over the contact's frames; NaN hips: a foot)."""
    kinds = []
    for iv, h in zip(intervals, hold_of, strict=True):
        if iv.limb >= 2:
            kinds.append("hand")
            continue
        with warnings.catch_warnings():  # no hip seen during the contact: a foot
            warnings.simplefilter("ignore", RuntimeWarning)
            hip = float(np.nanmedian(hips_y[iv.first : iv.last + 1]))
        kinds.append("hook" if np.isfinite(hip) and float(holds[h][1]) >= hip else "foot")
    return kinds
