"""Rendering-rate resampling of an optimal timing (level 4 sampling of §4.3.1)."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

__all__ = ["resample_at_fps", "s_of_t"]


def s_of_t(t_subkeys: np.ndarray, s_subkeys: np.ndarray, t: np.ndarray) -> np.ndarray:
    """s(t) through the sub-keyposes (the not-a-knot spline of eq. 4.7), clipped to [s_0, s_end]."""
    spline = CubicSpline(t_subkeys, s_subkeys, bc_type="not-a-knot" if t_subkeys.size >= 4 else "natural")
    return np.clip(spline(t), s_subkeys[0], s_subkeys[-1])


def resample_at_fps(t_subkeys: np.ndarray, s_subkeys: np.ndarray, path, fps: float):
    """Regular frames of the timed trajectory: ``(t (N,), s (N,), q (N, nq))`` at ``fps``, last frame at T."""
    T = float(t_subkeys[-1])
    t = np.arange(0.0, T, 1.0 / fps)
    t = np.append(t, T) if T - t[-1] > 1e-9 else t
    s = s_of_t(t_subkeys, s_subkeys, t)
    return t, s, path(s)
