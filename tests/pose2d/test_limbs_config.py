"""Limb end points from landmarks, and the stage's config validation."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from pipeline.pose2d import LANDMARK_NAMES, LIMB_JOINTS, LIMB_LANDMARKS, Pose2dConfig, joint_points, limb_points


def test_limb_landmarks_are_the_documented_ones():
    names = [tuple(LANDMARK_NAMES[i] for i in pair) for pair in LIMB_LANDMARKS]
    assert names == [
        ("right_heel", "right_foot_index"),
        ("left_heel", "left_foot_index"),
        ("right_index", "right_pinky"),
        ("left_index", "left_pinky"),
    ]


def test_limb_points_mean_position_min_confidence():
    rng = np.random.default_rng(1)
    lm = rng.uniform(0, 1, size=(5, 33, 3))
    limbs = limb_points(lm)
    assert limbs.shape == (5, 4, 3)
    np.testing.assert_allclose(limbs[:, 0, :2], (lm[:, 30, :2] + lm[:, 32, :2]) / 2)
    np.testing.assert_allclose(limbs[:, 3, 2], np.minimum(lm[:, 19, 2], lm[:, 17, 2]))


def test_joint_points_are_ankles_and_wrists():
    assert [LANDMARK_NAMES[i] for i in LIMB_JOINTS] == ["right_ankle", "left_ankle", "right_wrist", "left_wrist"]
    lm = np.random.default_rng(2).uniform(0, 1, size=(3, 33, 3))
    np.testing.assert_array_equal(joint_points(lm), lm[:, [28, 27, 16, 15]])
    with pytest.raises(ValueError, match=r"\(\.\.\., 33, 3\)"):
        joint_points(np.zeros((33, 2)))


def test_limb_points_keep_missing_frames_missing():
    lm = np.full((2, 33, 3), np.nan)
    assert np.isnan(limb_points(lm)[..., :2]).all()


def test_limb_points_reject_wrong_shape():
    with pytest.raises(ValueError, match=r"\(\.\.\., 33, 3\)"):
        limb_points(np.zeros((17, 3)))


def test_config_defaults_and_errors():
    cfg = Pose2dConfig()
    assert cfg.threads == 2 and cfg.climber_box is None
    assert Pose2dConfig(climber_box=(1, 2, 3, 4)).climber_box == (1.0, 2.0, 3.0, 4.0)
    with pytest.raises(ValidationError, match="x1 > x0"):
        Pose2dConfig(climber_box=(5, 2, 3, 4))
    with pytest.raises(ValidationError, match="extra"):
        Pose2dConfig(threshold=0.3)


def test_contact_points_reach_from_the_joint():
    from pipeline.pose2d import LIMB_JOINTS, contact_points

    assert [LANDMARK_NAMES[i] for i in LIMB_JOINTS] == ["right_ankle", "left_ankle", "right_wrist", "left_wrist"]
    lm = np.random.default_rng(2).uniform(0, 1, size=(3, 33, 3))
    np.testing.assert_allclose(contact_points(lm), limb_points(lm))  # reach 1: the end points
    pts = contact_points(lm, foot_reach=2.0)
    ankle, mid = lm[:, 28, :2], (lm[:, 30, :2] + lm[:, 32, :2]) / 2
    np.testing.assert_allclose(pts[:, 0, :2], ankle + 2.0 * (mid - ankle))  # beyond the sole's landmarks
    np.testing.assert_allclose(pts[:, 0, 2], np.minimum.reduce([lm[:, 28, 2], lm[:, 30, 2], lm[:, 32, 2]]))
    np.testing.assert_allclose(pts[:, 2:], limb_points(lm)[:, 2:])  # hands untouched
    with pytest.raises(ValueError, match="must be > 0"):
        contact_points(lm, foot_reach=0.0)
    with pytest.raises(ValueError, match=r"\(\.\.\., 33, 3\)"):
        contact_points(np.zeros((4, 3)), foot_reach=2.0)
