"""Contacts from limb paths with known truth: intervals, merged holds, ordered sets, times."""

from __future__ import annotations

from itertools import pairwise

import numpy as np
import pytest

from pipeline.contacts import ContactsConfig, contact_sets, detect_contacts, merge_holds
from pipeline.contacts._stillness import Interval
from pipeline.contacts._timing import min_jerk

FPS = 30.0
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


def test_detects_every_contact_with_times_within_two_frames():
    """Straight minimum-jerk moves (arcing ones: see the next test) are timed within two frames."""
    t, xyz = _paths(arc_m=0.0)
    result = detect_contacts(t, xyz, np.ones((len(t), 4)), ContactsConfig())
    for limb, segs in TRUTH.items():
        got = [iv for iv in result.intervals if iv.limb == limb]
        assert len(got) == len(segs), (limb, got)
        for iv, (hold, a, b) in zip(got, segs, strict=True):
            np.testing.assert_allclose(iv.position[:2], HOLDS[hold], atol=0.01)
            assert abs(iv.t_start - a) <= 2 / FPS and abs(iv.t_end - b) <= 2 / FPS, (limb, iv, a, b)


def test_moves_are_timed_by_the_timing_points_when_given():
    """Contact points that run 3 frames ahead of the limb (as BlazePose's fingers and toes can) give
    early releases and landings; the fits on points that move with the limb (its joint) do not,
    while positions still come from the contact points."""
    t, xyz = _paths(arc_m=0.0)
    shifted = [np.interp(t + 3 / FPS, t, xyz[:, j, a]) for j in range(4) for a in range(3)]
    ahead = np.stack(shifted, 1).reshape(xyz.shape)
    ones, below = np.ones((len(t), 4)), xyz + np.array([0.0, -0.1, 0.0])  # a joint 10 cm below the contact point
    for timing, worst in ((None, 2.5), ((below, ones), 0.0)):
        result = detect_contacts(t, ahead, ones, ContactsConfig(), timing)
        per_limb = {limb: [iv for iv in result.intervals if iv.limb == limb] for limb in TRUTH}
        ends = [(iv, a, b) for limb, segs in TRUTH.items() for iv, (_, a, b) in zip(per_limb[limb], segs, strict=True)]
        moved = [(iv.t_start - a, iv.t_end - b) for iv, a, b in ends if 0 < a or b < 6.0]
        errors = np.abs([e for pair in moved for e in pair if abs(e) > 1e-9]) * FPS
        if timing is None:
            assert errors.max() >= worst, errors  # 3 frames early, less what the thresholds catch
        else:
            assert errors.max() <= 2.0, errors
        np.testing.assert_allclose(result.holds[:, 1].min(), 0.3, atol=0.02)  # positions: the contact points'
    with pytest.raises(ValueError, match="timing"):
        detect_contacts(t, xyz, ones, ContactsConfig(), (xyz[:, :2], ones[:, :2]))


def test_arcing_moves_are_found_with_landings_at_most_three_frames_early():
    """By halves (move_fit_whole false): a symmetric whole-move fit sees this skewed move land 3.2 frames early."""
    t, xyz = _paths(arc_m=0.1)  # a 10 cm arc on a 40 cm move: the fitted profile no longer matches exactly
    result = detect_contacts(t, xyz, np.ones((len(t), 4)), ContactsConfig(move_fit_whole=False))
    for limb, segs in TRUTH.items():
        got = [iv for iv in result.intervals if iv.limb == limb]
        assert len(got) == len(segs)
        for iv, (_, a, b) in zip(got, segs, strict=True):
            assert -3 / FPS <= iv.t_start - a <= 1 / FPS and abs(iv.t_end - b) <= 2 / FPS, (limb, iv, a, b)


def test_constant_speed_moves_without_the_fit():
    """A limb that leaves and lands at full speed (0.7 m/s): thresholds below that speed time it alone."""
    t, xyz = _paths(profile=lambda s: s, arc_m=0.0)
    config = ContactsConfig(move_fit=False, speed_on_mps=0.15, speed_off_mps=0.4, anchor_radius_m=0.05)
    result = detect_contacts(t, xyz, np.ones((len(t), 4)), config)
    for limb, segs in TRUTH.items():
        got = [iv for iv in result.intervals if iv.limb == limb]
        assert len(got) == len(segs)
        for iv, (_, a, b) in zip(got, segs, strict=True):
            assert abs(iv.t_start - a) <= 2 / FPS and abs(iv.t_end - b) <= 2 / FPS, (limb, iv, a, b)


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
    assert abs(result.sets[0].t_end - 1.0) <= 2 / FPS and abs(result.sets[1].t_start - 1.6) <= 2 / FPS
    assert abs(result.sets[1].t_end - 3.0) <= 2 / FPS and abs(result.sets[2].t_start - 3.6) <= 2 / FPS


