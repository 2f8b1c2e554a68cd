"""Release and landing times from a tracked image patch (``pipeline.contacts._track``), on frames
with a textured limb that rests, moves with a known profile and rests again over a textured wall."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from limb_frames import FPS, PX_PER_M, SIZE, frame_reader, limb_frames, wall_from_image

from pipeline.contacts import ContactsConfig
from pipeline.contacts._retime import retime_by_tracking
from pipeline.contacts._stillness import Interval
from pipeline.contacts._timing import min_jerk, move_profile
from pipeline.contacts._track import (
    TrackRequest,
    first_crossing,
    gray_windows,
    onset_fraction,
    patch_displacements,
)

RELEASE, LANDING, START, END = 1.0, 1.5, np.array([100.0, 160.0]), np.array([130.0, 120.0])  # 50 px = 0.5 m


def _frames(profile=min_jerk, n: int = 60) -> tuple[np.ndarray, list[np.ndarray], np.ndarray]:
    """Times, BGR frames and the limb's centre (N, 2) px: rests, moves with ``profile``, rests."""
    t = np.arange(n) / FPS
    u = np.clip((t - RELEASE) / (LANDING - RELEASE), 0, 1)
    centre = START + profile(u)[:, None] * (END - START)
    return t, limb_frames(centre), centre


def test_onset_fraction_is_the_minimum_jerk_time_to_cover_the_distance():
    tau = onset_fraction(0.01, 0.5)
    assert min_jerk(np.array([tau]))[0] == pytest.approx(0.01 / 0.5, rel=1e-6)
    assert tau == pytest.approx((0.01 / 0.5 / 10) ** (1 / 3), rel=0.1)  # about 10 tau^3 near the start


def test_first_crossing_ignores_an_adjustment_and_needs_a_departure():
    t = np.arange(20) / FPS
    moved = [0.0, 0.015, 0.015, 0.005, 0.0, 0.012, 0.03, 0.06, 0.2] + [0.3] * 10
    settle = list(enumerate(moved, start=1))
    # the patch moved 1.5 cm and came back (a grip adjusted), then left: the crossing is the last rise through 1 cm
    assert first_crossing(t, settle, 0, 0.01) == pytest.approx(t[5] + (0.01 - 0.0) / 0.012 * (t[6] - t[5]))
    assert first_crossing(t, [(k, 0.02) for k in range(1, 20)], 0, 0.01) is None  # never departed
    assert first_crossing(t, [(1, 0.0), (2, 0.005), (3, float("inf"))], 0, 0.01) == pytest.approx(t[3])  # lost


def test_patch_displacement_follows_the_limb_to_a_fraction_of_a_pixel():
    t, frames, centre = _frames()
    gray = {k: cv2.cvtColor(f, cv2.COLOR_BGR2GRAY) for k, f in enumerate(frames)}
    request = TrackRequest(0, (0, 1), "release", 15, 30, centre[15])
    track = dict(patch_displacements(gray, wall_from_image(len(t)), request, radius_m=0.05, percentile=75))
    truth = np.linalg.norm(centre - centre[15], axis=1) / PX_PER_M
    resting = [k for k in track if t[k] < RELEASE]
    assert max(track[k] for k in resting) < 0.0005  # still: under 0.05 px
    early = [k for k in track if RELEASE < t[k] < RELEASE + 0.12 and np.isfinite(track[k])]
    np.testing.assert_allclose([track[k] for k in early], truth[early], atol=0.002)  # the first 3 frames, 0.2 px


def test_gray_windows_give_each_request_its_frames_from_one_pass():
    t, frames, _ = _frames(n=40)
    requests = [TrackRequest(0, (0, 1), "release", 5, 12, np.zeros(2)), TrackRequest(0, (0, 1), "landing", 30, 22,
                                                                                       np.zeros(2))]  # fmt: skip
    clip = ((k, float(tk), f) for k, (tk, f) in enumerate(zip(t, frames, strict=True)))
    got = list(gray_windows(clip, requests))
    assert [sorted(w) for _, w in got] == [list(range(5, 13)), list(range(22, 31))]
    assert got[0][1][5].shape == SIZE[::-1]


@pytest.mark.parametrize(("profile", "tolerance"), [(min_jerk, 0.35), (lambda u: move_profile(u, 4.2), 1.0)])
def test_retiming_puts_release_and_landing_within_a_frame_or_two(profile, tolerance):
    """The fits' times are 3 frames off; tracking puts them within 0.35 frame of the truth for a
    minimum-jerk move, and within 1 frame for the flatter-ended profile of the synthetic clips'
    limbs (the onset lead assumes minimum jerk)."""
    t, frames, centre = _frames(profile)
    wall = np.column_stack([centre / PX_PER_M * [1, -1] + [0, SIZE[1] / PX_PER_M], np.zeros(len(t))])
    before = Interval(0, 0, 27, 0.0, RELEASE + 3 / FPS, wall[0])
    after = Interval(0, 35, len(t) - 1, LANDING - 3 / FPS, float(t[-1]), wall[-1])
    limb_px = np.repeat(centre[:, None], 4, axis=1)
    clip = frame_reader([(k, float(t[k]), f) for k, f in enumerate(frames)])
    out = retime_by_tracking(t, [before, after], clip, wall_from_image(len(t)), limb_px, SIZE, ContactsConfig())
    assert abs(out[0].t_end - RELEASE) * FPS <= tolerance and abs(out[1].t_start - LANDING) * FPS <= tolerance, out
    assert out[0].last == int(np.searchsorted(t, out[0].t_end, "right")) - 1
