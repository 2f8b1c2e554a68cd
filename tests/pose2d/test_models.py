"""The shipped ONNX models: they load, find nobody in an empty image, and find the climber in real footage."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.errors import ArtefactError
from pipeline.pose2d import (
    MODEL_FILES,
    Pose2dConfig,
    Roi,
    TrackState,
    detect_people,
    estimate_landmarks,
    limb_points,
    load_models,
    track_step,
)
from pipeline.video import iter_frames, probe_video

DATA = Path(__file__).parents[2] / ".." / "shared" / "data" / "clips"
CLIP = DATA / "moonboard_bluebird.mp4"


@pytest.fixture(scope="module")
def models():
    return load_models(threads=2)


def test_model_files_are_small_and_present():
    from pipeline.pose2d import MODEL_DIR

    for name in MODEL_FILES.values():
        assert 1e6 < (MODEL_DIR / name).stat().st_size < 10e6


def test_missing_model_is_a_clear_error(tmp_path):
    with pytest.raises(ArtefactError, match="convert_pose_model"):
        load_models(model_dir=tmp_path)


def test_blank_image_has_nobody(models):
    image = np.full((480, 640, 3), 128, np.uint8)
    assert detect_people(models, image, min_score=0.5, nms_iou=0.3) == []
    res = estimate_landmarks(models, image, Roi(320.0, 240.0, 400.0, 0.0))
    assert res.xy.shape == (33, 2) and res.visibility.shape == (33,) and res.aux_xy.shape == (2, 2)
    assert res.score < Pose2dConfig().presence_min


@pytest.mark.skipif(not CLIP.is_file(), reason="real clips in ../shared/data are absent")
def test_real_clip_climber_found_with_plausible_limbs(models):
    info = probe_video(CLIP)
    cfg, state, poses = Pose2dConfig(), TrackState(), []
    for _, t, image in iter_frames(info, start=120, stop=126):
        poses.append(track_step(models, image, t, state, cfg))
    assert all(p.detected for p in poses)
    assert poses[0].redetected and not poses[-1].redetected  # detector once, then ROI tracking
    lm = np.array([p.landmarks for p in poses])
    limbs = limb_points(lm)
    assert np.all((limbs[..., 0] >= 0) & (limbs[..., 0] < info.width))
    assert np.all((limbs[..., 1] >= 0) & (limbs[..., 1] < info.height))
    feet_y, hands_y = limbs[:, :2, 1].mean(), limbs[:, 2:, 1].mean()
    assert feet_y > hands_y + 100  # an upright climber: feet well below hands (y down), 640 px frame
    nose, hips = lm[:, 0, :2], lm[:, 23:25, :2].mean(1)
    assert np.all(nose[:, 1] < hips[:, 1])
    assert np.median(lm[..., 2]) > 0.5
    # consecutive frames move little (tracking, not jumping between people)
    assert np.max(np.abs(np.diff(lm[:, 23:25, :2], axis=0))) < 30


def test_heatmap_refinement_moves_to_confident_peak_only():
    from pipeline.pose2d import refine_from_heatmap

    heat = np.full((64, 64, 3), -10.0)
    rows, cols = np.mgrid[0:64, 0:64]
    heat[..., 0] = 5.0 - 20.0 * ((rows - 20) ** 2 + (cols - 30) ** 2)  # confident peak at cell (20, 30)
    heat[..., 1] = -1.0  # nowhere confident: left alone
    xy = np.array([[30 * 4 + 6.0, 20 * 4 - 5.0], [100.0, 100.0], [300.0, 10.0]])  # third is off the map
    out = refine_from_heatmap(xy, heat)
    np.testing.assert_allclose(out[0], [30 * 4, 20 * 4], atol=1e-6)
    np.testing.assert_allclose(out[1:], xy[1:])


GYM = DATA / "gym_bouldering.mp4"


@pytest.mark.skipif(not GYM.is_file(), reason="real clips in ../shared/data are absent")
@pytest.mark.parametrize(
    ("box", "left_half"),
    [(None, False), ((40.0, 380.0, 300.0, 880.0), True)],  # automatic: the one who rises; hint: the other
)
def test_two_people_automatic_choice_or_hint(models, box, left_half):
    from pipeline.pose2d import initial_state

    info = probe_video(GYM)
    cfg = Pose2dConfig(select_window_s=1.0, climber_box=box)
    window = ((t, image) for k, t, image in iter_frames(info, stop=30) if k % cfg.select_stride == 0)
    state = initial_state(models, window, cfg)
    poses = [track_step(models, image, t, state, cfg) for _, t, image in iter_frames(info, stop=4)]
    assert all(p.detected for p in poses)
    hips_x = np.array([p.landmarks[23:25, 0].mean() for p in poses])
    assert np.all((hips_x < info.width / 2) == left_half)
