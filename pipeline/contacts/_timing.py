"""Release and landing times of a move from a minimum-jerk fit of the limb's path.

Speed thresholds find a move late and its landing early: a hand or foot leaves a hold and lands on
the next one smoothly, so its first and last centimetres take frames that pose noise hides.
Point-to-point human limb movements follow the minimum-jerk profile (Flash & Hogan 1985):
progress ``s(t) = 10 τ³ − 15 τ⁴ + 6 τ⁵``, ``τ = (t − t0) / D``. Fitting ``t0`` and ``D`` to the
whole move (its progress from one hold towards the next) gives release ``t0`` and landing
``t0 + D`` from the well-observed middle of the move. The profile generalises to the symmetric
rest-to-rest family ``s = I_τ(p, p)`` (regularised incomplete beta function, a beta-function
speed profile ``∝ τ^(p−1) (1−τ)^(p−1)``): ``p = 3`` is minimum jerk, ``p = 2`` minimum
acceleration (smoothstep); a larger ``p`` has flatter ends (``order``).

Each nearly straight move is first fitted whole (progress along the chord from one hold to the next,
both ends at once: the still phases on both sides anchor it); if that fit is poor (a hesitation, an arcing
path), release and landing are fitted on the move's halves separately. A move that does not fit
(a re-grip, a pose swap) keeps its threshold times.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
from scipy.optimize import least_squares
from scipy.special import betainc

from pipeline.contacts._stillness import Interval

__all__ = ["STRAIGHT_EXCESS", "fit_min_jerk", "min_jerk", "move_profile", "refine_moves"]

#: A move is fitted whole only if it is nearly straight: the limb's distances to both holds never
#: add up to more than (1 + this) x the chord (15 % = a bow of 28 % of the chord at mid-move); its
#: progress is then the projection on the chord. Arcs are fitted by halves.
STRAIGHT_EXCESS = 0.15


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """Minimum-jerk progress (0 → 1) at normalised times ``tau`` (clipped to [0, 1])."""
    s = np.clip(tau, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


def move_profile(tau: np.ndarray, order: float = 3.0) -> np.ndarray:
    """Rest-to-rest progress ``I_τ(order, order)`` (0 → 1) at normalised times ``tau`` (clipped to [0, 1]).

    ``order`` 3 is :func:`min_jerk`, 2 the smoothstep ``3τ² − 2τ³``; the speed profile is a beta
    function, bell-shaped, flatter at the ends for a larger ``order``.

    Raises
    ------
    ValueError
        If ``order`` < 1 (the speed would be infinite at the ends).
    """
    if not order >= 1.0:
        raise ValueError(f"move profile order must be >= 1, got {order}")
    if order == 3.0:
        return min_jerk(tau)
    return betainc(order, order, np.clip(np.asarray(tau, float), 0.0, 1.0))


def fit_min_jerk(
    t: np.ndarray, progress: np.ndarray, t_half: float, duration: float, *, order: float = 3.0
) -> tuple[float, float, float]:
    """Least-squares ``(t0, D, rms residual)`` of :func:`move_profile` (``order``; 3 = minimum
    jerk) to ``progress`` (K,) at times ``t`` (K,) s.

    ``t_half`` (when the move is half-way) and ``duration`` are first guesses; the fit starts from
    half, once and twice that duration (the profile is flat at its ends, so one start can stall).
    """
    def residual(x: np.ndarray) -> np.ndarray:
        return move_profile((t - x[0]) / max(x[1], 1e-6), order) - progress

    best = None
    for d in (0.5 * duration, duration, 2.0 * duration):
        d = max(d, 1e-3)
        fit = least_squares(residual, [t_half - d / 2, d], loss="soft_l1", f_scale=0.05)
        if best is None or fit.cost < best.cost:
            best = fit
    return float(best.x[0]), float(best.x[1]), float(np.sqrt(np.mean(residual(best.x) ** 2)))


def refine_moves(
    t: np.ndarray, path: np.ndarray, intervals: list[Interval], *, margin_s: float, min_move_m: float, max_rms: float,
    max_shift_s: float, max_adjust_s: float, order: float = 3.0, whole: bool = True,
) -> list[Interval]:  # fmt: skip
    """Intervals of one limb (time order) with each move's release and landing re-timed by fits.

    ``path`` (N, 3) m is the limb's smoothed path; each fit sees the move and up to ``margin_s`` of
    the contacts on either side. A nearly straight move (:data:`STRAIGHT_EXCESS`) is fitted whole
    first (progress along the chord); if it arcs, or the fit's
    rms progress residual exceeds ``max_rms``, the release is fitted on the move's first half (until
    the limb is half-way to the next hold, progress by distance from the first hold) and the landing
    on its last half, each on its own, so that a hesitation on one side does not spoil the other.
    A fitted time is kept if its fit's residual is at most ``max_rms`` and it moves the release
    earlier (the landing later) than the threshold time by at most ``max_adjust_s``, or the other
    way by at most ``max_shift_s`` (thresholds see a move late, never much early). Moves shorter
    than ``min_move_m`` are left alone. ``order``: the profile (:func:`move_profile`); ``whole``
    False: halves only (a symmetric whole-move fit sees a move that speeds away and creeps in, as an
    arcing reach often does, land early).
    """
    out = list(intervals)
    for i in range(len(out) - 1):
        a, b = out[i], out[i + 1]
        release, landing = _move_times(t, path, a, b, margin_s, min_move_m, max_rms, order, whole)
        # a re-timed end never crosses its interval's other end (short contacts between two moves)
        if release is not None and -max_adjust_s <= release - a.t_end <= max_shift_s and release >= a.t_start:
            out[i] = replace(a, t_end=release, last=max(a.first, int(np.searchsorted(t, release, "right")) - 1))
        if landing is not None and -max_shift_s <= landing - b.t_start <= max_adjust_s and landing <= b.t_end:
            out[i + 1] = replace(b, t_start=landing, first=min(b.last, int(np.searchsorted(t, landing))))
    return out


def _move_times(t, path, a: Interval, b: Interval, margin_s, min_move_m, max_rms, order, whole):
    """(release, landing) of the move from contact ``a`` to ``b`` by profile fits (None: not fitted).

    The move runs from where the limb rests just before it (median over the last ``margin_s`` of
    ``a``) to where it rests just after (the first ``margin_s`` of ``b``), not from the contacts'
    whole-interval positions: a pose point that drifts during a long contact would make the move
    start or end away from the hold's average.
    """
    known = np.isfinite(path).all(axis=1)
    before = known & (t >= max(a.t_start, a.t_end - margin_s)) & (t <= a.t_end)
    after = known & (t >= b.t_start) & (t <= min(b.t_end, b.t_start + margin_s))
    window = (t >= max(a.t_start, a.t_end - margin_s)) & (t <= min(b.t_end, b.t_start + margin_s))
    k = np.flatnonzero(window & known)
    if len(k) < 6 or not before.any() or not after.any():
        return None, None
    start, end = np.median(path[before], axis=0), np.median(path[after], axis=0)
    chord = end - start
    length = float(np.linalg.norm(chord))
    if length < min_move_m:
        return None, None
    away = np.linalg.norm(path[k] - start, axis=1)
    to_go = np.linalg.norm(path[k] - end, axis=1)
    along = (path[k] - start) @ chord / length**2  # projection on the chord (straight moves)
    t_half = float(t[k][np.argmax(along >= 0.5)]) if (along >= 0.5).any() else 0.5 * (a.t_end + b.t_start)
    if whole and float(np.max(away + to_go)) <= (1.0 + STRAIGHT_EXCESS) * length:
        t0, duration, rms = fit_min_jerk(t[k], along, t_half, max(b.t_start - a.t_end, 1e-3), order=order)
        if rms <= max_rms and duration > 0:
            return t0, t0 + duration
    away, near = away / length, 1.0 - to_go / length  # progress by distance from each hold
    return (_half_fit(t[k], away, a.t_end, b.t_start, max_rms, order, first=True),
            _half_fit(t[k], near, a.t_end, b.t_start, max_rms, order, first=False))  # fmt: skip


def _half_fit(t: np.ndarray, progress: np.ndarray, lift: float, land: float, max_rms: float, order: float, *,
              first: bool):  # fmt: skip
    """Release (``first``) or landing time from a fit to the move's first or last half, or None."""
    half = progress >= 0.5
    if not half.any() or half.all():
        return None
    cut = int(np.argmax(half)) if first else len(half) - int(np.argmax(~half[::-1]))
    sel = slice(0, cut + 1) if first else slice(cut - 1, None)
    if len(t[sel]) < 4:
        return None
    t_half = float(np.interp(0.5, progress[cut - 1 : cut + 1], t[cut - 1 : cut + 1])) if cut else float(t[0])
    t0, duration, rms = fit_min_jerk(t[sel], progress[sel], t_half, land - lift, order=order)
    if rms > max_rms or duration <= 0:
        return None
    return t0 if first else t0 + duration
