"""One limb's contacts from its features: the contact model's chain decoded by Viterbi.

The *on* runs of the most likely state path are the limb's contacts, trimmed to the frames in
which the pose model saw the limb and cut where it went unseen for longer than ``max_gap`` frames
(the model's mean move: a move could hide there; a run through frames without evidence is the
prior's, not the video's, and is not invented, unless the limb reappears on the spot it was hidden on)
and kept if they hold at least ``MIN_SEEN_FRAMES`` seen frames and
stay on one spot: a run whose surely seen points (visibility at least ``min_visibility``) lie
farther than ``radius_m`` (a hold's size) from their median in more than half of its frames is a
limb creeping or sliding, not holding on, and is no contact (the median distance, not the largest:
real pose points jitter by several centimetres, and the 90th percentile rule cut the MoonBoard's
held-out support agreement from 0.92 to 0.47). Successive contacts of a limb are one where the
decoded move between them is no longer than ``max_gap`` and comes back to the spot it left: a
move goes somewhere.
"""

from __future__ import annotations

import numpy as np

from pipeline.contacts._hmm import ON, log_transitions, viterbi
from pipeline.contacts._intervals import Interval, frame_step, runs_of, sure_position
from pipeline.contacts._model import ContactModel

__all__ = ["MIN_SEEN_FRAMES", "decode_states", "limb_contacts"]

#: A contact needs this many frames in which the limb was seen.
MIN_SEEN_FRAMES = 3


def decode_states(t: np.ndarray, features: np.ndarray, weights: np.ndarray, model: ContactModel) -> np.ndarray:
    """Most likely state (N,) of one limb (0 on, 1 moving) from its ``features`` / ``weights`` (N, F)
    in the model's feature order."""
    log_a = log_transitions(frame_step(t), model.mean_on_s, model.mean_moving_s)
    return viterbi(model.log_emissions(features, weights), log_a)


def _on_one_spot(points: np.ndarray, sure: np.ndarray, radius_m: float) -> bool:
    """Whether half the ``sure`` (K,) of ``points`` (K, 3) or more lie within ``radius_m`` of their median."""
    p = points[sure & np.isfinite(points).all(axis=1)]
    if len(p) < MIN_SEEN_FRAMES:
        return True  # too few sure points to tell
    return float(np.median(np.linalg.norm(p - np.median(p, axis=0), axis=1))) <= radius_m


def limb_contacts(limb: int, t: np.ndarray, states: np.ndarray, seen: np.ndarray, points: np.ndarray,
                  confidence: np.ndarray, min_visibility: float, radius_m: float = np.inf,
                  max_gap: int | None = None) -> list[Interval]:  # fmt: skip
    """Contacts of ``limb`` from its state path (N,), trimmed to its ``seen`` (N,) frames; each at the
    median of its raw ``points`` (N, 3) m where the pose model saw it (``sure_position``), else of its
    seen points."""
    out = []
    for a, b in runs_of(states == ON):
        idx = a + np.flatnonzero(seen[a : b + 1])
        cuts = np.flatnonzero(np.diff(idx) > max_gap) + 1 if max_gap is not None and len(idx) else []
        pieces = _contacts_of_pieces(limb, t, np.split(idx, cuts), points, confidence, min_visibility, radius_m)
        out += _same_spot_joined(pieces, points, confidence, min_visibility, radius_m)
    return _short_returns_joined(out, points, confidence, min_visibility, radius_m, max_gap)


def _short_returns_joined(contacts: list[Interval], points: np.ndarray, confidence: np.ndarray, min_visibility: float,
                          radius_m: float, max_gap: int | None) -> list[Interval]:  # fmt: skip
    """Successive ``contacts`` of one limb joined where the decoded move between them lasts at most
    ``max_gap`` frames (a mean move) and ends on the spot it left (positions within ``radius_m``, a
    hold's size): a move goes somewhere. What the chain took for one is the pose point leaving the
    resting limb for a few frames and coming back (``cypher.mp4``: hands behind the hair and back,
    the right hand's point 30 cm off for 2-3 frames at a time; this join removes 4 of the right
    hand's 9 false events and 4 of the left hand's 8, held out)."""
    if max_gap is None:
        return contacts
    joined: list[Interval] = []
    for contact in contacts:
        if joined and contact.first - joined[-1].last - 1 <= max_gap:
            pair = _same_spot_joined([joined[-1], contact], points, confidence, min_visibility, radius_m)
            if len(pair) == 1:
                joined[-1] = pair[0]
                continue
        joined.append(contact)
    return joined


def _same_spot_joined(pieces: list[Interval], points: np.ndarray, confidence: np.ndarray, min_visibility: float,
                      radius_m: float) -> list[Interval]:  # fmt: skip
    """Successive ``pieces`` of one *on* run joined where the limb reappears on the spot it was
    hidden on (positions within ``radius_m``): the chain kept it on, and the limb is seen on the
    same hold at both ends, so no move went unseen (MoonBoard: a hand behind the hip)."""
    joined: list[Interval] = []
    for piece in pieces:
        if joined and np.linalg.norm(joined[-1].position - piece.position) <= radius_m:
            before = joined.pop()
            frames = slice(before.first, piece.last + 1)
            position = sure_position(points[frames], confidence[frames], min_visibility)
            piece = Interval(piece.limb, before.first, piece.last, before.t_start, piece.t_end,
                             (before.position + piece.position) / 2 if position is None else position)  # fmt: skip
        joined.append(piece)
    return joined


def _contacts_of_pieces(limb: int, t: np.ndarray, pieces: list[np.ndarray], points: np.ndarray,
                        confidence: np.ndarray, min_visibility: float, radius_m: float) -> list[Interval]:  # fmt: skip
    out = []
    for idx in pieces:
        if len(idx) < MIN_SEEN_FRAMES:
            continue
        first, last = int(idx[0]), int(idx[-1])
        frames = slice(first, last + 1)
        if not _on_one_spot(points[frames], confidence[frames] >= min_visibility, radius_m):
            continue
        position = sure_position(points[frames], confidence[frames], min_visibility)
        if position is None:
            position = np.nanmedian(points[idx], axis=0)
        if np.isfinite(position).all():
            out.append(Interval(limb, first, last, float(t[first]), float(t[last]), position))
    return out
