"""The contacts kernel: limb paths on the wall -> contacts (the contact model), holds and ordered sets."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.contacts._adapt import adapt_to_clip
from pipeline.contacts._config import ContactsConfig
from pipeline.contacts._decode import decode_states, limb_contacts
from pipeline.contacts._features import FEATURES, limb_features, median3
from pipeline.contacts._holds import merge_holds
from pipeline.contacts._intervals import Interval, frame_step
from pipeline.contacts._model import ContactModel, load_contact_model
from pipeline.contacts._sets import ContactSetRow, contact_sets

__all__ = ["ContactsResult", "detect_contacts"]


@dataclass(frozen=True)
class ContactsResult:
    """Everything the contacts stage finds.

    Attributes
    ----------
    t : (N,) s.  path : (N, 4, 3) limb points on the wall, 3-frame median (``median3``), m (NaN unknown).
    hold_per_frame : (N, 4) int, hold index or −1.  holds : (H, 3) m.  observations : (H,) int.
    intervals : per-limb contacts, with ``hold`` indices in ``interval_holds``.
    sets : the ordered contact sets.  states : (N, 4) int, the decoded state (0 on, 1 moving).
    """

    t: np.ndarray
    path: np.ndarray
    hold_per_frame: np.ndarray
    holds: np.ndarray
    observations: np.ndarray
    intervals: tuple[Interval, ...]
    interval_holds: np.ndarray
    sets: tuple[ContactSetRow, ...]
    states: np.ndarray


def detect_contacts(
    t: np.ndarray, xyz: np.ndarray, confidence: np.ndarray, config: ContactsConfig, *,
    joints: np.ndarray | None = None, flow_speed: np.ndarray | None = None, model: ContactModel | None = None,
) -> ContactsResult:  # fmt: skip
    """Contacts of the four limbs from their wall points ``xyz`` (N, 4, 3) m and ``confidence`` (N, 4).

    ``joints`` (N, 4, 3) m: the limbs' last joints (``pose2d.joint_points``; default ``xyz``);
    ``flow_speed`` (N, 4) m/s: the limbs' image motion (``_flow``; None: unknown); ``model``: the
    contact model (default: ``config.model`` or the shipped one).

    Raises
    ------
    ValueError
        If the shapes disagree.
    """
    model = model or load_contact_model(config.model)
    joints = xyz if joints is None else joints
    features, weights = limb_features(t, xyz, joints, confidence, flow_speed=flow_speed,
                                      min_confidence=config.min_confidence)  # fmt: skip
    cols = [FEATURES.index(f) for f in model.features]
    model = adapt_to_clip(model, t, features[:, :, cols], weights[:, :, cols], model.adapt_prior_frames)
    seen = np.nan_to_num(confidence) >= config.min_confidence
    states = np.stack([decode_states(t, features[:, j, cols], weights[:, j, cols], model) for j in range(4)], 1)
    seen &= np.isfinite(xyz).all(axis=2)
    max_gap = max(1, round(model.mean_moving_s / frame_step(t))) if len(t) > 1 else None
    spot = (config.position_min_visibility, config.hold_merge_radius_m, max_gap)
    intervals = [
        iv for j in range(4) for iv in limb_contacts(j, t, states[:, j], seen[:, j], xyz[:, j], confidence[:, j], *spot)
    ]
    return _assembled(t, median3(np.where(seen[..., None], xyz, np.nan)), intervals, config, states)


def _assembled(t: np.ndarray, path: np.ndarray, intervals: list[Interval], config: ContactsConfig,
               states: np.ndarray) -> ContactsResult:  # fmt: skip
    """Holds merged from the contacts, the hold of each limb in each frame, and the ordered sets."""
    n = len(t)
    holds, observations, hold_of = merge_holds(intervals, config.hold_merge_radius_m)
    per_frame = np.full((n, 4), -1, int)
    for iv, h in zip(intervals, hold_of, strict=True):
        per_frame[iv.first : iv.last + 1, iv.limb] = h
    t_range = (float(t[0]), float(t[-1])) if n else (0.0, 0.0)
    sets = contact_sets(intervals, hold_of, t_range=t_range, overlap_s=config.move_overlap_s)
    return ContactsResult(t, path, per_frame, holds, observations, tuple(intervals), hold_of, _on_the_wall(sets),
                          states)  # fmt: skip


def _on_the_wall(sets) -> tuple:
    """Sets without the ones before the first and after the last hold: the climber on the ground."""
    touching = [k for k, s in enumerate(sets) if any(h >= 0 for h in s.holds)]
    return tuple(sets[touching[0] : touching[-1] + 1]) if touching else ()
