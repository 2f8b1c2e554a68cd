"""Each contact's landing and release refined by a change-point fit on the limb's own wall track.

Around each end of a decoded contact (``window`` frames either side, within the contact's half
and the gap to the limb's next contact), the limb's last joint on the wall is fitted by a hinge:
at rest at a point from the change frame on, moving at a constant velocity into it before it
(mirrored for a release), by weighted least squares (the pose model's visibility as weights), for
every candidate change frame. The best one replaces the decoded end where it fits better by more
than ``penalty`` times the residual variance (the BIC's price of a change point: three axes times
the log of the window's frames), so jitter alone moves no end.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pipeline.contacts._intervals import Interval

__all__ = ["refined_ends"]


def _hinge_cost(x: np.ndarray, w: np.ndarray, k: np.ndarray, change: int, landing: bool) -> float:
    """Weighted squared residual of the hinge through ``x`` (K, 3) at frames ``k`` (K,) changing at ``change``."""
    h = np.minimum(k - change, 0.0) if landing else np.maximum(k - change, 0.0)
    design = np.stack([np.ones_like(h), h], axis=1)
    sw = np.sqrt(w)[:, None]
    coef, *_ = np.linalg.lstsq(design * sw, x * sw, rcond=None)
    return float(np.sum(w[:, None] * (x - design @ coef) ** 2))


def _refined(x: np.ndarray, w: np.ndarray, lo: int, hi: int, decoded: int, landing: bool) -> int:
    k = np.arange(lo, hi + 1)
    ok = w[lo : hi + 1] > 0
    k, xs, ws = k[ok], x[lo : hi + 1][ok], w[lo : hi + 1][ok]
    candidates = k[2:-2]  # two frames on each side at least
    if len(candidates) == 0:
        return decoded
    costs = np.array([_hinge_cost(xs, ws, k, c, landing) for c in candidates])
    best = int(np.argmin(costs))
    variance = costs[best] / max(1.0, float(ws.sum()) - 3.0)
    penalty = 3.0 * np.log(len(k))
    gain = _hinge_cost(xs, ws, k, decoded, landing) - costs[best]
    return int(candidates[best]) if gain > penalty * variance else decoded


def refined_ends(contacts: list[Interval], t: np.ndarray, joints: np.ndarray, weights: np.ndarray,
                 window: int) -> list[Interval]:  # fmt: skip
    """``contacts`` of one limb (in order) with their first and last frames refined on the limb's
    ``joints`` (N, 3) m (weights (N,): visibility, 0 unknown); the clip's ends stay."""
    n, x = len(t), np.nan_to_num(joints)
    w = np.where(np.isfinite(joints).all(axis=1), weights, 0.0)
    out = []
    for m, c in enumerate(contacts):
        before = contacts[m - 1].last if m else -1
        after = contacts[m + 1].first if m + 1 < len(contacts) else n
        middle = (c.first + c.last) // 2
        first = c.first if c.first == 0 else _refined(x, w, max(before + 1, c.first - window),
                                                       min(middle, c.first + window), c.first, True)  # fmt: skip
        last = c.last if c.last == n - 1 else _refined(x, w, max(middle + 1, c.last - window),
                                                        min(after - 1, c.last + window), c.last, False)  # fmt: skip
        if last < first:
            first, last = c.first, c.last
        out.append(replace(c, first=first, last=last, t_start=float(t[first]), t_end=float(t[last])))
    return out
