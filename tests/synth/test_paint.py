"""The shared painters: fractal noise, ArUco markers (even bit cells, exact corners), pasted tiles."""

from __future__ import annotations

import cv2
import numpy as np
import pytest

from pipeline.errors import ConfigError
from pipeline.synth import fbm, paint_aruco, paste_tile

CORNERS_UV = np.array([[0.7, 1.3], [1.3, 1.3], [1.3, 0.7], [0.7, 0.7]])  # TL, TR, BR, BL of a 0.6 m marker


def _texel_H_plane(ppm: float, height_m: float = 2.0) -> np.ndarray:  # noqa: N802
    return np.array([[ppm, 0, -0.5], [0, -ppm, height_m * ppm - 0.5], [0, 0, 1.0]])


def test_fbm_is_normalised_deterministic_noise():
    a = fbm(np.random.default_rng(3), 60, 90, cells=(3, 12), decay=0.6)
    assert a.shape == (60, 90) and a.dtype == np.float32 and a.min() == 0.0 and a.max() == 1.0
    np.testing.assert_array_equal(a, fbm(np.random.default_rng(3), 60, 90, cells=(3, 12), decay=0.6))
    flat = fbm(np.random.default_rng(3), 4, 4, cells=(), decay=0.6)  # nothing summed: no division by zero
    assert np.isfinite(flat).all()


@pytest.mark.parametrize("ppm", [100.0, 107.0, 133.0])
def test_aruco_marker_has_even_cells_at_its_corners(ppm):
    H = _texel_H_plane(ppm)
    image = np.full((round(2 * ppm), round(2 * ppm), 3), 128, np.uint8)
    paint_aruco(image, H, 5, CORNERS_UV, size_m=0.6, ppm=ppm, dictionary="DICT_4X4_50")
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
    found, ids, _ = cv2.aruco.ArucoDetector(dictionary).detectMarkers(image)
    want = (np.column_stack([CORNERS_UV, np.ones(4)]) @ H.T)[:, :2]
    assert ids is not None and ids.ravel().tolist() == [5]
    assert np.abs(found[0][0] - want).max() < 1.0
    cell = 0.6 * ppm / 6  # 4 x 4 bits and a black border: 6 cells a side, each of one colour inside
    for i in range(6):
        for j in range(6):
            x0, y0 = want[0] + np.array([j, i]) * cell
            inside = image[int(np.ceil(y0 + 1)) : int(y0 + cell - 1), int(np.ceil(x0 + 1)) : int(x0 + cell - 1)]
            assert inside.std() == 0.0, (i, j)
    assert (image[int(want[0, 1]) - 3, int(want[0, 0]) : int(want[1, 0])] == 255).all()  # the white quiet zone


def test_unknown_dictionary_is_a_config_error():
    with pytest.raises(ConfigError, match="unknown ArUco dictionary 'DICT_NOPE'"):
        paint_aruco(np.zeros((10, 10, 3), np.uint8), _texel_H_plane(5.0), 0, CORNERS_UV, size_m=0.6, ppm=5.0,
                    dictionary="DICT_NOPE")  # fmt: skip


def test_paste_tile_lands_on_its_wall_points():
    image = np.zeros((200, 200), np.uint8)
    tile = np.full((10, 10), 200, np.uint8)
    src = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], np.float32) - 0.5
    paste_tile(image, _texel_H_plane(100.0), tile, src, CORNERS_UV)
    ys, xs = np.nonzero(image)
    assert (xs.min(), xs.max(), ys.min(), ys.max()) == (70, 129, 70, 129)  # texels of u, v in [0.7, 1.3] m
    assert (image[74:126, 74:126] == 200).all()  # inside: the tile's value (its rim blends with the border)
