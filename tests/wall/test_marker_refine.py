"""Marker corners refined by aligning the marker's image (ECC), and bit-exact synthetic clips."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from wall_helpers import MARKERS, SIZE, exact_pixels, write_clip

from pipeline.synth import look_at_wall, make_wall_texture, render_view
from pipeline.wall._marker_refine import MarkerTemplate
from pipeline.wall._references import marker_corners_uv

DICTIONARY = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)


@pytest.fixture(scope="module")
def view():
    """An oblique view of the 5 test markers (25-35 px) with sensor noise, and its camera."""
    camera = look_at_wall([2.6, 1.2, 3.8], yaw_deg=15, pitch_deg=8, f_px=420, size=SIZE)
    image = render_view(make_wall_texture(4.0, 3.2, ppm=150, seed=1, markers=MARKERS), camera)
    noisy = np.clip(image + np.random.default_rng(0).normal(0, 2.0, image.shape), 0, 255).astype(np.uint8)
    return cv2.cvtColor(noisy, cv2.COLOR_BGR2GRAY), camera


@pytest.mark.parametrize("marker", [MARKERS[0], MARKERS[3], MARKERS[4]], ids=lambda m: f"id{m.id}")
def test_refined_corners_within_a_tenth_of_a_pixel(view, marker):
    gray, camera = view
    truth = exact_pixels(camera, marker_corners_uv(marker))
    start = truth + np.random.default_rng(marker.id).uniform(-0.8, 0.8, (4, 2))  # a rough detection
    refined = MarkerTemplate(DICTIONARY).refine(gray, marker.id, start)
    assert refined.shape == (4, 2)
    assert np.abs(refined - truth).max() < 0.1, f"{np.abs(refined - truth).max():.3f} px"


def test_refinement_beats_aruco_subpixel_corners(view):
    gray, camera = view
    params = cv2.aruco.DetectorParameters()
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    corners, ids, _ = cv2.aruco.ArucoDetector(DICTIONARY, params).detectMarkers(gray)
    template, uv = MarkerTemplate(DICTIONARY), {m.id: marker_corners_uv(m) for m in MARKERS}
    aruco, ours = [], []
    for c, i in zip(corners, np.ravel(ids), strict=True):
        truth = exact_pixels(camera, uv[int(i)])
        aruco.append(np.abs(c.reshape(4, 2) - truth).max())
        ours.append(np.abs(template.refine(gray, int(i), c.reshape(4, 2).astype(float)) - truth).max())
    assert len(ours) == 4  # the fifth marker is cut by the image edge
    assert max(ours) < 0.1 and max(ours) < 0.5 * max(aruco), f"ours {max(ours):.3f} px, aruco {max(aruco):.3f} px"


def test_refinement_keeps_the_detection_when_the_marker_is_not_there(view):
    gray, camera = view
    corners = exact_pixels(camera, marker_corners_uv(MARKERS[0]))
    blank = np.full_like(gray, 128)
    assert np.array_equal(MarkerTemplate(DICTIONARY).refine(blank, 0, corners), corners)
    wrong_id = MarkerTemplate(DICTIONARY).refine(gray, 7, corners)  # another pattern: poor correlation
    assert np.array_equal(wrong_id, corners)


def test_write_clip_is_bit_exact_whatever_the_heap_holds(view, tmp_path):
    """x264's macroblock tree read uninitialised memory: the same frames gave different clips."""
    gray, _ = view
    rng = np.random.default_rng(0)
    noisy = [gray[..., None] + rng.normal(0, 2.0, (*gray.shape, 3)) for _ in range(40)]
    frames = [np.clip(f, 0, 255).astype(np.uint8) for f in noisy]

    def with_heap_noise(seed):
        rng, kept = np.random.default_rng(seed), []
        for frame in frames:  # freed and kept blocks of random bytes where the encoder allocates next
            junk = [bytearray(rng.bytes(int(rng.integers(1_000, 400_000)))) for _ in range(20)]
            kept = junk[::3]
            del junk
            yield frame
        del kept

    write_clip(tmp_path / "a.mp4", with_heap_noise(1))
    write_clip(tmp_path / "b.mp4", with_heap_noise(2))
    assert (tmp_path / "a.mp4").read_bytes() == (tmp_path / "b.mp4").read_bytes()
