"""Reading contact labels made by eye (``fixtures/labels/*_intervals.csv``) as per-frame states.

A file has one row per on-hold interval of a limb: ``limb, hold, first_frame, first_unc,
last_frame, last_unc`` (frames inclusive, uncertainties in frames). ``hold`` is a hold's id, or
``floor`` (standing on the ground) or ``unknown`` (the labeller could not tell): both unscored.
Frames of a limb that no row covers are off the wall (moving, in the air).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

__all__ = ["UNSCORED_HOLDS", "read_interval_labels", "read_interval_rows"]

UNSCORED_HOLDS = ("floor", "unknown")
LIMBS = ("RF", "LF", "RH", "LH")


def read_interval_rows(path: Path, n_frames: int) -> list[dict]:
    """The labelled intervals of a clip, checked: per row ``limb`` (index into ``LIMBS``), ``hold``
    (its id, ``floor`` or ``unknown``), ``first``, ``last`` (frames, inclusive).

    Raises
    ------
    ValueError
        A row names an unknown limb, runs backwards or outside the clip, or overlaps another.
    """
    rows = []
    covered = np.zeros((n_frames, 4), bool)
    with open(path, newline="") as f:
        for line, row in enumerate(csv.DictReader(f), start=2):
            limb, first, last = row["limb"].strip(), int(row["first_frame"]), int(row["last_frame"])
            if limb not in LIMBS or not 0 <= first <= last < n_frames:
                raise ValueError(f"{path}:{line}: bad row {row} (limb one of {LIMBS}, 0 <= first <= last < {n_frames})")
            j = LIMBS.index(limb)
            if covered[first : last + 1, j].any():
                raise ValueError(f"{path}:{line}: {limb} frames {first}..{last} overlap an earlier row")
            covered[first : last + 1, j] = True
            rows.append({"limb": j, "hold": row["hold"].strip(), "first": first, "last": last})
    return rows


def read_interval_labels(path: Path, n_frames: int) -> np.ndarray:
    """States (N, 4) int of the labelled clip: 1 on a hold, 0 off, −1 unscored (floor, unknown).

    Raises
    ------
    ValueError
        As :func:`read_interval_rows`.
    """
    states = np.zeros((n_frames, 4), int)
    for r in read_interval_rows(path, n_frames):
        states[r["first"] : r["last"] + 1, r["limb"]] = -1 if r["hold"] in UNSCORED_HOLDS else 1
    return states
