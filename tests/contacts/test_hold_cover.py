"""The holds' cover in the image (``_hold_cover``): a limb over a hold changes its rectified patch."""

from __future__ import annotations

import cv2
import numpy as np

from pipeline.contacts._features import FEATURES, limb_features
from pipeline.contacts._hold_cover import SEARCH_M, HoldCover, busy_frames, limb_cover
from pipeline.contacts._intervals import Interval
from pipeline.synth import WallTexture, look_at_wall, render_view, tilted_plane

SIZE = (640, 360)
HOLD_UV = np.array([0.5, 1.8])
COVERED = tuple(range(12, 20))


def _texture() -> WallTexture:
    ppm, (w, h) = 200.0, (3.0, 3.0)
    rng = np.random.default_rng(0)
    image = np.clip(np.array([120, 160, 190]) + rng.normal(0, 6, (round(h * ppm), round(w * ppm), 3)), 0, 255)
    texture = WallTexture(image.astype(np.uint8), ppm)
    x, y = (texture.texture_H_plane @ [HOLD_UV[0], HOLD_UV[1], 1.0])[:2]
    cv2.circle(texture.image, (round(x), round(y)), round(0.04 * ppm), (40, 40, 220), -1)
    return texture


def _clip(n: int = 30, pan: bool = False, sliding: bool = False):
    """Frames, wall_H_image (n, 3, 3) and landmarks (n, 33, 3) of a camera (panning between two
    positions if ``pan``): a shoe-sized dark patch over the hold (resting, or ``sliding`` across it
    12 px a frame), and the skeleton on it, in COVERED."""
    texture, frames, Hs = _texture(), [], []
    landmarks = np.full((n, 33, 3), [20.0, 20.0, 1.0])
    for k in range(n):
        x = 0.25 + (0.3 if pan and k % 2 else 0.0)
        cam = look_at_wall(np.array([x, 0.9, 4.0]), yaw_deg=3.0, pitch_deg=7.0, f_px=474.0, size=SIZE)
        image_H_wall = cam.image_H_plane(tilted_plane(0.0))
        img = render_view(texture, cam, supersample=1)
        if k in COVERED:
            px = image_H_wall @ [*HOLD_UV, 1.0]
            px = px[:2] / px[2] + ([12.0 * (k - COVERED[4]), 0.0] if sliding else 0.0)
            cv2.rectangle(img, (int(px[0]) - 12, int(px[1]) - 8), (int(px[0]) + 12, int(px[1]) + 8), (60, 50, 50), -1)
            landmarks[k, :, :2] = px
        frames.append((k, k / 30.0, img))
        H = np.linalg.inv(image_H_wall)
        Hs.append(H / H[2, 2])
    return frames, np.array(Hs), landmarks


def _cover(pan: bool = False, sliding: bool = False) -> np.ndarray:
    frames, H, landmarks = _clip(pan=pan, sliding=sliding)
    n = len(frames)
    holds = HoldCover(HOLD_UV[None], H, np.ones(n, bool), landmarks, np.zeros((n, 1), bool), SIZE)
    consumed = list(holds.tap(iter(frames)))
    assert [k for k, _, _ in consumed] == list(range(n))  # the frames pass on unchanged
    return holds.cover()[:, 0]


def test_a_covered_hold_stands_out_and_a_free_one_reads_zero():
    for pan in (False, True):  # a panning camera's patches are rectified onto the wall: no change
        cover = _cover(pan)
        free = np.setdiff1d(np.arange(len(cover)), COVERED)
        assert np.all(cover[list(COVERED)] > 0.3), (pan, cover)
        assert np.all(np.abs(cover[free]) < 0.1), (pan, cover)


def test_a_limb_moving_over_a_hold_reads_lower_than_one_resting_on_it():
    resting, sliding = _cover()[list(COVERED)], _cover(sliding=True)[list(COVERED)]
    assert np.median(sliding) < np.median(resting) - 0.2, (resting, sliding)


def test_a_hold_never_free_has_no_cover():
    frames, H, landmarks = _clip()
    n = len(frames)
    busy = np.ones((n, 1), bool)  # a limb on it in every frame: no reference appearance
    holds = HoldCover(HOLD_UV[None], H, np.ones(n, bool), landmarks, busy, SIZE)
    list(holds.tap(iter(frames)))
    assert np.isnan(holds.cover()).all()


def test_busy_frames_widen_each_contact():
    iv = Interval(0, 10, 12, 10 / 30, 12 / 30, np.zeros(3))
    busy = busy_frames([iv], [1], 30, 2, 1 / 30)
    assert not busy[:, 0].any()
    assert np.flatnonzero(busy[:, 1]).tolist() == list(range(4, 19))  # 0.2 s = 6 frames each side


def test_limb_cover_reads_the_nearest_known_hold_within_reach():
    holds = np.array([[0.0, 0.0], [0.1, 0.0]])
    cover = np.array([[0.5, 0.9], [0.5, np.nan]])
    points = np.array([[[0.07, 0.0], [0.0, SEARCH_M + 0.01]], [[0.07, 0.0], [np.nan, np.nan]]])
    out = limb_cover(points, holds, cover)
    assert out[0, 0] == 0.9  # the nearer hold
    assert np.isnan(out[0, 1]) and np.isnan(out[1, 1])  # too far; unknown point
    assert out[1, 0] == 0.5  # the nearer hold's cover unknown in that frame: the other one


def test_the_cover_is_a_feature_of_its_own_weighted_by_visibility():
    n = 20
    t, xyz = np.arange(n) / 30.0, np.zeros((n, 4, 3))
    cover = np.full((n, 4), np.nan)
    cover[:, 0] = 0.7
    features, weights = limb_features(t, xyz, xyz, np.full((n, 4), 0.8), hold_cover=cover)
    j = FEATURES.index("hold_cover")
    assert np.all(features[:, 0, j] == 0.7) and np.all(weights[:, 0, j] == 0.8)
    assert np.all(weights[:, 1, j] == 0.0)  # unknown: no evidence
