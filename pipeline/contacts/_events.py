"""Scoring per-limb contact events and on/off support against labels (issue 15).

A limb's state per frame is 1 on a hold, 0 off (moving, in the air) or −1 unknown (not scored:
hidden, on the floor). An *event* is a landing (the first frame of an on run, unless it is the
clip's first frame) or a release (the last frame of an on run, unless it is the clip's last);
events next to an unknown frame are not scored, since the label cannot tell when they were.
Detected and labelled events of the same limb and kind are matched one to one (the assignment
that minimises the total timing error, Hungarian), a pair counting only within ``tolerance``
frames.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = [
    "boundary_profile",
    "event_errors",
    "events_of",
    "match_events",
    "score_limbs",
    "signed_timing_errors",
    "support_agreement",
]


def events_of(on: np.ndarray) -> dict[str, np.ndarray]:
    """``{"landing": frames, "release": frames}`` of a state path (N,) (1 on, 0 off, −1 unknown)."""
    on = np.asarray(on, int)
    n = len(on)
    landing, release = [], []
    for k in range(n):
        if on[k] != 1:
            continue
        if k > 0 and on[k - 1] == 0:
            landing.append(k)
        if k < n - 1 and on[k + 1] == 0:
            release.append(k)
    return {"landing": np.array(landing, int), "release": np.array(release, int)}


def match_events(detected: np.ndarray, truth: np.ndarray, tolerance: int) -> list[tuple[int, int]]:
    """One-to-one pairs ``(detected frame, truth frame)`` within ``tolerance`` frames."""
    if not len(detected) or not len(truth):
        return []
    cost = np.abs(np.asarray(detected)[:, None] - np.asarray(truth)[None, :]).astype(float)
    big = 1e6
    rows, cols = linear_sum_assignment(np.where(cost <= tolerance, cost, big))
    return [(int(detected[r]), int(truth[c])) for r, c in zip(rows, cols, strict=True) if cost[r, c] <= tolerance]


def support_agreement(detected_on: np.ndarray, label: np.ndarray) -> tuple[float, int]:
    """Share of the labelled frames (``label`` 0 or 1) where the detection (bool) agrees, and their count."""
    known = np.asarray(label) >= 0
    if not known.any():
        return float("nan"), 0
    return float(np.mean(np.asarray(detected_on, bool)[known] == (np.asarray(label)[known] == 1))), int(known.sum())


def _f1(tp: int, n_det: int, n_truth: int) -> dict:
    p = tp / n_det if n_det else float("nan")
    r = tp / n_truth if n_truth else float("nan")
    f1 = 2 * tp / (n_det + n_truth) if n_det + n_truth else float("nan")
    return {"precision": p, "recall": r, "f1": f1, "matched": tp, "detected": n_det, "labelled": n_truth}


def score_limbs(detected_on: np.ndarray, labels: np.ndarray, limbs: Sequence[str], *, tolerance: int = 3) -> dict:
    """Per limb and over all: event precision / recall / F1 within ``tolerance`` frames, the median
    timing error of the matched events (frames), and the support agreement.

    ``detected_on`` (N, L) bool, ``labels`` (N, L) int (1 on, 0 off, −1 unknown). Detected events
    in frames the labels leave unknown are not counted.
    """
    out, totals, errors_all, agree = {}, np.zeros(3, int), [], []
    for j, limb in enumerate(limbs):
        lab = np.asarray(labels[:, j], int)
        det = np.where(lab >= 0, np.asarray(detected_on[:, j], int), -1)  # unknown frames: no event either side
        det_ev, lab_ev = events_of(det), events_of(lab)
        tp, n_det, n_lab, errors = 0, 0, 0, []
        for kind in ("landing", "release"):
            pairs = match_events(det_ev[kind], lab_ev[kind], tolerance)
            tp, n_det, n_lab = tp + len(pairs), n_det + len(det_ev[kind]), n_lab + len(lab_ev[kind])
            errors += [d - t for d, t in pairs]
        share, frames = support_agreement(detected_on[:, j], lab)
        out[limb] = {**_f1(tp, n_det, n_lab), "timing_error_frames_median": float(np.median(np.abs(errors)))
                     if errors else float("nan"), "support_agreement": share, "support_frames": frames}  # fmt: skip
        totals += (tp, n_det, n_lab)
        errors_all += errors
        agree.append((share * frames, frames))
    known = sum(f for _, f in agree)
    out["all"] = {**_f1(*totals.tolist()), "timing_error_frames_median": float(np.median(np.abs(errors_all)))
                  if errors_all else float("nan"),
                  "support_agreement": sum(a for a, _ in agree) / known if known else float("nan"),
                  "support_frames": known}  # fmt: skip
    return out


def _run_around(on: np.ndarray, k: int) -> tuple[int, int]:
    """First and last frame of the run of ``on[k]``'s value around frame ``k``."""
    a, b = k, k
    while a > 0 and on[a - 1] == on[k]:
        a -= 1
    while b < len(on) - 1 and on[b + 1] == on[k]:
        b += 1
    return a, b


