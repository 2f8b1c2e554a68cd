"""Repairs of one limb's contacts that pose noise makes: a contact split by a glitch, and contacts
cut short at the ends of the clip."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pipeline.contacts._stillness import Interval

__all__ = ["bridge_same_hold", "extend_to_clip_ends"]


def bridge_same_hold(path: np.ndarray, intervals: list[Interval], *, same_m: float, stray_m: float) -> list[Interval]:
    """Join consecutive contacts of one limb (time order) on the same spot (within ``same_m``) when
    the limb point never strayed more than ``stray_m`` from it in between: the limb never left, a
    pose glitch only made it look as if it had. A limb that really lets go goes further away; a
    limb unknown in between (a long occlusion) is not joined.
    """
    out: list[Interval] = []
    for iv in intervals:
        prev = out[-1] if out else None
        if prev is not None and _stayed(path, prev, iv, same_m=same_m, stray_m=stray_m):
            out[-1] = _joined(prev, iv)
        else:
            out.append(iv)
    return out


def _stayed(path: np.ndarray, a: Interval, b: Interval, *, same_m: float, stray_m: float) -> bool:
    if np.linalg.norm(a.position - b.position) > same_m:
        return False
    gap = path[a.last + 1 : b.first]
    if not np.isfinite(gap).all():  # unknown for longer than the bridged gaps: do not invent a contact
        return False
    centre = 0.5 * (a.position + b.position)
    return bool(len(gap) == 0 or np.linalg.norm(gap - centre, axis=1).max() <= stray_m)


def _joined(a: Interval, b: Interval) -> Interval:
    na, nb = a.last - a.first + 1, b.last - b.first + 1
    position = (na * a.position + nb * b.position) / (na + nb)
    return replace(a, last=b.last, t_end=b.t_end, position=position)


def extend_to_clip_ends(t: np.ndarray, path: np.ndarray, intervals: list[Interval], *, edge_s: float, radius_m: float):
    """A limb's first contact starting within ``edge_s`` of the clip's start (or its last one ending
    within ``edge_s`` of the end) began before the clip (or lasts beyond it) if the point stays within
    ``radius_m`` of the contact until the edge: it is extended to the edge.
    """
    if not intervals:
        return intervals
    out = list(intervals)
    first = out[0]
    if 0 < first.first and t[first.first] - t[0] <= edge_s and _near(path[: first.first], first, radius_m):
        out[0] = replace(first, first=0, t_start=float(t[0]))
    last = out[-1]
    n = len(t)
    if last.last < n - 1 and t[-1] - t[last.last] <= edge_s and _near(path[last.last + 1 :], last, radius_m):
        out[-1] = replace(last, last=n - 1, t_end=float(t[-1]))
    return out


def _near(segment: np.ndarray, iv: Interval, radius_m: float) -> bool:
    seg = segment[np.isfinite(segment).all(axis=1)]
    return bool(len(seg) == 0 or np.linalg.norm(seg - iv.position, axis=1).max() <= radius_m)
