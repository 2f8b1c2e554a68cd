"""Where the fit starts: the keypose of the contact set seen at each frame's time."""

from __future__ import annotations

import numpy as np

from pipeline.route import Route

__all__ = ["start_poses"]


def start_poses(route: Route, keyposes_q: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(N, nq): per frame time ``t`` (N,), the keypose of the set held then, else of the nearest set in time.

    Sets without observed times (a route not from video) count as lasting the whole clip in order,
    so the first keypose seeds every frame.
    """
    starts = np.array([cs.t_start if cs.t_start is not None else -np.inf for cs in route.contact_sets], float)
    ends = np.array([cs.t_end if cs.t_end is not None else np.inf for cs in route.contact_sets], float)
    gap = np.maximum(starts[None, :] - t[:, None], 0.0) + np.maximum(t[:, None] - ends[None, :], 0.0)
    return keyposes_q[np.argmin(gap, axis=1)]
