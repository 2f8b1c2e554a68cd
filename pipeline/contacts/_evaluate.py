"""Scoring detected contacts against ground truth or hand labels (issue 7: contact-set sequences,
hold positions, contact times, per-frame agreement).

Detected holds are named after the nearest truth hold (or grid hole) within ``radius_m``; a hold
with none that near keeps no name (``None``), so it can never count as right.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

__all__ = ["SetScore", "label_agreement", "name_holds", "score_sets", "set_edit_distance"]

SetScore = dict[str, object]


def name_holds(xyz: np.ndarray, names: Sequence[str], truth_xyz: np.ndarray, *, radius_m: float) -> list[str | None]:
    """Name each detected hold (H, 3) m after the nearest of ``truth_xyz`` (T, 3) m, or None beyond ``radius_m``."""
    xyz, truth_xyz = np.asarray(xyz, float).reshape(-1, 3), np.asarray(truth_xyz, float).reshape(-1, 3)
    if len(names) != len(truth_xyz):
        raise ValueError(f"{len(names)} names for {len(truth_xyz)} truth holds")
    if not len(truth_xyz):
        return [None] * len(xyz)
    d = np.linalg.norm(xyz[:, None, :] - truth_xyz[None, :, :], axis=2)
    nearest = d.argmin(axis=1)
    return [names[k] if d[i, k] <= radius_m else None for i, k in enumerate(nearest)]


def set_edit_distance(a: Sequence[tuple], b: Sequence[tuple]) -> tuple[int, list[tuple[int | None, int | None]]]:
    """Levenshtein distance between two sequences of contact sets (each compared whole), and the
    alignment: pairs ``(i, j)`` of matched or substituted items, ``(i, None)`` / ``(None, j)`` for
    deletions / insertions.
    """
    n, m = len(a), len(b)
    d = np.zeros((n + 1, m + 1), int)
    d[:, 0], d[0, :] = np.arange(n + 1), np.arange(m + 1)
    for i in range(1, n + 1):
        for j in range(1, m + 1):
            d[i, j] = min(d[i - 1, j] + 1, d[i, j - 1] + 1, d[i - 1, j - 1] + (a[i - 1] != b[j - 1]))
    return int(d[n, m]), _backtrace(d, a, b)


def _backtrace(d: np.ndarray, a: Sequence[tuple], b: Sequence[tuple]) -> list[tuple[int | None, int | None]]:
    i, j, path = len(a), len(b), []
    while i or j:
        if i and j and d[i, j] == d[i - 1, j - 1] + (a[i - 1] != b[j - 1]):
            i, j = i - 1, j - 1
            path.append((i, j))
        elif i and d[i, j] == d[i - 1, j] + 1:
            i -= 1
            path.append((i, None))
        else:
            j -= 1
            path.append((None, j))
    return path[::-1]


def score_sets(
    detected: Sequence[tuple[tuple, float, float]], truth: Sequence[tuple[tuple, float, float]], *, fps: float
) -> SetScore:
    """Compare detected sets with truth sets, each ``(holds per limb, t_start s, t_end s)``.

    Returns the edit distance, the fraction of truth sets matched exactly (same holds, aligned by
    the edit distance), and the start / end time errors of those sets in frames.
    """
    distance, path = set_edit_distance([s[0] for s in detected], [s[0] for s in truth])
    exact = [(i, j) for i, j in path if i is not None and j is not None and detected[i][0] == truth[j][0]]
    dt = np.array([[detected[i][1] - truth[j][1], detected[i][2] - truth[j][2]] for i, j in exact]).reshape(-1, 2)
    frames = np.abs(dt) * fps
    return {
        "truth_sets": len(truth), "detected_sets": len(detected), "edit_distance": distance,
        "exact_fraction": len(exact) / len(truth) if truth else float("nan"),
        "start_error_frames_max": float(frames[:, 0].max()) if len(frames) else float("nan"),
        "end_error_frames_max": float(frames[:, 1].max()) if len(frames) else float("nan"),
        "time_error_frames_median": float(np.median(frames)) if len(frames) else float("nan"),
        "times_within_2_frames": float(np.mean(frames <= 2.0 + 1e-6)) if len(frames) else float("nan"),
    }  # fmt: skip


def label_agreement(
    detected: Mapping[int, Sequence[str | None]], labels: Mapping[int, Sequence[str | None]], limbs: Sequence[str]
) -> SetScore:
    """Per-frame agreement with hand labels: ``labels[frame]`` holds one hold name per limb, ``""``
    for no contact and ``None`` for unknown (not scored); ``detected[frame]`` likewise (``""`` none).
    """
    hits = {limb: [] for limb in limbs}
    for frame, row in labels.items():
        for j, limb in enumerate(limbs):
            if row[j] is not None:
                hits[limb].append((detected[frame][j] or "") == row[j])
    total = [h for v in hits.values() for h in v]
    return {
        "labels": len(total), "agreement": float(np.mean(total)) if total else float("nan"),
        "per_limb": {k: {"labels": len(v), "agreement": float(np.mean(v)) if v else float("nan")}
                     for k, v in hits.items()},
    }  # fmt: skip
