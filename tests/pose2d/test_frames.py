"""How the stage feeds frames to the models: the thread budget, and the same poses as before."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.pose2d import Pose2dConfig, decode_budget, initial_state, load_models, pose_frames, track_clip, track_step
from pipeline.video import iter_frames, probe_video

ROOT = Path(__file__).parents[2]
FIXTURE = ROOT / "fixtures" / "scenes" / "static_vertical" / "clip.mp4"
PHONE = ROOT / ".." / "shared" / "data" / "clips" / "gym_bouldering.mp4"  # rotated 270 deg


@pytest.mark.parametrize(
    ("threads", "expected"),
    [
        (1, {"model_threads": 1, "decode_threads": 1, "prefetch": 0}),
        (2, {"model_threads": 1, "decode_threads": 1, "prefetch": 3}),
        (4, {"model_threads": 3, "decode_threads": 1, "prefetch": 3}),
    ],
)
def test_budget_shares_the_threads(threads, expected):
    budget = decode_budget(threads)
    assert budget == expected
    assert budget["model_threads"] + (budget["decode_threads"] if budget["prefetch"] else 0) <= max(threads, 2)


@pytest.mark.parametrize("threads", [0, -2, 1.5])
def test_budget_refuses_bad_threads(threads):
    with pytest.raises(ValueError, match='"threads" must be an int >= 1'):
        decode_budget(threads)


@pytest.mark.parametrize("threads", [1, 2])
def test_pose_frames_are_iter_frames_pixels(threads):
    info = probe_video(FIXTURE)
    cfg = Pose2dConfig(threads=threads)
    fed, plain = list(pose_frames(info, cfg, stop=6)), list(iter_frames(info, stop=6))
    assert [(i, t) for i, t, _ in fed] == [(i, t) for i, t, _ in plain]
    assert all(np.array_equal(a, b) for (_, _, a), (_, _, b) in zip(fed, plain, strict=True))


def _before(info, cfg: Pose2dConfig) -> np.ndarray:
    """The stage as it was: frames decoded in turn with the models, models on ``cfg.threads``."""
    models = load_models(cfg.threads)
    stop = int(np.searchsorted(np.asarray(info.timestamps_s), cfg.select_window_s, side="right"))
    window = ((t, im) for k, t, im in iter_frames(info, stop=max(1, stop)) if k % cfg.select_stride == 0)
    state = initial_state(models, window, cfg)
    return np.array([track_step(models, im, t, state, cfg).raw for _, t, im in iter_frames(info)])


def test_track_clip_gives_the_same_landmarks_as_before():
    info, cfg = probe_video(FIXTURE), Pose2dConfig(select_window_s=1.0)
    now = np.array([p.raw for p in track_clip(info, cfg)])
    assert now.shape == (info.frames, 33, 3) and np.isfinite(now).all()
    np.testing.assert_array_equal(now, _before(info, cfg))


@pytest.mark.skipif(not PHONE.is_file(), reason="real clips in ../shared/data are absent")
def test_rotated_phone_clip_same_landmarks_as_before():
    info = probe_video(PHONE)
    assert info.rotation_deg == 270
    cfg = Pose2dConfig(select_window_s=0.3)
    short = info.__class__(**{**info.__dict__, "frames": 20, "timestamps_s": info.timestamps_s[:20]})
    now = np.array([p.raw for p in track_clip(short, cfg)])
    np.testing.assert_array_equal(now, _before(short, cfg))
