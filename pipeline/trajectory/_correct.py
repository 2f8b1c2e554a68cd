"""Step 3 of fig. 4.37: contact points linearly interpolated between keyposes, limbs re-solved by IK."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel, contact_points
from pipeline.keyposes import IKTask, solve_ik
from pipeline.route import Route
from pipeline.trajectory._interp import segment_of

__all__ = ["LIMB_JOINTS", "contact_targets", "correct_limbs"]

#: Joints re-solved per limb (RF, LF, RH, LH).
LIMB_JOINTS = (
    ("r_hip", "r_knee", "r_ankle"),
    ("l_hip", "l_knee", "l_ankle"),
    ("r_sc", "r_shoulder", "r_elbow", "r_wrist"),
    ("l_sc", "l_shoulder", "l_elbow", "l_wrist"),
)


def contact_targets(route: Route, key_points: np.ndarray, spline_points: np.ndarray, s: np.ndarray,
                    s_keys: np.ndarray, *, lift_m: float, clearance_m: float) -> np.ndarray:
    """Contact-point target per sample and limb (N, 4, 3), W, m; NaN = no target (limb in the air).

    A limb on the same hold at both ends of a move stays on that hold. A limb moving from hold to
    hold goes along the straight line between its keypose contact points in the wall plane, lifted
    off the wall by ``lift_m sin^2(pi u)`` and never below the spline's own z (the guide).
    Deviation from the thesis (plain linear interpolation): the line is travelled with the
    smoothstep 3u^2 - 2u^3, so the contact point starts and stops with zero velocity and q(s) is C1
    at the keyposes; a kink there would give finite-difference accelerations growing as 1/dt.
    """
    seg, u = segment_of(s, s_keys)
    u = 3 * u**2 - 2 * u**3
    out = np.full((s.size, 4, 3), np.nan)
    for n, (k, uk) in enumerate(zip(seg, u, strict=True)):
        a, b = route.contact_sets[k].holds(), route.contact_sets[k + 1].holds()
        for i in range(4):
            if a[i] is not None and a[i] == b[i]:
                out[n, i] = route.hold(a[i]).position
            elif a[i] is not None and b[i] is not None:
                p = (1 - uk) * key_points[k, i] + uk * key_points[k + 1, i]
                p[2] = max(p[2] + lift_m * np.sin(np.pi * uk) ** 2, spline_points[n, i, 2], clearance_m)
                out[n, i] = p
            elif uk == 0.0 and a[i] is not None:
                out[n, i] = route.hold(a[i]).position
    return out


def correct_limbs(body: BodyModel, data: pin.Data, q: np.ndarray, targets: np.ndarray, *,
                  clearance_m: float, w_posture: float, ik_iter: int,
                  is_key: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Re-solve each limb's joints so its contact point reaches its target, trunk and root kept.

    Parameters
    ----------
    q : ndarray, shape (N, nq)
        Spline poses.
    targets : ndarray, shape (N, 4, 3)
        From :func:`contact_targets`; NaN rows only keep that limb off the wall.
    is_key : ndarray of bool, shape (N,) or None
        Samples that are keyposes: IK restarts there from the keypose itself; elsewhere each limb
        keeps, of the solutions from the spline pose and from the previous sample, the one nearer
        the previous sample (no jumps between IK branches).

    Returns
    -------
    (q, distance) : corrected poses (N, nq) and remaining distance to the targets (N, 4), m (NaN = none).
    """
    masks = [_mask(body, joints) for joints in LIMB_JOINTS]
    weights = {"contact": 10.0, "com": 0.0, "posture": w_posture, "wall": 10.0, "clearance": clearance_m}
    q_out, dist = q.copy(), np.full(targets.shape[:2], np.nan)
    for n in range(q.shape[0]):
        qn = q[n].copy()
        for i, mask in enumerate(masks):
            t = np.full((4, 3), np.nan)
            t[i] = targets[n, i]
            task = IKTask(t, q[n], None, mask, weights)
            prev = None if n == 0 or (is_key is not None and is_key[n]) else q_out[n - 1]
            qn = _continuous_limb(body, data, qn, prev, mask, task, ik_iter)
        q_out[n] = qn
        p = contact_points(body, data, qn)
        dist[n] = np.linalg.norm(p - targets[n], axis=1)
    return q_out, dist


def _continuous_limb(body, data, q_spline, q_prev, mask, task, ik_iter) -> np.ndarray:
    """Limb IK from the spline pose and from the previous sample's limb; keep the solution nearer the latter."""
    cands = [solve_ik(body, data, q_spline, task, max_iter=ik_iter)]
    if q_prev is not None:
        init = pin.integrate(body.model, q_spline, mask * pin.difference(body.model, q_spline, q_prev))
        cands.append(solve_ik(body, data, init, task, max_iter=ik_iter))
        ref = q_prev
    else:
        ref = q_spline

    def score(res) -> float:
        off = np.nan_to_num(res.distance, nan=0.0).max()
        return np.linalg.norm(mask * pin.difference(body.model, ref, res.q)) + 100.0 * max(off - 1e-3, 0.0)

    return min(cands, key=score).q


def _mask(body: BodyModel, joints: tuple[str, ...]) -> np.ndarray:
    m = np.zeros(body.nv, bool)
    for j in joints:
        m[body.idx_v[j]] = True
    return m
