"""The observed motion: the path q(s) retimed with the contact-set times seen in the video.

During contact set k (``t_start_k .. t_end_k``) the climber holds keypose k, so s(t) = s_k; between
the release ``t_end_k`` and the next establishment ``t_start_{k+1}`` s goes from s_k to s_{k+1}.
A monotone cubic (PCHIP) through those knots gives s(t) without overshoot, smooth within a move.
This is the thesis's analysis input (ch. 3) for a video: the same path, timed as the climber did.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import PchipInterpolator

from pipeline.errors import InputError
from pipeline.route import Route

__all__ = ["observed_knots", "observed_motion"]


def observed_knots(route: Route, s_keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Knots ``(t, s)`` of s(t): each set's start and end at its keypose's s, strictly increasing t."""
    times, values = [], []
    for k, cs in enumerate(route.contact_sets):
        if cs.t_start is None or cs.t_end is None:
            raise InputError(f"{cs.label(k)} has no observed t_start/t_end: the observed motion needs them")
        for t in (cs.t_start, cs.t_end):
            if times and t <= times[-1]:
                t = times[-1] + 1e-3  # a zero-length hold or an instant move: keep knots increasing
            times.append(float(t))
            values.append(float(s_keys[k]))
    return np.array(times), np.array(values)


def observed_motion(route: Route, path, *, fps: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t (N,), s (N,), q (N, nq))`` at ``fps`` from the first set's start to the last set's end."""
    t_knots, s_knots = observed_knots(route, path.s_keys)
    t = np.arange(t_knots[0], t_knots[-1] + 0.5 / fps, 1.0 / fps)
    s = np.clip(PchipInterpolator(t_knots, s_knots)(t), 0.0, 1.0)
    return t, s, path(s)
