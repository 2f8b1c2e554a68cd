"""One contact of one limb, and where it was: the type every step of the stage passes on."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Interval", "frame_step", "runs_of", "sure_position"]


@dataclass(frozen=True)
class Interval:
    """One contact of one limb: frames ``first..last`` inclusive, times in s, position (3,) m."""

    limb: int
    first: int
    last: int
    t_start: float
    t_end: float
    position: np.ndarray

    def __post_init__(self) -> None:
        if self.last < self.first or self.t_end < self.t_start:
            raise ValueError(f"contacts: interval of limb {self.limb} ends before it starts "
                             f"(frames {self.first}..{self.last}, {self.t_start:.4f}..{self.t_end:.4f} s)")  # fmt: skip


def frame_step(t: np.ndarray) -> float:
    """The clip's typical frame interval (s): the median step of ``t`` (1 for fewer than 2 frames)."""
    return float(np.median(np.diff(t))) if len(t) > 1 else 1.0


def sure_position(points: np.ndarray, confidence: np.ndarray, min_visibility: float) -> np.ndarray | None:
    """Position (3,) of a contact from its raw points (K, 3) in the frames where the pose model saw
    the limb: the per-axis median over the frames whose ``confidence`` (K,, BlazePose's visibility)
    is at least ``min_visibility``; None with fewer than 3 such frames. An occluded limb's point
    wanders while its visibility drops (the MoonBoard's right hand behind the hip: within 3 cm of
    its hold at 0.6-0.7, 10-18 cm above it at 0.15-0.4)."""
    seen = np.isfinite(points).all(axis=1) & (confidence >= min_visibility)
    return np.median(points[seen], axis=0) if np.count_nonzero(seen) >= 3 else None


def runs_of(mask: np.ndarray) -> list[tuple[int, int]]:
    """``(first, last)`` frames (inclusive) of each run of True in ``mask`` (N,)."""
    padded = np.concatenate([[False], np.asarray(mask, bool), [False]])
    edges = np.flatnonzero(np.diff(padded.astype(int)))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2], strict=True)]
