"""Contacts from limb paths with known truth (the shipped contact model, pose features only): intervals,
merged holds, ordered sets, times."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

from pipeline.contacts import ContactsConfig, contact_sets, detect_contacts, merge_holds
from pipeline.contacts._intervals import Interval

FPS = 30.0


def min_jerk(s):
    """Minimum-jerk progress (Flash & Hogan 1985): the profile of human reaching."""
    s = np.clip(s, 0.0, 1.0)
    return 10 * s**3 - 15 * s**4 + 6 * s**5


HOLDS = {"f1": (0.2, 0.3), "f2": (0.6, 0.3), "h1": (0.1, 1.9), "h2": (0.7, 1.9), "h3": (0.3, 2.3), "f3": (0.3, 0.7)}
# Truth: per limb, (hold, t_start, t_end) with moves in between (RF, LF, RH, LH).
TRUTH = {
    0: [("f1", 0.0, 3.0), ("f3", 3.6, 6.0)],
    1: [("f2", 0.0, 6.0)],
    2: [("h1", 0.0, 1.0), ("h3", 1.6, 6.0)],
    3: [("h2", 0.0, 6.0)],
}


def _paths(seed: int = 0, noise_m: float = 0.004, profile=min_jerk, arc_m: float = 0.1) -> tuple[np.ndarray, ...]:
    t = np.arange(0, 6.0 + 1e-9, 1 / FPS)
    xyz = np.zeros((len(t), 4, 3))
    for limb, segs in TRUTH.items():
        for k, tk in enumerate(t):
            xyz[k, limb, :2] = _position(segs, tk, profile, arc_m)
    rng = np.random.default_rng(seed)
    return t, xyz + rng.normal(0, noise_m, xyz.shape) * [1, 1, 0]


def _position(segs, tk, profile, arc_m) -> np.ndarray:
    for hold, a, b in segs:
        if a <= tk <= b:
            return np.array(HOLDS[hold])
    for (h0, _, b0), (h1, a1, _) in pairwise(segs):
        if b0 < tk < a1:
            s = profile((tk - b0) / (a1 - b0))  # minimum jerk, as human reaching (or a given profile)
            lift = np.array([0.0, arc_m]) * np.sin(np.pi * s)  # an arc, not a straight line
            return (1 - s) * np.array(HOLDS[h0]) + s * np.array(HOLDS[h1]) + lift
    raise AssertionError


def _within(result, frames: float) -> None:
    for limb, segs in TRUTH.items():
        got = [iv for iv in result.intervals if iv.limb == limb]
        assert len(got) == len(segs), (limb, got)
        for iv, (hold, a, b) in zip(got, segs, strict=True):
            np.testing.assert_allclose(iv.position[:2], HOLDS[hold], atol=0.01)
            tol = frames / FPS + 1e-9
            assert abs(iv.t_start - a) <= tol and abs(iv.t_end - b) <= tol, (limb, iv, a, b)


def test_detects_every_contact_on_its_hold():
    """Straight and arcing minimum-jerk moves with 4 mm of noise: every contact, within 1 cm of its
    hold, ends within 4 frames (straight) / 6 frames (a 10 cm arc). The shipped model is fitted on
    real clips, whose resting pose points jitter at ~0.3 m/s: the slow first and last frames of a
    minimum-jerk move read as resting, so releases come late and landings early on clean paths."""
    for arc, frames in ((0.0, 4.0), (0.1, 6.0)):
        t, xyz = _paths(arc_m=arc)
        _within(detect_contacts(t, xyz, np.ones((len(t), 4)), ContactsConfig()), frames)


def test_the_image_flow_decides_where_the_pose_is_unsure():
    """Pose points with 2 cm of jitter (a phone clip's) and the limbs' exact image flow: every
    contact, ends within 4 frames."""
    t, xyz = _paths(seed=1, noise_m=0.02, arc_m=0.0)
    exact = _paths(noise_m=0.0, arc_m=0.0)[1]
    flow = np.linalg.norm(np.gradient(exact, t, axis=0), axis=2)
    _within(detect_contacts(t, xyz, np.full((len(t), 4), 0.9), ContactsConfig(), flow_speed=flow), 4.0)


def test_holds_are_merged_and_sets_ordered():
    t, xyz = _paths(arc_m=0.0)
    result = detect_contacts(t, xyz, np.ones((len(t), 4)), ContactsConfig())
    assert len(result.holds) == len(HOLDS)
    names = {tuple(np.round(p[:2], 1)): None for p in result.holds}
    assert len(names) == 6
    pos = {h: np.array(p) for h, p in HOLDS.items()}

    def hold_name(i: int):
        return None if i < 0 else min(pos, key=lambda h: np.linalg.norm(pos[h] - result.holds[i][:2]))

    got = [tuple(hold_name(h) for h in s.holds) for s in result.sets]
    assert got == [("f1", "f2", "h1", "h2"), ("f1", "f2", "h3", "h2"), ("f3", "f2", "h3", "h2")]
    tol = 4 / FPS + 1e-9
    assert abs(result.sets[0].t_end - 1.0) <= tol and abs(result.sets[1].t_start - 1.6) <= tol
    assert abs(result.sets[1].t_end - 3.0) <= tol and abs(result.sets[2].t_start - 3.6) <= tol


def test_short_occlusions_are_bridged_and_long_ones_only_on_the_same_spot():
    t, xyz = _paths()
    conf = np.ones((len(t), 4))
    conf[60:66, 1] = 0.0  # 0.2 s of LF occluded in the middle of its contact
    result = detect_contacts(t, xyz, conf, ContactsConfig())
    assert len([iv for iv in result.intervals if iv.limb == 1]) == 1
    conf[60:120, 1] = 0.0  # 2 s hidden, seen again on the same hold: no move went unseen
    same = [iv for iv in detect_contacts(t, xyz, conf, ContactsConfig()).intervals if iv.limb == 1]
    assert len(same) == 1 and same[0].t_start < 2.0 and same[0].t_end >= 4.0
    xyz[120:, 1, 0] += 0.3  # seen again 30 cm away: split, the unknown part is not invented
    split = [iv for iv in detect_contacts(t, xyz, conf, ContactsConfig()).intervals if iv.limb == 1]
    assert len(split) >= 2 and split[0].t_end < 2.0 and split[1].t_start >= 4.0


def test_a_sliding_limb_makes_no_contact():
    """Points sliding up at 0.5 m/s look as slow, frame to frame, as a jittery resting limb on a
    phone clip; but they do not stay on one spot, so they are no contact."""
    t = np.arange(0, 3, 1 / FPS)
    xyz = np.zeros((len(t), 4, 3))
    xyz[:, :, 1] = 0.5 * t[:, None]  # every limb sliding up at 0.5 m/s
    assert detect_contacts(t, xyz, np.ones((len(t), 4)), ContactsConfig()).intervals == ()


def test_a_contact_cut_by_the_clip_start_is_found():
    """A hand still for 0.3 s from the first frame, then reaching away, was on its hold before the
    clip began (pan_tall's first right hand)."""
    t = np.arange(0, 2.0, 1 / FPS)
    xyz = np.zeros((len(t), 4, 3))
    xyz[:, 2, 1] = np.where(t < 0.3, 1.8, 1.8 + 1.0 * (t - 0.3))  # still, then 1 m/s up
    found = detect_contacts(t, xyz, np.ones((len(t), 4)), ContactsConfig()).intervals
    hands = [iv for iv in found if iv.limb == 2]
    assert len(hands) == 1 and hands[0].first == 0 and hands[0].t_end == pytest.approx(0.3, abs=2 / FPS)


def test_an_unseen_limb_makes_no_contact():
    """No evidence is no contact: a limb the pose model never saw is not put on a hold by the prior."""
    t, xyz = _paths()
    conf = np.ones((len(t), 4))
    conf[:, 3] = 0.0
    assert not [iv for iv in detect_contacts(t, xyz, conf, ContactsConfig()).intervals if iv.limb == 3]


def test_merge_holds_averages_and_numbers_bottom_up():
    ivs = [
        Interval(0, 0, 1, 0, 1, np.array([0.0, 1.0, 0])),
        Interval(2, 0, 1, 0, 1, np.array([0.02, 1.0, 0])),
        Interval(1, 0, 1, 0, 1, np.array([0.5, 0.2, 0])),
    ]
    holds, counts, hold_of = merge_holds(ivs, 0.1)
    np.testing.assert_allclose(holds, [[0.5, 0.2, 0], [0.01, 1.0, 0]])
    assert counts.tolist() == [1, 2] and hold_of.tolist() == [1, 1, 0]


def _iv(limb: int, t0: float, t1: float) -> Interval:
    return Interval(limb, round(t0 * 10), round(t1 * 10), t0, t1, np.zeros(3))


def test_contact_sets_skip_transit_and_merge_regrips():
    # RF, LF, LH hold on; RH: hold 2, lifts at 0.2, back on hold 2 at 0.5, moves to hold 4 at 0.7-0.8
    ivs = [_iv(0, 0, 1), _iv(1, 0, 1), _iv(3, 0, 1), _iv(2, 0, 0.2), _iv(2, 0.5, 0.7), _iv(2, 0.8, 1)]
    sets = contact_sets(ivs, np.array([0, 1, 3, 2, 2, 4]), t_range=(0.0, 1.0))
    assert [s.holds for s in sets] == [(0, 1, 2, 3), (0, 1, 4, 3)]  # the re-grip of hold 2 is merged
    assert (sets[0].t_start, sets[0].t_end, sets[1].t_start, sets[1].t_end) == (0.0, 0.7, 0.8, 1.0)


def test_contact_sets_keep_the_instant_set_between_chained_moves():
    # RH moves 0.2 -> 0.5; LH lifts at 0.52 (0.02 s before... after RH lands): the set between is kept
    ivs = [_iv(0, 0, 1), _iv(1, 0, 1), _iv(2, 0, 0.2), _iv(2, 0.5, 1), _iv(3, 0, 0.48), _iv(3, 0.8, 1)]
    sets = contact_sets(ivs, np.array([0, 1, 2, 4, 3, 5]), t_range=(0.0, 1.0), overlap_s=0.1)
    assert [s.holds for s in sets] == [(0, 1, 2, 3), (0, 1, 4, 3), (0, 1, 4, 5)]
    assert sets[1].t_start == sets[1].t_end == pytest.approx(0.49)
    # moves overlapping by more than overlap_s are simultaneous: no set between them
    far = contact_sets(ivs, np.array([0, 1, 2, 4, 3, 5]), t_range=(0.0, 1.0), overlap_s=0.01)
    assert [s.holds for s in far] == [(0, 1, 2, 3), (0, 1, 4, 5)]


def test_limbs_arriving_from_nowhere_start_new_sets():
    ivs = [_iv(2, 0, 1), _iv(3, 0, 1), _iv(0, 0.4, 1)]  # hanging, then the right foot goes on
    sets = contact_sets(ivs, np.array([0, 1, 2]), t_range=(0.0, 1.0))
    assert [(s.holds, s.t_start, s.t_end) for s in sets] == [((-1, -1, 0, 1), 0.0, 0.4), ((2, -1, 0, 1), 0.4, 1.0)]


def test_bad_shapes_and_config():
    with pytest.raises(ValueError, match="expected"):
        detect_contacts(np.zeros(3), np.zeros((3, 4, 2)), np.zeros((3, 4)), ContactsConfig())
    with pytest.raises(ValueError, match="ends before it starts"):
        Interval(0, 5, 4, 1.0, 0.9, np.zeros(3))


def test_sets_before_the_first_and_after_the_last_hold_are_dropped():
    from pipeline.contacts._detect import _on_the_wall
    from pipeline.contacts._sets import ContactSetRow

    free, on = (-1, -1, -1, -1), (0, 1, -1, -1)
    sets = [
        ContactSetRow(free, 0.0, 0.5),
        ContactSetRow(on, 1.0, 2.0),
        ContactSetRow(free, 2.1, 2.2),
        ContactSetRow((0, 1, 2, -1), 2.5, 3.0),
        ContactSetRow(free, 3.5, 4.0),
    ]
    assert [s.t_start for s in _on_the_wall(sets)] == [1.0, 2.1, 2.5]
    assert _on_the_wall([ContactSetRow(free, 0.0, 1.0)]) == ()


def test_the_config_is_small_and_every_field_says_what_it_is():
    fields = ContactsConfig.model_fields
    assert len(fields) <= 15  # 41 before the contact model replaced the threshold chain
    assert all(f.description and len(f.description) > 40 for f in fields.values())
