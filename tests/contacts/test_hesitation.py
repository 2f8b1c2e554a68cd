"""Hesitations (``pipeline.contacts._hesitation``): a limb that leaves its hold and comes back
inside what looks like one contact, told from pose strays by the pose confidence and the image."""

from __future__ import annotations

import numpy as np
from limb_frames import FPS, SIZE, frame_reader, limb_frames, wall_from_image

from pipeline.contacts import ContactsConfig
from pipeline.contacts._hesitation import Stray, cut_at_hesitations, hesitation_candidates
from pipeline.contacts._retime import retime_by_tracking
from pipeline.contacts._stillness import Interval

N = 60
T = np.arange(N) / FPS
HOLD = np.array([1.0, 1.2, 0.0])
OUT = slice(25, 29)  # frames 25-28: 0.16 s away


def _still(n: int = N) -> np.ndarray:
    return np.repeat(HOLD[None, None], n, 0).repeat(4, 1) + np.array([0.0, 0.4, 0.8, 1.2])[None, :, None]


def _whole(limb: int) -> Interval:
    return Interval(limb, 0, N - 1, 0.0, float(T[-1]), _still()[0, limb])


KW = {"stray_m": 0.06, "min_s": 0.1, "min_confidence": 0.8, "min_dwell_s": 0.25}


def test_a_sure_far_long_stray_that_comes_back_is_a_candidate():
    xyz, conf = _still(), np.full((N, 4), 0.95)
    xyz[OUT, 3, 1] += 0.11  # the hesitation: 11 cm up for 4 frames
    xyz[OUT, 1, 1] += 0.11  # the same stray, at low confidence: the pose model lost the limb
    conf[OUT, 1] = 0.3
    xyz[30:32, 0, 1] += 0.11  # two frames only: a glitch
    xyz[2:6, 2, 1] += 0.11  # before the contact settled (landing noise)
    found = hesitation_candidates(T, xyz, conf, [_whole(j) for j in range(4)], **KW)
    assert [(s.limb, s.contact, s.first, s.last) for s in found] == [(3, 3, 25, 28)]
    assert abs(found[0].peak_m - 0.11) < 1e-9 and T[25] <= found[0].t_peak <= T[28]


def test_a_stray_at_the_end_of_a_contact_is_its_release_not_a_hesitation():
    xyz, conf = _still(), np.full((N, 4), 0.95)
    xyz[55:, 3, 1] += 0.11
    assert hesitation_candidates(T, xyz, conf, [_whole(3)], **KW) == []


def test_cut_ends_the_contact_at_the_release_and_keeps_the_piece_after_if_it_lasts():
    iv = _whole(3)
    stray = Stray(3, 0, 25, 28, 0.11, float(T[26]))
    pieces = cut_at_hesitations(T, [iv], {0: (stray, 0.9)}, min_dwell_s=0.25)
    assert len(pieces) == 2 and (pieces[0].first, pieces[0].last, pieces[0].t_end) == (0, 22, 0.9)
    assert (pieces[1].first, pieces[1].last, pieces[1].t_start) == (29, N - 1, T[29])
    assert all(np.array_equal(p.position, iv.position) for p in pieces)
    late = Stray(3, 0, 25, 56, 0.11, float(T[40]))  # 3 frames after it: no contact
    assert [(p.first, p.last) for p in cut_at_hesitations(T, [iv], {0: (late, 0.9)}, min_dwell_s=0.25)] == [(0, 22)]
    outside = cut_at_hesitations(T, [iv], {0: (stray, 1.5)}, min_dwell_s=0.25)  # a release after the stray began
    assert outside[0].t_end == T[24]


def _hesitating_limb(peak_px: float, rise: int) -> np.ndarray:
    """Limb centre (N, 2) px: rests, goes ``peak_px`` up over ``rise`` frames from frame 22, back by 30."""
    centre = np.repeat(np.array([[120.0, 150.0]]), N, 0)
    up = np.concatenate([np.linspace(0, 1, rise + 1)[1:], np.ones(8 - 2 * rise), np.linspace(1, 0, rise + 1)[:-1]])
    centre[22:30, 1] -= peak_px * up
    return centre


def test_the_video_cuts_a_limb_that_leaves_and_not_one_that_shifts():
    """In the tracking pass (``retime_by_tracking``): a limb 12 cm away and back is cut, its release
    within a frame of the truth (it starts moving after frame 21); a 3 cm shift is no hesitation."""
    iv = Interval(3, 0, N - 1, 0.0, float(T[-1]), np.array([1.2, 0.9, 0.0]))
    stray = Stray(3, 0, 24, 27, 0.12, float(T[23]))
    for peak_px, rise, cut in ((12.0, 2, True), (3.0, 3, False)):
        centre = _hesitating_limb(peak_px, rise)
        limb_px = np.zeros((N, 4, 3))
        limb_px[:, 3, :2] = centre
        clip = frame_reader([(k, float(T[k]), f) for k, f in enumerate(limb_frames(centre))])
        out = retime_by_tracking(T, [iv], clip, wall_from_image(N), limb_px, SIZE, ContactsConfig(), [stray])
        if not cut:
            assert out == [iv], (peak_px, out)
            continue
        assert [(p.first, p.last) for p in out] == [(0, 20), (28, N - 1)], out
        assert abs(out[0].t_end - T[21]) < 1.0 / FPS, out[0]
