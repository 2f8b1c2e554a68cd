"""Climber gating: is there a climber in the clip at all?

BlazePose finds "people" in an empty wall's holds and shadows now and then (the empty-wall crop
of ``cypher.mp4``: see the stage README), mostly not in a run of frames with limbs it is sure of.
A frame shows the climber when the pose model found a person and sees at least one of its hands
or feet (visibility >= ``SEEN_VISIBILITY``).

Where the wall is measured (not the fronto-parallel fallback, whose scale is the climber's own
height), the person must also be the climber's size: the median distance on the wall from the
mid-shoulders to the mid-hips, over the frames showing the climber, within ``SIZE_RANGE`` of the
climber's body model. A rendered empty wall's holds gave, on one machine's onnxruntime, a "person"
with every landmark at visibility 1 in all 30 frames, 0.32 m from shoulders to hips (0.64 of a
1.75 m climber's); the climbers measured 0.98-1.02 of theirs (synthetic clips) and 1.18 (the
MoonBoard, height not known). The range allows for what a torso on the wall can measure: ±15 % of
adult stature with the default height, up to 30° of lean out of the wall (x0.87), and the camera's
perspective on a body 0.3 m in front of the wall (x1.1 at 3 m, x1.25 at 1.5 m).
"""

from __future__ import annotations

import numpy as np

from pipeline.body import ClimberConfig, build_body_model, default_pose, marker_positions, pose_landmark_markers
from pipeline.errors import EstimationError
from pipeline.pose2d import LIMB_JOINTS
from pipeline.wall import WallModel

__all__ = ["SEEN_VISIBILITY", "SIZE_RANGE", "check_climber_seen", "check_climber_size", "climber_frames",
           "climber_torso_m", "torso_on_wall_m"]  # fmt: skip

#: A limb is seen at this visibility or more (pose2d's landmark_min_conf).
SEEN_VISIBILITY = 0.5
#: The person's shoulders-to-hips length on the wall over the climber's must lie in this range.
SIZE_RANGE = (0.7, 1.5)
#: BlazePose's shoulders and hips (left, right).
_SHOULDERS, _HIPS = (11, 12), (23, 24)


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


def climber_torso_m(climber: ClimberConfig) -> float:
    """Distance (m) from the mid-shoulders to the mid-hips of ``climber``'s body model (its pose
    landmarks in the default pose)."""
    body = build_body_model(climber)
    markers, index = pose_landmark_markers(climber)
    xyz = marker_positions(body, markers, default_pose(body))
    row = {int(i): k for k, i in enumerate(index)}
    mid = lambda pair: (xyz[row[pair[0]]] + xyz[row[pair[1]]]) / 2  # noqa: E731
    return float(np.linalg.norm(mid(_SHOULDERS) - mid(_HIPS)))


def torso_on_wall_m(landmarks: np.ndarray, wall: WallModel) -> float:
    """Median distance (m) on the wall between the mapped mid-shoulders and mid-hips over the frames
    showing the climber (``climber_frames``); NaN where none maps."""
    lm = np.asarray(landmarks, float)
    lengths = []
    for k in np.flatnonzero(climber_frames(lm)):
        px = np.stack([lm[k, list(_SHOULDERS), :2].mean(axis=0), lm[k, list(_HIPS), :2].mean(axis=0)])
        xyz = wall.map_points(int(k), px).xyz
        lengths.append(float(np.linalg.norm(xyz[0] - xyz[1])))
    lengths = np.array(lengths)
    return float(np.median(lengths[np.isfinite(lengths)])) if np.isfinite(lengths).any() else float("nan")


def check_climber_size(torso_m: float, expected_m: float, height_m: float) -> float:
    """The ratio of the person's torso on the wall ``torso_m`` to the climber's ``expected_m``;
    raises if it is outside :data:`SIZE_RANGE` (NaN: nothing mapped, nothing to check).

    Raises
    ------
    EstimationError
        The person the pose model found is not the climber's size.
    """
    ratio = torso_m / expected_m
    if np.isfinite(ratio) and not SIZE_RANGE[0] <= ratio <= SIZE_RANGE[1]:
        raise EstimationError(
            f"contacts: no climber found: the person the pose model found measures {torso_m:.2f} m from shoulders "
            f"to hips on the wall, {ratio:.2f} times a {height_m:.2f} m climber's {expected_m:.2f} m (a climber "
            f"measures {SIZE_RANGE[0]}-{SIZE_RANGE[1]} times), so it is likely holds or shadows taken for a person. "
            "Check that the clip shows the climber; if it does, give the climber's height (--climber climber.yaml, "
            "height_m), check the wall's reference points (--wall), or, if another person is picked, point at the "
            "climber with --climber-box X0,Y0,X1,Y1"
        )
    return float(ratio)
