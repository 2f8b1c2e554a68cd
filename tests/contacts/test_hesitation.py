"""Hesitations (``pipeline.contacts._hesitation``): a limb that leaves its hold and comes back
inside what looks like one contact, told from pose strays by the pose confidence and the image."""

from __future__ import annotations

import numpy as np
from limb_frames import FPS, SIZE, limb_frames, wall_from_image

from pipeline.contacts import ContactsConfig, detect_contacts
from pipeline.contacts._hesitation import Stray, cut_strays, hesitation_candidates, image_confirmed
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
    assert found == [Stray(3, 3, 25, 28)]


def test_a_stray_at_the_end_of_a_contact_is_its_release_not_a_hesitation():
    xyz, conf = _still(), np.full((N, 4), 0.95)
    xyz[55:, 3, 1] += 0.11
    assert hesitation_candidates(T, xyz, conf, [_whole(3)], **KW) == []


def test_cut_keeps_the_pieces_that_last_and_their_hold():
    iv = _whole(3)
    pieces = cut_strays(T, [iv], [(25, 28)], min_dwell_s=0.25)
    assert [(p.first, p.last) for p in pieces] == [(0, 24), (29, 59)]
    assert pieces[0].t_end == T[24] and pieces[1].t_start == T[29]
    assert all(np.array_equal(p.position, iv.position) for p in pieces)
    short = cut_strays(T, [iv], [(25, 56)], min_dwell_s=0.25)  # 3 frames after it: no contact
    assert [(p.first, p.last) for p in short] == [(0, 24)]


def _hesitating_limb(peak_px: float, rise: int) -> np.ndarray:
    """Limb centre (N, 2) px: rests, goes ``peak_px`` up over ``rise`` frames from frame 22, back by 30."""
    centre = np.repeat(np.array([[120.0, 150.0]]), N, 0)
    up = np.concatenate([np.linspace(0, 1, rise + 1)[1:], np.ones(8 - 2 * rise), np.linspace(1, 0, rise + 1)[:-1]])
    centre[22:30, 1] -= peak_px * up
    return centre


def test_the_image_confirms_a_limb_that_leaves_and_not_one_that_shifts():
    stray = Stray(3, 0, 25, 28)
    H = wall_from_image(N)
    kw = {"depart_m": 0.06, "radius_m": 0.05, "percentile": 75.0, "lead_s": 0.24}
    for peak_px, rise, confirmed in ((12.0, 2, True), (3.0, 3, False)):  # 12 cm away, or a 3 cm shift
        centre = _hesitating_limb(peak_px, rise)
        limb_px = np.zeros((N, 4, 3))
        limb_px[:, 3, :2] = centre
        clip = ((k, T[k], f) for k, f in enumerate(limb_frames(centre)))
        found = image_confirmed(T, [stray], clip, H, limb_px, SIZE, **kw)
        assert found == ([stray] if confirmed else []), (peak_px, found)


def test_detect_contacts_cuts_a_contact_where_the_limb_was_off():
    """A 3-frame excursion vanishes under the 0.3 s (7-frame) moving median: the contact is one unless
    the hesitation is given; with it, two contacts on the same hold."""
    xyz, conf = _still(), np.full((N, 4), 0.95)
    xyz[25:28, 3, 1] += 0.11
    config = ContactsConfig()
    whole = [iv for iv in detect_contacts(T, xyz, conf, config).intervals if iv.limb == 3]
    cut = [iv for iv in detect_contacts(T, xyz, conf, config, off=[Stray(3, 0, 25, 27)]).intervals if iv.limb == 3]
    assert len(whole) == 1 and (whole[0].first, whole[0].last) == (0, N - 1)
    assert [(iv.first, iv.last) for iv in cut] == [(0, 24), (28, N - 1)]
    assert np.linalg.norm(cut[0].position - cut[1].position) < 0.01
