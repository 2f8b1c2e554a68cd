"""Climber gating: is there a climber in the clip at all?

BlazePose finds "people" in an empty wall's holds and shadows now and then (the empty-wall crop
of ``cypher.mp4``: see the stage README), but seldom in a run of frames with limbs it is sure of.
A frame shows the climber when the pose model found a person and sees at least one of its hands
or feet (visibility >= ``SEEN_VISIBILITY``).
"""

from __future__ import annotations

import numpy as np

from pipeline.errors import EstimationError
from pipeline.pose2d import LIMB_JOINTS

__all__ = ["SEEN_VISIBILITY", "check_climber_seen", "climber_frames"]

#: A limb is seen at this visibility or more (pose2d's landmark_min_conf).
SEEN_VISIBILITY = 0.5


def climber_frames(landmarks: np.ndarray) -> np.ndarray:
    """(N,) bool: the frames in which a person was found with at least one limb's joint seen."""
    lm = np.asarray(landmarks, float)
    found = np.isfinite(lm[:, :, :2]).all(axis=(1, 2))
    seen = np.nan_to_num(lm[:, list(LIMB_JOINTS), 2]) >= SEEN_VISIBILITY
    return found & seen.any(axis=1)


def check_climber_seen(landmarks: np.ndarray, *, min_share: float) -> float:
    """The share of frames showing the climber; raises if it is below ``min_share``.

    Raises
    ------
    EstimationError
        No climber, or too few frames with one: nothing can be said about contacts.
    """
    frames = climber_frames(landmarks)
    share = float(frames.mean()) if len(frames) else 0.0
    if share < min_share:
        raise EstimationError(
            f"contacts: no climber found: the pose model saw a person with a hand or foot in {share:.0%} of the "
            f"clip's {len(frames)} frames (at least {min_share:.0%} are needed). Film the climber whole and in "
            "view for most of the clip, or, if another person is picked, point at the climber with "
            "--climber-box X0,Y0,X1,Y1; contacts.min_climber_share sets the share"
        )
    return share
