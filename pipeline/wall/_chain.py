"""Chaining frame-to-frame homographies through keyframes, and re-anchoring on reference frames.

Every frame t is tied to the image of its *segment root* r (the first frame after a loss of
tracking) by ``root_H_image[t]``; it is matched against the current keyframe, not the previous
frame, so error only accumulates per keyframe hop (``depth``). A frame is then mapped to the wall
through the nearest (fewest hops) anchor a of its segment, a frame with its own reference fit:
``wall_H_image[t] = wall_H_image[a] @ inv(root_H_image[a]) @ root_H_image[t]``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.wall._config import TrackingConfig
from pipeline.wall._homography import HomographyFit
from pipeline.wall._tracking import Features, FeatureTracker

__all__ = ["ChainBuilder", "Track", "anchor_chain"]


@dataclass(frozen=True)
class Track:
    """Per-frame tracking result, N frames.

    root_H_image : (N, 3, 3) image t -> image of its segment root (NaN where untracked).
    segment : (N,) int, segment id (-1 where untracked).
    depth : (N,) int, keyframe hops from the root.
    inliers : (N,) int, RANSAC inliers of the frame's link (0 for a root).
    rmse_px : (N,) float, RMS residual of that link, px (0 for a root).
    key_frame : (N,) int, the frame the link was matched against (-1 for a root or untracked); the
        link itself is ``inv(root_H_image[key]) @ root_H_image[t]`` (image t -> image key). None
        for a track read back from ``mapping.npz`` (which keeps only root_H_image and segment).
    """

    root_H_image: np.ndarray  # noqa: N815
    segment: np.ndarray
    depth: np.ndarray
    inliers: np.ndarray
    rmse_px: np.ndarray
    key_frame: np.ndarray | None = None


@dataclass
class _Key:
    index: int
    features: Features
    root_H: np.ndarray  # noqa: N815
    depth: int


class ChainBuilder:
    """Feed frames in order with :meth:`push`; :meth:`result` gives the :class:`Track`."""

    def __init__(self, config: TrackingConfig, n_frames: int) -> None:
        self._tracker, self._config = FeatureTracker(config), config
        self._root_H = np.full((n_frames, 3, 3), np.nan)
        self._segment = np.full(n_frames, -1)
        self._depth = np.zeros(n_frames, int)
        self._inliers = np.zeros(n_frames, int)
        self._rmse = np.zeros(n_frames)
        self._key_frame = np.full(n_frames, -1)
        self._key: _Key | None = None
        self._prev: _Key | None = None
        self._segments = -1

    def push(self, index: int, image: np.ndarray, exclude: np.ndarray | None = None) -> HomographyFit | None:
        """Track frame ``index``; returns its link's fit (None when it starts a segment)."""
        features = self._tracker.detect(image, exclude)
        fit, key = self._link(features)
        if fit is None:
            self._start(index, features)
            return None
        new_key = fit.n_inliers < self._config.keyframe_ratio * len(key.features.points)
        if new_key and self._config.refine_keyframes:
            fit = self._tracker.refine(key.features, features, fit)
        root_H = key.root_H @ fit.H
        self._record(index, key.depth + 1, root_H, fit)
        self._key_frame[index] = key.index
        self._prev = _Key(index, features, root_H, key.depth + 1)
        if new_key:
            self._key = self._prev
        return fit

    def result(self) -> Track:
        return Track(self._root_H, self._segment, self._depth, self._inliers, self._rmse, self._key_frame)

    def _link(self, features: Features) -> tuple[HomographyFit | None, _Key | None]:
        for key in (self._key, self._prev):
            if key is not None:
                fit = self._tracker.match(key.features, features)
                if fit:
                    if key is self._prev:
                        self._key = key
                    return fit, key
        return None, None

    def _start(self, index: int, features: Features) -> None:
        self._segments += 1
        self._key = self._prev = _Key(index, features, np.eye(3), 0)
        self._root_H[index], self._segment[index] = np.eye(3), self._segments

    def _record(self, index: int, depth: int, root_H: np.ndarray, fit: HomographyFit) -> None:
        self._root_H[index], self._segment[index] = root_H / root_H[2, 2], self._segments
        self._depth[index], self._inliers[index], self._rmse[index] = depth, fit.n_inliers, fit.rmse_px


def anchor_chain(track: Track, anchors: dict[int, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """wall_H_image (N, 3, 3) through the nearest anchor of each frame's segment, and that anchor (N,).

    ``anchors`` maps anchor frames to their ``wall_H_image``. Frames with no anchor in their
    segment get NaN and anchor -1.
    """
    n = len(track.segment)
    wall_H, used = np.full((n, 3, 3), np.nan), np.full(n, -1)
    for t in range(n):
        a = _nearest_anchor(track, anchors, t)
        if a >= 0:
            H = anchors[a] @ np.linalg.inv(track.root_H_image[a]) @ track.root_H_image[t]
            wall_H[t], used[t] = H / H[2, 2], a
    return wall_H, used


def _nearest_anchor(track: Track, anchors: dict[int, np.ndarray], t: int) -> int:
    if track.segment[t] < 0:
        return -1
    same = [a for a in anchors if track.segment[a] == track.segment[t]]
    if not same:
        return -1
    return min(same, key=lambda a: (abs(int(track.depth[a]) - int(track.depth[t])), abs(a - t)))
