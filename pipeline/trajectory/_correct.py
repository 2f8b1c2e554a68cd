"""Step 3 of fig. 4.37: contact points interpolated between keyposes, limbs re-solved by a smooth IK."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel, contact_points
from pipeline.route import Route, lowest_plane
from pipeline.trajectory._interp import segment_of
from pipeline.trajectory._limbfit import LIMB_JOINTS, LimbWeights, fit_limbs

__all__ = ["LIMB_JOINTS", "contact_targets", "correct_limbs", "smooth_max"]


def smooth_max(a: np.ndarray, b: np.ndarray, eps: np.ndarray | float) -> np.ndarray:
    """C-infinity max(a, b): ``(a + b + sqrt((a - b)^2 + eps^2)) / 2``, within eps/2 of max(a, b) (eps >= 0)."""
    return 0.5 * (a + b + np.sqrt((a - b) ** 2 + np.square(eps)))


def contact_targets(
    route: Route,
    spline_points: np.ndarray,
    s: np.ndarray,
    s_keys: np.ndarray,
    *,
    lift_m: float,
    clearance_m: float,
    blend_m: float = 0.02,
) -> np.ndarray:
    """Contact-point target per sample and limb (N, 4, 3), W, m; NaN = no target (limb in the air).

    A limb on the same hold at both ends of a move stays on that hold. A limb moving from hold to
    hold goes along the straight line between the two holds in the wall plane, lifted off the wall
    by ``lift_m sin^2(pi u)`` and kept above the spline's own contact point (the guide) and the
    clearance by a smooth max whose rounding ``blend_m sin^2(pi u)`` vanishes at the holds.
    Deviations from the thesis (plain linear interpolation): the line is travelled with the
    smoothstep 3u^2 - 2u^3, so the contact point starts and stops with zero velocity, and the
    smooth max has no corner; a corner in q(s) gives accelerations growing as 1/dt. On a wall of
    several faces (``route.faces``) "off the wall" is along the normal of the face the line's point
    is least in front of.
    """
    planes = route.planes() if route.faces else None
    seg, u = segment_of(s, s_keys)
    w = 3 * u**2 - 2 * u**3
    bump = np.sin(np.pi * u) ** 2
    out = np.full((s.size, 4, 3), np.nan)
    for n, (k, wk) in enumerate(zip(seg, w, strict=True)):
        a, b = route.contact_sets[k].holds(), route.contact_sets[k + 1].holds()
        for i in range(4):
            if a[i] is not None and a[i] == b[i]:
                out[n, i] = route.hold(a[i]).position
            elif a[i] is not None and b[i] is not None:
                p = (1 - wk) * np.asarray(route.hold(a[i]).position) + wk * np.asarray(route.hold(b[i]).position)
                if planes is None:
                    z = smooth_max(p[2] + lift_m * bump[n], spline_points[n, i, 2], blend_m * bump[n])
                    p[2] = smooth_max(z, clearance_m, blend_m * bump[n])
                else:
                    gap, normal = lowest_plane(p, *planes)
                    guide = gap + normal @ (spline_points[n, i] - p)  # the spline's point, along the same normal
                    z = smooth_max(gap + lift_m * bump[n], guide, blend_m * bump[n])
                    p = p + normal * (smooth_max(z, clearance_m, blend_m * bump[n]) - gap)
                out[n, i] = p
            elif u[n] == 0.0 and a[i] is not None:
                out[n, i] = route.hold(a[i]).position
    return out


def correct_limbs(
    body: BodyModel,
    data: pin.Data,
    q: np.ndarray,
    targets: np.ndarray,
    *,
    clearance_m: float,
    w_contact: float,
    w_posture: float,
    w_smooth: float,
    w_key: float,
    max_iter: int,
    is_key: np.ndarray | None = None,
    planes: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Re-solve each limb's joints over the whole path so its contact point follows its target smoothly.

    Trunk and root keep the spline values; see :mod:`pipeline.trajectory._limbfit`.

    Parameters
    ----------
    q : ndarray, shape (N, nq)
        Spline poses.
    targets : ndarray, shape (N, 4, 3)
        From :func:`contact_targets`; NaN rows only keep that limb off the wall.
    is_key : ndarray of bool, shape (N,) or None
        Keypose samples (posture weight ``w_key`` there, so q(s) passes through the keyposes).
    planes : (ndarray (n_p, 3), ndarray (n_p,)) or None
        A wall of several faces (``Route.planes``); None: the plane z = 0.

    Returns
    -------
    (q, distance) : corrected poses (N, nq) and remaining distance to the targets (N, 4), m (NaN = none).
    """
    weights = LimbWeights(contact=w_contact, posture=w_posture, key=w_key, smooth=w_smooth, clearance=clearance_m,
                          planes=planes)  # fmt: skip
    q_out = fit_limbs(body, data, q, targets, weights, is_key=is_key, max_iter=max_iter)
    dist = np.linalg.norm(contact_points(body, data, q_out) - targets, axis=2)
    return q_out, dist
