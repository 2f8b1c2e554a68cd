"""Feature tracking between frames: the fitted homography is the true one; failures have reasons."""

from __future__ import annotations

import numpy as np
import pytest
from wall_helpers import climber_blob

from pipeline.synth import look_at_wall, make_wall_texture, render_view, tilted_plane
from pipeline.wall import apply_homography
from pipeline.wall._config import TrackingConfig
from pipeline.wall._tracking import FeatureTracker, boxes_mask

GRID = np.stack(np.meshgrid(np.linspace(40, 440, 6), np.linspace(40, 320, 5)), -1).reshape(-1, 2)


@pytest.fixture(scope="module")
def pair():
    texture = make_wall_texture(6.0, 4.0, ppm=150, seed=5)
    cams = [
        look_at_wall([3.0, 1.8, 4.0], yaw_deg=y, pitch_deg=p, f_px=420, size=(480, 360)) for y, p in ((0, 0), (6, 2))
    ]
    images = [render_view(texture, c) for c in cams]
    a_H_b = cams[0].image_H_plane(tilted_plane(0.0)) @ np.linalg.inv(cams[1].image_H_plane(tilted_plane(0.0)))
    return images, a_H_b


@pytest.mark.parametrize("features", ["sift", "orb"])
def test_match_recovers_the_true_homography(pair, features):
    (a, b), a_H_b = pair
    tracker = FeatureTracker(TrackingConfig(features=features))
    fit = tracker.match(tracker.detect(a), tracker.detect(b))
    assert fit and fit.n_inliers >= 100
    assert np.abs(apply_homography(fit.H, GRID) - apply_homography(a_H_b, GRID)).max() < 1.0


def test_ecc_refinement_stays_accurate(pair):
    (a, b), a_H_b = pair
    tracker = FeatureTracker(TrackingConfig())
    fa, fb = tracker.detect(a), tracker.detect(b)
    refined = tracker.refine(fa, fb, tracker.match(fa, fb))
    assert np.abs(apply_homography(refined.H, GRID) - apply_homography(a_H_b, GRID)).max() < 0.3


def test_blank_frame_fails_with_a_reason(pair):
    (a, _), _ = pair
    tracker = FeatureTracker(TrackingConfig())
    fit = tracker.match(tracker.detect(a), tracker.detect(np.full_like(a, 90)))
    assert not fit and "features" in fit.reason


def test_boxes_mask_excludes_the_climber():
    mask = boxes_mask((50, 60), np.array([[10, 5, 20, 30], [np.nan, 0, 1, 1]]))
    assert mask.shape == (50, 60) and mask[10, 15] == 0 and mask[40, 50] == 255
    assert boxes_mask((50, 60), None) is None


def test_ecc_refinement_of_a_wide_keyframe_link_with_the_climber_in_view():
    """A keyframe hop (16 deg of pan) with an occluder that moved: the mask must sit on the right image."""
    texture = make_wall_texture(8.0, 4.0, ppm=150, seed=2)
    cams = [look_at_wall([4.0, 1.6, 4.5], yaw_deg=y, pitch_deg=0, f_px=420, size=(480, 360)) for y in (8, -8)]
    rng = np.random.default_rng(0)
    images = []
    for k, camera in enumerate(cams):
        image = render_view(texture, camera)
        climber_blob(image, 40 * k)
        images.append(np.clip(image + rng.normal(0, 2.0, image.shape), 0, 255).astype(np.uint8))
    a_H_b = cams[0].image_H_plane(tilted_plane(0.0)) @ np.linalg.inv(cams[1].image_H_plane(tilted_plane(0.0)))
    tracker = FeatureTracker(TrackingConfig(max_features=800))
    fa, fb = tracker.detect(images[0]), tracker.detect(images[1])
    fit = tracker.match(fa, fb)
    overlap = GRID[GRID[:, 0] < 240]  # the half of image b that image a sees too
    error = np.abs(apply_homography(tracker.refine(fa, fb, fit).H, overlap) - apply_homography(a_H_b, overlap)).max()
    assert error < 0.1, f"{error:.3f} px"
