"""Step 1-2 of fig. 4.37: spline interpolation of the keyposes, longest path where a limit cone is hit."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from pipeline.body import LIMIT_CONES, BodyModel, cone_margins
from pipeline.trajectory._quat import squad

__all__ = ["ball_joints", "choose_longest_paths", "interpolate_keys", "segment_of"]


def ball_joints(body: BodyModel) -> list[str]:
    """Joints whose q slice is a quaternion (the root orientation is listed as 'root')."""
    return ["root"] + [j for j in body.joint_names[1:] if body.idx_q[j].stop - body.idx_q[j].start == 4]


def segment_of(s: np.ndarray, s_keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Segment index (N,) and local parameter u in [0, 1] (N,) of each ``s``."""
    seg = np.clip(np.searchsorted(s_keys, s, side="right") - 1, 0, len(s_keys) - 2)
    return seg, (s - s_keys[seg]) / (s_keys[seg + 1] - s_keys[seg])


def interpolate_keys(
    body: BodyModel, q_keys: np.ndarray, s_keys: np.ndarray, s: np.ndarray, flips: dict[str, np.ndarray] | None = None
) -> np.ndarray:
    """q at ``s`` (N, nq): cubic splines (root translation, hinges), SQUAD for ball joints and root orientation.

    ``flips[joint]`` (K - 1,) bool marks segments interpolated along the longest path.
    """
    flips = flips or {}
    seg, u = segment_of(s, s_keys)
    bc = "not-a-knot" if len(s_keys) >= 4 else "natural"
    q = CubicSpline(s_keys, q_keys, axis=0, bc_type=bc)(s)  # translation + hinges; quaternions redone below
    for joint in ball_joints(body):
        sl = slice(3, 7) if joint == "root" else body.idx_q[joint]
        q[:, sl] = squad(q_keys[:, sl], u, seg, flips.get(joint))
    return q


def choose_longest_paths(body: BodyModel, q_keys: np.ndarray, s_keys: np.ndarray, n_check: int = 9) -> dict:
    """Fig. 4.37b: per cone joint and segment, take the longest path if the shortest one enters the cone.

    A segment is flipped only if its keys are outside the cone and flipping raises the worst margin.
    """
    k = len(s_keys)
    s = np.concatenate([np.linspace(s_keys[i], s_keys[i + 1], n_check) for i in range(k - 1)])
    flips = {j: np.zeros(k - 1, bool) for j in LIMIT_CONES}
    base = _worst_margins(body, interpolate_keys(body, q_keys, s_keys, s), k, n_check)
    for jj, joint in enumerate(LIMIT_CONES):
        for i in np.nonzero(base[:, jj] < 0.0)[0]:
            trial = {j: f.copy() for j, f in flips.items()}
            trial[joint][i] = True
            m = _worst_margins(body, interpolate_keys(body, q_keys, s_keys, s, trial), k, n_check)
            if m[i, jj] > base[i, jj]:
                flips = trial
    return flips


def _worst_margins(body: BodyModel, q: np.ndarray, k: int, n_check: int) -> np.ndarray:
    """Minimum cone margin per segment and cone joint, (K - 1, 4)."""
    return cone_margins(body, q).reshape(k - 1, n_check, -1).min(1)
