"""Reference correspondences (pixel <-> wall plane) per frame: hand-given points and ArUco markers."""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from pipeline.errors import ConfigError
from pipeline.wall._config import CharucoConfig, MarkerConfig, MarkersConfig, WallConfig
from pipeline.wall._geometry import hole_uv
from pipeline.wall._marker_refine import MarkerTemplate

__all__ = [
    "CharucoDetector",
    "Correspondences",
    "MarkerDetector",
    "charuco_board",
    "charuco_corners_uv",
    "marker_corners_uv",
    "point_references",
    "resolve_frame",
]

# frame index -> (pixels (n, 2), wall-plane coordinates (n, 2) m)
Correspondences = dict[int, tuple[np.ndarray, np.ndarray]]


def resolve_frame(key: int | str, timestamps_s: Sequence[float]) -> int:
    """Frame index of a ``pixels`` key: an index as is, ``"12.5s"`` -> the frame nearest 12.5 s."""
    n = len(timestamps_s)
    index = key if isinstance(key, int) else int(np.argmin(np.abs(np.asarray(timestamps_s) - float(key[:-1]))))
    if not 0 <= index < n:
        raise ConfigError(f"wall.yaml: references.points pixels key {key!r} is outside the clip's frames 0..{n - 1}")
    return index


def point_references(config: WallConfig, timestamps_s: Sequence[float],
                     image_size: tuple[int, int] | None = None) -> Correspondences:  # fmt: skip
    """The hand-given reference points of ``config``, grouped by the frame they were read in.

    Raises
    ------
    ConfigError
        A pixel outside the ``image_size`` (width, height) frame: it was read off another video,
        or its x and y are swapped.
    """
    grouped: dict[int, list[tuple[tuple[float, float], np.ndarray]]] = {}
    for point in config.references.points:
        uv = np.asarray(point.wall_uv_m, float) if point.hole is None else hole_uv(config.grid, point.hole)
        uv = uv + np.asarray(point.offset_uv_m)
        for key, pixel in point.pixels.items():
            if image_size is not None and not (0 <= pixel[0] <= image_size[0] and 0 <= pixel[1] <= image_size[1]):
                raise ConfigError(
                    f"wall.yaml: references.points {point.name!r} pixel {tuple(pixel)} (frame {key!r}) is outside "
                    f"the {image_size[0]}x{image_size[1]} frame; read it off this clip's frames (climbtime wall "
                    "frame VIDEO --at T --out frame.png shows a pixel grid) as x (right) and y (down)"
                )
            grouped.setdefault(resolve_frame(key, timestamps_s), []).append((pixel, uv))
    return {f: (np.array([p for p, _ in rows], float), np.array([uv for _, uv in rows])) for f, rows in grouped.items()}


def marker_corners_uv(marker: MarkerConfig) -> np.ndarray:
    """Wall-plane coordinates (4, 2) m of a marker's corners in ArUco order (TL, TR, BR, BL).

    Seen upright on the wall (v up), top-left is ``centre + (-s/2, +s/2)``; the square is then
    rotated by ``rotation_deg`` counter-clockwise about its centre.
    """
    h = marker.size_m / 2.0
    local = np.array([[-h, h], [h, h], [h, -h], [-h, -h]])
    a = np.radians(marker.rotation_deg)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return local @ rot.T + np.asarray(marker.centre_uv_m, float)


class MarkerDetector:
    """Detects the configured ArUco markers in images (cv2.aruco.ArucoDetector).

    Corners are found by ArUco (sub-pixel corner refinement), then refined by aligning the
    marker's known image to the frame (:class:`~pipeline.wall._marker_refine.MarkerTemplate`).
    """

    def __init__(self, markers: MarkersConfig) -> None:
        dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, markers.dictionary))
        params = cv2.aruco.DetectorParameters()
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        self._detector = cv2.aruco.ArucoDetector(dictionary, params)
        self._template = MarkerTemplate(dictionary)
        self._uv = {m.id: marker_corners_uv(m) for m in markers.items}

    def __call__(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels (4k, 2) and wall-plane coords (4k, 2) of the k known markers found in ``image``."""
        gray = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        corners, ids, _ = self._detector.detectMarkers(gray)
        ids = np.ravel(ids) if ids is not None else np.zeros(0, int)
        found = [
            (self._template.refine(gray, int(i), c.reshape(4, 2).astype(float)), self._uv[i])
            for c, i in zip(corners, ids, strict=True)
            if i in self._uv
        ]
        if not found:
            return np.zeros((0, 2)), np.zeros((0, 2))
        return np.vstack([c for c, _ in found]), np.vstack([uv for _, uv in found])


def charuco_board(config: CharucoConfig) -> cv2.aruco.CharucoBoard:
    """The OpenCV board of a :class:`CharucoConfig`."""
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, config.dictionary))
    return cv2.aruco.CharucoBoard(tuple(config.squares), config.square_m, config.marker_m, dictionary)


def charuco_corners_uv(config: CharucoConfig) -> np.ndarray:
    """Wall-plane coordinates (M, 2) m of the board's inner corners, in charuco id order."""
    xy = charuco_board(config).getChessboardCorners()[:, :2].astype(float)
    local = np.stack([xy[:, 0], -xy[:, 1]], axis=1)  # board y points down, wall v up
    a = np.radians(config.rotation_deg)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    return local @ rot.T + np.asarray(config.top_left_uv_m, float)


class CharucoDetector:
    """Detects the configured ChArUco board's inner corners in images (cv2.aruco.CharucoDetector)."""

    def __init__(self, config: CharucoConfig) -> None:
        self._detector = cv2.aruco.CharucoDetector(charuco_board(config))
        self._uv = charuco_corners_uv(config)

    def __call__(self, image: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixels (k, 2) and wall-plane coords (k, 2) of the board corners found in ``image``."""
        gray = image if image.ndim == 2 else cv2.cvtColor(image, cv2.COLOR_BGR2GRAY)
        corners, ids, _, _ = self._detector.detectBoard(gray)
        if ids is None or len(ids) < 4:
            return np.zeros((0, 2)), np.zeros((0, 2))
        return corners.reshape(-1, 2).astype(float), self._uv[ids.ravel()]