def event_errors(detected: np.ndarray, labels: np.ndarray, confidence: np.ndarray, *, tolerance: int = 3) -> dict:
    """Why one limb's events are wrong (``scripts/contact_errors.py``): ``detected`` (N,) bool,
    ``labels`` (N,) (1 on, 0 off, −1 unknown), ``confidence`` (N,) the pose model's visibility.

    Each missed labelled event gets its contact's length, the mean visibility within
    ``tolerance`` frames and a cause: ``contact missed`` (the detection is on in under 30 % of the
    labelled contact), ``moves merged`` (on in over 70 % of the labelled move beside the event),
    ``off by N`` (the nearest detected event of its kind within 10 frames), else ``other``. Each
    false event gets whether the labels have the limb on there (a contact broken in pieces)."""
    det = np.where(labels >= 0, detected.astype(int), -1)
    found, truth = events_of(det), events_of(labels)
    visibility = lambda k: round(float(np.mean(confidence[max(0, k - tolerance) : k + tolerance + 1])), 2)  # noqa: E731
    missed, false = [], []
    for kind in ("landing", "release"):
        pairs = match_events(found[kind], truth[kind], tolerance)
        for k in sorted(set(truth[kind].tolist()) - {t for _, t in pairs}):
            a, b = _run_around(labels == 1, k)
            gap_a, gap_b = _run_around(labels == 0, a - 1) if kind == "landing" else _run_around(labels == 0, b + 1)
            near = [int(d) for d in found[kind] if abs(d - k) <= 10]
            if detected[a : b + 1].mean() < 0.3:
                cause = "contact missed"
            elif detected[gap_a : gap_b + 1].mean() > 0.7:
                cause = "moves merged"
            else:
                cause = f"off by {min(abs(d - k) for d in near)}" if near else "other"
            missed.append({"kind": kind, "frame": k, "contact_frames": b - a + 1, "visibility": visibility(k),
                           "cause": cause})  # fmt: skip
        for k in sorted(set(found[kind].tolist()) - {d for d, _ in pairs}):
            false.append({"kind": kind, "frame": k, "inside_labelled_contact": bool(labels[k] == 1),
                          "visibility": visibility(k)})  # fmt: skip
    return {"labelled": int(sum(len(v) for v in truth.values())), "detected": int(sum(len(v) for v in found.values())),
            "missed": missed, "false": false}  # fmt: skip


def signed_timing_errors(detected_on: np.ndarray, labels: np.ndarray, *, within: int = 10) -> dict[str, list[int]]:
    """Detected minus labelled frame of every event matched one to one within ``within`` frames,
    per kind, over the limbs of ``detected_on`` (N, L) bool and ``labels`` (N, L): a landing found
    late and a release found early are both a contact shortened."""
    out: dict[str, list[int]] = {"landing": [], "release": []}
    for j in range(labels.shape[1]):
        lab = np.asarray(labels[:, j], int)
        found, truth = events_of(np.where(lab >= 0, detected_on[:, j].astype(int), -1)), events_of(lab)
        for kind, errors in out.items():
            errors += [d - t for d, t in match_events(found[kind], truth[kind], within)]
    return out


def boundary_profile(says_on: np.ndarray, labels: np.ndarray, *, radius: int = 6) -> dict[str, dict]:
    """How a per-frame on/off signal ``says_on`` (N, L) (1 on, 0 off, NaN unknown: a feature's
    verdict, the decoded state)
    sits around the labelled events of ``labels`` (N, L): per kind, the share of events at each
    offset ``-radius..radius`` frames (0: the labelled landing or release) at which it says *on*,
    over the events whose ±``radius`` frames are all labelled (on or off), where it is known.
    Aligned with the labels, it steps from 0 to 1 at a landing's offset 0 and from 1 to 0 just
    after a release's."""
    out = {}
    for kind in ("landing", "release"):
        rows = []
        for j in range(labels.shape[1]):
            lab = np.asarray(labels[:, j], int)
            for k in events_of(lab)[kind]:
                if k - radius >= 0 and k + radius < len(lab) and (lab[k - radius : k + radius + 1] >= 0).all():
                    rows.append(np.asarray(says_on[k - radius : k + radius + 1, j], float))
        with warnings.catch_warnings():  # an offset at which the signal is never known stays NaN
            warnings.simplefilter("ignore", RuntimeWarning)
            share = np.nanmean(rows, axis=0) if rows else np.full(2 * radius + 1, np.nan)
        out[kind] = {"events": len(rows), "offsets": list(range(-radius, radius + 1)),
                     "share_on": [round(float(v), 2) for v in share]}  # fmt: skip
    return out
