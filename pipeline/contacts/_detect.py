"""The contacts kernel: limb paths on the wall -> contacts, holds and ordered contact sets."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from pipeline.contacts._config import ContactsConfig
from pipeline.contacts._holds import merge_holds
from pipeline.contacts._repair import bridge_same_hold, extend_to_clip_ends
from pipeline.contacts._sets import ContactSetRow, contact_sets
from pipeline.contacts._stillness import Interval, limb_intervals, smooth_path, sure_position
from pipeline.contacts._timing import refine_moves

__all__ = ["ContactsResult", "detect_contacts", "with_intervals"]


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


def _limb_contacts(
    limb: int, t: np.ndarray, path: np.ndarray, fit_path: np.ndarray, config: ContactsConfig,
    raw: tuple[np.ndarray, np.ndarray],
) -> list[Interval]:  # fmt: skip
    found = limb_intervals(limb, t, path, speed_on=config.speed_on_mps, speed_off=config.speed_off_mps,
                           radius=config.anchor_radius_m, min_dwell=config.min_dwell_s,
                           min_edge_dwell=config.min_edge_dwell_s)  # fmt: skip
    found = bridge_same_hold(path, found, same_m=config.hold_merge_radius_m, stray_m=config.bridge_stray_m)
    found = extend_to_clip_ends(t, path, found, edge_s=config.edge_s, radius_m=config.anchor_radius_m)
    found = [_placed_where_seen(iv, *raw, config.position_min_visibility) for iv in found]
    if not config.move_fit:
        return found
    return refine_moves(t, fit_path, found, margin_s=config.move_fit_margin_s, min_move_m=config.min_move_m,
                        max_rms=config.move_fit_max_rms, max_shift_s=config.move_fit_max_shift_s,
                        max_adjust_s=config.move_fit_max_adjust_s, order=config.move_fit_order,
                        whole=config.move_fit_whole)  # fmt: skip


def _placed_where_seen(iv: Interval, xyz: np.ndarray, confidence: np.ndarray, min_visibility: float) -> Interval:
    """``iv`` at its ``sure_position`` (where the pose model saw the limb), if it has one."""
    frames = slice(iv.first, iv.last + 1)
    position = sure_position(xyz[frames], confidence[frames], min_visibility)
    return iv if position is None else replace(iv, position=position)


def detect_contacts(
    t: np.ndarray, xyz: np.ndarray, confidence: np.ndarray, config: ContactsConfig,
    timing: tuple[np.ndarray, np.ndarray] | None = None,
) -> ContactsResult:  # fmt: skip
    """Contacts of the four limbs from their wall points ``xyz`` (N, 4, 3) m and ``confidence`` (N, 4).

    ``timing``: other points of each limb ``(xyz (N, 4, 3) m, confidence (N, 4))`` that move with
    it (``pose2d.joint_points``), whose paths the move fits see instead (``move_fit``); where they
    and the contact points are, and when the limb is still, still come from ``xyz``.

    Raises
    ------
    ValueError
        If the shapes disagree.
    """
    n = len(t)
    for name, (p, c) in {"xyz": (xyz, confidence), "timing": timing or (xyz, confidence)}.items():
        if p.shape != (n, 4, 3) or c.shape != (n, 4):
            raise ValueError(f"expected {name} (N, 4, 3) and confidence (N, 4) for N={n}, got {p.shape}, {c.shape}")
    path = _smoothed(t, xyz, confidence, config)
    fit_path = path if timing is None else _smoothed(t, *timing, config)
    intervals = [iv for j in range(4)
                 for iv in _limb_contacts(j, t, path[:, j], fit_path[:, j], config, (xyz[:, j], confidence[:, j]))]
    return _assembled(t, path, intervals, config)


def with_intervals(result: ContactsResult, intervals: list[Interval], config: ContactsConfig) -> ContactsResult:
    """``result`` with its contacts replaced by ``intervals`` (re-timed: ``_track``), holds and sets made again."""
    return _assembled(result.t, result.path, intervals, config)


def _assembled(t: np.ndarray, path: np.ndarray, intervals: list[Interval], config: ContactsConfig) -> ContactsResult:
    """Holds merged from the contacts, the hold of each limb in each frame, and the ordered sets."""
    n = len(t)
    holds, observations, hold_of = merge_holds(intervals, config.hold_merge_radius_m)
    per_frame = np.full((n, 4), -1, int)
    for iv, h in zip(intervals, hold_of, strict=True):
        per_frame[iv.first : iv.last + 1, iv.limb] = h
    t_range = (float(t[0]), float(t[-1])) if n else (0.0, 0.0)
    sets = contact_sets(intervals, hold_of, t_range=t_range, overlap_s=config.move_overlap_s,
                        min_set_s=config.min_set_s)  # fmt: skip
    return ContactsResult(t, path, per_frame, holds, observations, tuple(intervals), hold_of, _on_the_wall(sets))


def _smoothed(t: np.ndarray, xyz: np.ndarray, confidence: np.ndarray, config: ContactsConfig) -> np.ndarray:
    """Limb paths (N, 4, 3): points below ``min_confidence`` unknown, short gaps bridged, moving median."""
    valid = (confidence >= config.min_confidence) & np.isfinite(xyz).all(axis=2)
    return np.stack([smooth_path(t, xyz[:, j], valid[:, j], config.smoothing_s, config.max_gap_s) for j in range(4)], 1)


def _on_the_wall(sets) -> tuple:
    """Sets without the ones before the first and after the last hold: the climber on the ground."""
    touching = [k for k, s in enumerate(sets) if any(h >= 0 for h in s.holds)]
    return tuple(sets[touching[0] : touching[-1] + 1]) if touching else ()

