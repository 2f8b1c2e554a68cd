"""The video probe on clips written by the tests: CFR, VFR, rotation, and bad files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.errors import InputError
from pipeline.video import iter_frames, probe_video, read_frame


def test_constant_frame_rate(clip_factory):
    times = [k / 25 for k in range(30)]
    info = probe_video(clip_factory("cfr.mp4", times))
    assert info.frames == 30 and not info.variable_frame_rate
    np.testing.assert_allclose(info.timestamps_s, times, atol=1e-3)
    assert info.fps_measured == pytest.approx(25.0, rel=1e-3)
    assert (info.width, info.height, info.rotation_deg, info.codec) == (64, 48, 0, "h264")


def test_variable_frame_rate_keeps_real_timestamps(clip_factory):
    gaps = [0.033, 0.033, 0.050, 0.020, 0.033, 0.066, 0.033]
    times = list(np.cumsum([0.0, *gaps]))
    info = probe_video(clip_factory("vfr.mp4", times))
    assert info.variable_frame_rate
    np.testing.assert_allclose(info.timestamps_s, times, atol=1e-3)


@pytest.mark.parametrize("rotation", [90, -90, 180])
def test_rotation_metadata_swaps_displayed_size_and_turns_frames(clip_factory, rotation):
    info = probe_video(clip_factory(f"rot{rotation}.mp4", [0.0, 0.04, 0.08], rotation=rotation))
    assert info.rotation_deg == rotation % 360
    swapped = rotation % 180 != 0
    assert (info.width, info.height) == ((48, 64) if swapped else (64, 48))
    image = read_frame(info, 0)
    assert image.shape == (info.height, info.width, 3)
    corner = np.rot90(np.pad(np.ones((8, 8)), ((0, 40), (0, 56))), info.rotation_deg // 90)
    assert image[..., 0][corner > 0].mean() > 200 and image[..., 0][corner == 0].mean() < 50


def test_iter_frames_yields_index_time_image(clip_factory):
    info = probe_video(clip_factory("cfr.mp4", [k / 10 for k in range(5)]))
    frames = list(iter_frames(info, start=1, stop=3))
    assert [(i, round(t, 3)) for i, t, _ in frames] == [(1, 0.1), (2, 0.2)]


def test_missing_empty_and_non_video_files(tmp_path: Path):
    with pytest.raises(InputError, match="not found"):
        probe_video(tmp_path / "absent.mp4")
    (tmp_path / "empty.mp4").write_bytes(b"")
    with pytest.raises(InputError, match="empty"):
        probe_video(tmp_path / "empty.mp4")
    (tmp_path / "notes.mp4").write_text("these are my climbing notes, not a video\n" * 50)
    with pytest.raises(InputError, match="not a readable video"):
        probe_video(tmp_path / "notes.mp4")


def test_real_phone_clip_rotation():
    clip = Path(__file__).parents[2] / "../shared/data/clips/gym_bouldering.mp4"
    if not clip.is_file():
        pytest.skip("../shared/data is absent")
    info = probe_video(clip)
    assert (info.coded_width, info.coded_height) == (960, 720)
    assert (info.width, info.height) == (720, 960)
    assert info.frames == 345  # 346 packets, the last one flagged discard: 345 frames decode


def test_a_codec_thread_budget_decodes_the_same_frames(clip_factory):
    """``codec_threads`` (a batch worker's share of the cores) caps FFmpeg's threads, not the pixels."""
    from pipeline.video import codec_threads

    info = probe_video(clip_factory("budget.mp4", [k / 10 for k in range(6)], rotation=90))
    free = [image for _, _, image in iter_frames(info)]
    with codec_threads(1):
        capped = [image for _, _, image in iter_frames(info)]
    assert len(free) == len(capped) == 6 and all(np.array_equal(a, b) for a, b in zip(free, capped, strict=True))
