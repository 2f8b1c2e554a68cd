"""Merging contact positions into holds: clustering, then averaging (thesis §2.3.2)."""

from __future__ import annotations

import numpy as np
from scipy.cluster.hierarchy import fcluster, linkage

from pipeline.contacts._intervals import Interval

__all__ = ["merge_holds"]


def merge_holds(intervals: list[Interval], radius: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cluster interval positions (any limb) into holds.

    Returns ``(positions (H, 3) m, observations (H,) int, hold_of (len(intervals),) int)``; holds
    are numbered from the lowest up (then left to right), like the thesis's route numbering.
    """
    if not intervals:
        return np.zeros((0, 3)), np.zeros(0, int), np.zeros(0, int)
    pts = np.array([iv.position for iv in intervals])
    labels = np.zeros(len(pts), int) if len(pts) == 1 else fcluster(linkage(pts, "complete"), radius, "distance") - 1
    centres = np.array([pts[labels == c].mean(axis=0) for c in range(labels.max() + 1)])
    counts = np.bincount(labels)
    order = np.lexsort((np.round(centres[:, 0], 3), np.round(centres[:, 1], 3)))
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    return centres[order], counts[order], rank[labels]
