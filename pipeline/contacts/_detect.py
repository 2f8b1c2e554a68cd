"""The contacts kernel: limb paths on the wall -> contacts, holds and ordered contact sets."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.contacts._config import ContactsConfig
from pipeline.contacts._holds import merge_holds
from pipeline.contacts._sets import ContactSetRow, contact_sets
from pipeline.contacts._stillness import Interval, limb_intervals, smooth_path

__all__ = ["ContactsResult", "detect_contacts"]


@dataclass(frozen=True)
class ContactsResult:
    """Everything the contacts stage finds.

    Attributes
    ----------
    t : (N,) s.  path : (N, 4, 3) smoothed limb points on the wall, m (NaN unknown).
    hold_per_frame : (N, 4) int, hold index or −1.  holds : (H, 3) m.  observations : (H,) int.
    intervals : per-limb contacts, with ``hold`` indices in ``interval_holds``.
    sets : the ordered contact sets.
    """

    t: np.ndarray
    path: np.ndarray
    hold_per_frame: np.ndarray
    holds: np.ndarray
    observations: np.ndarray
    intervals: tuple[Interval, ...]
    interval_holds: np.ndarray
    sets: tuple[ContactSetRow, ...]


def detect_contacts(t: np.ndarray, xyz: np.ndarray, confidence: np.ndarray, config: ContactsConfig) -> ContactsResult:
    """Contacts of the four limbs from their wall points ``xyz`` (N, 4, 3) m and ``confidence`` (N, 4).

    Raises
    ------
    ValueError
        If the shapes disagree.
    """
    n = len(t)
    if xyz.shape != (n, 4, 3) or confidence.shape != (n, 4):
        raise ValueError(f"expected xyz (N, 4, 3) and confidence (N, 4) for N={n}, got {xyz.shape}, {confidence.shape}")
    valid = (confidence >= config.min_confidence) & np.isfinite(xyz).all(axis=2)
    path = np.stack([smooth_path(t, xyz[:, j], valid[:, j], config.smoothing_s, config.max_gap_s) for j in range(4)], 1)
    intervals = [iv for j in range(4) for iv in limb_intervals(
        j, t, path[:, j], speed_on=config.speed_on_mps, speed_off=config.speed_off_mps,
        radius=config.anchor_radius_m, min_dwell=config.min_dwell_s)]
    holds, observations, hold_of = merge_holds(intervals, config.hold_merge_radius_m)
    per_frame = np.full((n, 4), -1, int)
    for iv, h in zip(intervals, hold_of, strict=True):
        per_frame[iv.first : iv.last + 1, iv.limb] = h
    sets = contact_sets(t, per_frame, min_set_s=config.min_set_s)
    return ContactsResult(t, path, per_frame, holds, observations, tuple(intervals), hold_of, tuple(sets))
