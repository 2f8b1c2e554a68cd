"""Release and landing times of a move from a minimum-jerk fit of the limb's path.

Speed thresholds find a move late and its landing early: a hand or foot leaves a hold and lands on
the next one smoothly, so its first and last centimetres take frames that pose noise hides.
Point-to-point human limb movements follow the minimum-jerk profile (Flash & Hogan 1985):
progress ``s(t) = 10 τ³ − 15 τ⁴ + 6 τ⁵``, ``τ = (t − t0) / D``. Fitting ``t0`` and ``D`` to the
whole move (its progress from one hold towards the next) gives release ``t0`` and landing
``t0 + D`` from the well-observed middle of the move. A move that does not fit (a hesitation, a
re-grip, a pose swap) keeps its threshold times.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.optimize import least_squares

from pipeline.contacts._stillness import Interval

__all__ = ["fit_min_jerk", "min_jerk", "refine_moves"]


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk progress (0 → 1) at normalised times ``tau`` (clipped to [0, 1])."""
    s = np.clip(tau, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def fit_min_jerk(t: np.ndarray, progress: np.ndarray, t_half: float, duration: float) -> tuple[float, float, float]:
    """Least-squares ``(t0, D, rms residual)`` of :func:`min_jerk` to ``progress`` (K,) at times ``t`` (K,) s.

    ``t_half`` (when the move is half-way) and ``duration`` are first guesses; the fit starts from
    half, once and twice that duration (the profile is flat at its ends, so one start can stall).
    """
    def residual(x: np.ndarray) -> np.ndarray:
        return min_jerk((t - x[0]) / max(x[1], 1e-6)) - progress

    best = None
    for d in (0.5 * duration, duration, 2.0 * duration):
        d = max(d, 1e-3)
        fit = least_squares(residual, [t_half - d / 2, d], loss="soft_l1", f_scale=0.05)
        if best is None or fit.cost < best.cost:
            best = fit
    return float(best.x[0]), float(best.x[1]), float(np.sqrt(np.mean(residual(best.x) ** 2)))


def refine_moves(
    t: np.ndarray, path: np.ndarray, intervals: list[Interval], *, margin_s: float, min_move_m: float, max_rms: float,
    max_shift_s: float, max_adjust_s: float,
) -> list[Interval]:  # fmt: skip
    """Intervals of one limb (time order) with each move's release and landing re-timed by fits.

    ``path`` (N, 3) m is the limb's smoothed path. The release is fitted on the move's first half
    (from ``margin_s`` before the threshold release until the limb is half-way to the next hold),
    the landing on its last half, each on its own, so that a hesitation on one side does not spoil
    the other. A fit is kept if its rms progress residual is at most ``max_rms`` and it moves the
    release earlier (the landing later) than the threshold time by at most ``max_adjust_s``, or
    the other way by at most ``max_shift_s`` (thresholds see a move late, never much early).
    Moves shorter than ``min_move_m`` are left alone.
    """
    out = list(intervals)
    for i in range(len(out) - 1):
        a, b = out[i], out[i + 1]
        chord = b.position - a.position
        if float(np.linalg.norm(chord)) < min_move_m:
            continue
        window = (t >= max(a.t_start, a.t_end - margin_s)) & (t <= min(b.t_end, b.t_start + margin_s))
        k = np.flatnonzero(window & np.isfinite(path).all(axis=1))
        if len(k) < 6:
            continue
        length = float(np.linalg.norm(chord))
        away = np.linalg.norm(path[k] - a.position, axis=1) / length  # progress by distance from each hold:
        near = 1.0 - np.linalg.norm(path[k] - b.position, axis=1) / length  # an arcing path still starts at 0
        release = _half_fit(t[k], away, a.t_end, b.t_start, max_rms, first=True)
        landing = _half_fit(t[k], near, a.t_end, b.t_start, max_rms, first=False)
        if release is not None and -max_adjust_s <= release - a.t_end <= max_shift_s:
            out[i] = replace(a, t_end=release, last=max(a.first, int(np.searchsorted(t, release, "right")) - 1))
        if landing is not None and -max_shift_s <= landing - b.t_start <= max_adjust_s:
            out[i + 1] = replace(b, t_start=landing, first=min(b.last, int(np.searchsorted(t, landing))))
    return out


def _half_fit(t: np.ndarray, progress: np.ndarray, lift: float, land: float, max_rms: float, *, first: bool):
    """Release (``first``) or landing time from a fit to the move's first or last half, or None."""
    half = progress >= 0.5
    if not half.any() or half.all():
        return None
    cut = int(np.argmax(half)) if first else len(half) - int(np.argmax(~half[::-1]))
    sel = slice(0, cut + 1) if first else slice(cut - 1, None)
    if len(t[sel]) < 4:
        return None
    t_half = float(np.interp(0.5, progress[cut - 1 : cut + 1], t[cut - 1 : cut + 1])) if cut else float(t[0])
    t0, duration, rms = fit_min_jerk(t[sel], progress[sel], t_half, land - lift)
    if rms > max_rms or duration <= 0:
        return None
    return t0 if first else t0 + duration