def test_short_occlusions_are_bridged_but_long_ones_are_not():
    t, xyz = _paths()
    conf = np.ones((len(t), 4))
    conf[60:66, 1] = 0.0  # 0.2 s of LF occluded in the middle of its contact
    result = detect_contacts(t, xyz, conf, ContactsConfig())
    assert len([iv for iv in result.intervals if iv.limb == 1]) == 1
    conf[60:120, 1] = 0.0  # 2 s: the contact is split, the unknown part is not invented
    split = [iv for iv in detect_contacts(t, xyz, conf, ContactsConfig()).intervals if iv.limb == 1]
    assert len(split) == 2 and split[0].t_end < 2.0 and split[1].t_start >= 4.0


def test_a_moving_limb_makes_no_contact():
    t = np.arange(0, 3, 1 / FPS)
    xyz = np.zeros((len(t), 4, 3))
    xyz[:, :, 1] = 0.5 * t[:, None]  # every limb sliding up at 0.5 m/s
    assert detect_contacts(t, xyz, np.ones((len(t), 4)), ContactsConfig()).intervals == ()


def test_a_contact_cut_by_the_clip_start_needs_only_the_edge_dwell():
    """A hand still for 0.15 s from the first frame, then reaching away, was on its hold before the
    clip began (pan_tall's first right hand); the same 0.15 s pause mid-clip is no contact."""
    t = np.arange(0, 2.0, 1 / FPS)
    xyz = np.zeros((len(t), 4, 3))
    pause = (t >= 0.9) & (t < 1.05)
    xyz[:, 2, 1] = np.where(t < 0.15, 1.8, 1.8 + 1.0 * (t - 0.15))  # still, then 1 m/s up (mid-clip pause below)
    xyz[:, 3, 1] = np.where(t < 0.9, t, np.where(pause, 0.9, 0.9 + (t - 1.05)))
    found = detect_contacts(t, xyz, np.ones((len(t), 4)), ContactsConfig(move_fit=False)).intervals
    hands = [iv for iv in found if iv.limb == 2]
    assert len(hands) == 1 and hands[0].first == 0 and hands[0].t_end == pytest.approx(0.15, abs=2 / FPS)
    assert not [iv for iv in found if iv.limb == 3]
    strict = detect_contacts(t, xyz, np.ones((len(t), 4)), ContactsConfig(move_fit=False, min_edge_dwell_s=0.25))
    assert not [iv for iv in strict.intervals if iv.limb == 2]


def test_merge_holds_averages_and_numbers_bottom_up():
    ivs = [Interval(0, 0, 1, 0, 1, np.array([0.0, 1.0, 0])), Interval(2, 0, 1, 0, 1, np.array([0.02, 1.0, 0])),
           Interval(1, 0, 1, 0, 1, np.array([0.5, 0.2, 0]))]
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
    with pytest.raises(ValueError, match="expected xyz"):
        detect_contacts(np.zeros(3), np.zeros((3, 4, 2)), np.zeros((3, 4)), ContactsConfig())
    with pytest.raises(ValueError, match="hysteresis"):
        ContactsConfig(speed_on_mps=0.5, speed_off_mps=0.2)


def test_sets_before_the_first_and_after_the_last_hold_are_dropped():
    from pipeline.contacts._detect import _on_the_wall
    from pipeline.contacts._sets import ContactSetRow

    free, on = (-1, -1, -1, -1), (0, 1, -1, -1)
    sets = [ContactSetRow(free, 0.0, 0.5), ContactSetRow(on, 1.0, 2.0), ContactSetRow(free, 2.1, 2.2),
            ContactSetRow((0, 1, 2, -1), 2.5, 3.0), ContactSetRow(free, 3.5, 4.0)]
    assert [s.t_start for s in _on_the_wall(sets)] == [1.0, 2.1, 2.5]
    assert _on_the_wall([ContactSetRow(free, 0.0, 1.0)]) == ()


def test_still_position_is_the_median_of_the_still_frames():
    from pipeline.contacts import still_position

    path = np.zeros((10, 3))
    path[:, 0] = [0.3, 0.2, 0.1, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0, 0.0]  # arriving (not still), one glitch
    still = np.array([False, False, False, True, True, True, True, True, True, True])
    np.testing.assert_allclose(still_position(path, still), [0.0, 0.0, 0.0])
    assert still_position(path, np.zeros(10, bool))[0] == pytest.approx(0.0)  # too few still: all frames
    path[3:5] = np.nan
    np.testing.assert_allclose(still_position(path, still), [0.0, 0.0, 0.0])
