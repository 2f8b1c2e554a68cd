"""Typed access to a ``pose2d`` artefact for downstream stages."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.cache import Artefact
from pipeline.errors import ArtefactError
from pipeline.pose2d._stage import POSE2D_NPZ

__all__ = ["Pose2D", "load_pose2d"]

_SHAPES = {
    "t": ("N",),
    "landmarks": ("N", 33, 3),
    "landmarks_raw": ("N", 33, 3),
    "landmark_presence": ("N", 33),
    "world_landmarks": ("N", 33, 3),
    "visible": ("N", 33),
    "limbs": ("N", 4, 3),
    "detected": ("N",),
    "redetected": ("N",),
    "pose_score": ("N",),
    "roi": ("N", 5),
    "image_size": (2,),
}


@dataclass(frozen=True)
class Pose2D:
    """The climber's 2D pose over a clip; arrays as documented in :mod:`pipeline.pose2d._stage`.

    Attributes
    ----------
    t : (N,) s.  landmarks, landmarks_raw : (N, 33, 3) [x_px, y_px, conf].
    landmark_presence : (N, 33).  world_landmarks : (N, 33, 3) m.  visible : (N, 33) bool.
    limbs : (N, 4, 3) [x_px, y_px, conf], RF, LF, RH, LH.  detected, redetected : (N,) bool.
    pose_score : (N,).  roi : (N, 5) [cx, cy, w, h, rotation_rad].  width, height : px.
    """

    t: np.ndarray
    landmarks: np.ndarray
    landmarks_raw: np.ndarray
    landmark_presence: np.ndarray
    world_landmarks: np.ndarray
    visible: np.ndarray
    limbs: np.ndarray
    detected: np.ndarray
    redetected: np.ndarray
    pose_score: np.ndarray
    roi: np.ndarray
    width: int
    height: int

    @property
    def frames(self) -> int:
        return len(self.t)


def _check(name: str, arr: np.ndarray, n: int, where: str) -> None:
    want = tuple(n if s == "N" else s for s in _SHAPES[name])
    if arr.shape != want:
        raise ArtefactError(f"{where}: array {name!r} has shape {arr.shape}, expected {want}; re-run pose2d")


def load_pose2d(artefact: Artefact) -> Pose2D:
    """Read ``pose2d.npz`` of a ``pose2d`` artefact; a missing or misshapen array is an ArtefactError."""
    path = artefact.file(POSE2D_NPZ)
    with np.load(path, allow_pickle=False) as data:
        missing = sorted(set(_SHAPES) - set(data.files))
        if missing:
            raise ArtefactError(f"{path}: arrays {missing} are missing; re-run pose2d")
        arrays = {k: data[k] for k in _SHAPES}
    for name, arr in arrays.items():
        _check(name, arr, len(arrays["t"]), str(path))
    width, height = (int(v) for v in arrays.pop("image_size"))
    return Pose2D(**arrays, width=width, height=height)
