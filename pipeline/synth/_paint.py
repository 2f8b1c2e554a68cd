"""What every synthetic wall texture is painted with: fractal noise, ArUco markers, pasted tiles.

A texture is an image of the wall plane; ``texel_H_plane`` (3, 3) maps wall-plane (u, v) m to
texel (x, y) (pixel centres at integers).
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np

from pipeline.errors import ConfigError

__all__ = ["fbm", "paint_aruco", "paste_tile"]


def fbm(rng: np.random.Generator, h: int, w: int, *, cells: Sequence[int], decay: float) -> np.ndarray:
    """Fractal noise (h, w) float32 in [0, 1]: uniform grids of ``cells[k]`` cells along the longer
    side, bicubic-upsampled, weighted ``decay**k``, summed and normalised."""
    out = np.zeros((h, w), np.float32)
    longer = max(h, w)
    for octave, n in enumerate(cells):
        small = rng.random((max(2, n * h // longer), max(2, n * w // longer))).astype(np.float32)
        out += cv2.resize(small, (w, h), interpolation=cv2.INTER_CUBIC) * decay**octave
    return (out - out.min()) / max(float(out.max() - out.min()), 1e-6)


def paint_aruco(
    image: np.ndarray, texel_H_plane: np.ndarray, marker_id: int, corners_uv: np.ndarray, *,
    size_m: float, ppm: float, dictionary: str,
) -> None:  # fmt: skip
    """Paint ArUco marker ``marker_id`` with a white quiet zone (a quarter side wide) in place.

    ``corners_uv`` (4, 2) m are the marker's corners in ArUco order (TL, TR, BR, BL) on the wall;
    ``size_m`` its side, ``ppm`` the texture's texels per metre.
    """
    if not hasattr(cv2.aruco, dictionary):
        raise ConfigError(f"unknown ArUco dictionary {dictionary!r} (a cv2.aruco name such as 'DICT_4X4_50')")
    dic = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, dictionary))
    cells = dic.markerSize + 2  # whole pixels per bit cell, else generateImageMarker makes the cells uneven
    side = cells * max(2, round(size_m * ppm / cells))
    tile = cv2.aruco.generateImageMarker(dic, marker_id, side)
    border = side // 4
    tile = cv2.copyMakeBorder(tile, border, border, border, border, cv2.BORDER_CONSTANT, value=255)
    src = np.array([[0, 0], [side, 0], [side, side], [0, side]], np.float32) + border - 0.5
    paste_tile(image, texel_H_plane, tile, src, corners_uv)


def paste_tile(image: np.ndarray, texel_H_plane: np.ndarray, tile: np.ndarray, src: np.ndarray,
               uv: np.ndarray) -> None:  # fmt: skip
    """Warp the grey ``tile`` (points ``src`` (4, 2), px) onto ``image`` at the wall points ``uv`` (4, 2), m."""
    dst = (np.hstack([uv, np.ones((4, 1))]) @ texel_H_plane.T)[:, :2].astype(np.float32)
    M = cv2.getPerspectiveTransform(np.asarray(src, np.float32), dst)
    h, w = image.shape[:2]
    warped = cv2.warpPerspective(tile, M, (w, h), flags=cv2.INTER_AREA, borderValue=0)
    area = cv2.warpPerspective(np.full_like(tile, 255), M, (w, h), flags=cv2.INTER_NEAREST, borderValue=0) > 0
    image[area] = warped[area, None] if image.ndim == 3 else warped[area]
