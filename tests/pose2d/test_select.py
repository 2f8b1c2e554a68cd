"""Choosing the climber among detected people, and picking the candidate to follow."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.pose2d import Detection, choose_climber, link_tracks, pick_candidate, track_score


def _person(hip, score=0.9, side=100.0):
    hip = np.asarray(hip, float)
    kps = np.array([hip, hip - [0.0, side / 2.5], hip, hip])
    return Detection(score, np.array([*hip - 10, *hip + 10]), kps)


def _samples(n=10):
    """A climber rising 20 px per sample at x=200 and a bystander standing still at x=500, lower."""
    return [(k / 10, [_person([500.0, 800.0], 0.95), _person([200.0, 700.0 - 20.0 * k])]) for k in range(n)]


def test_link_tracks_follows_each_person():
    tracks = link_tracks(_samples(), max_jump=0.5)
    assert len(tracks) == 2
    assert all(len(tr.t) == 10 for tr in tracks)
    xs = sorted({round(float(h[0])) for tr in tracks for h in tr.hip})
    assert xs == [200, 500]
    assert {len({round(float(h[0])) for h in tr.hip}) for tr in tracks} == {1}  # no identity switch


def test_the_rising_person_is_the_climber():
    tracks = link_tracks(_samples(), max_jump=0.5)
    best = choose_climber(tracks, n_samples=10, height_px=1000)
    assert best is not None and best.hip[0][0] == pytest.approx(200.0)
    scores = sorted(track_score(tr, n_samples=10, height_px=1000) for tr in tracks)
    assert scores[1] > scores[0]


def test_a_person_seen_once_scores_less_than_the_same_person_seen_always():
    (tr,) = link_tracks([(0.0, [_person([200.0, 500.0])]), (0.1, [_person([200.0, 500.0])])], max_jump=0.5)
    assert track_score(tr, n_samples=2, height_px=1000) > track_score(tr, n_samples=20, height_px=1000)


def test_no_tracks_no_climber():
    assert choose_climber([], n_samples=0, height_px=100) is None


def test_pick_candidate_box_anchor_and_default():
    a, b = _person([100.0, 100.0], 0.6), _person([400.0, 400.0], 0.9)
    assert pick_candidate([a, b]) is b  # most confident
    assert pick_candidate([a, b], box=(0.0, 0.0, 200.0, 200.0)) is a
    assert pick_candidate([a, b], box=(600.0, 600.0, 700.0, 700.0)) is None
    assert pick_candidate([a, b], anchor=np.array([120.0, 90.0]), gate_px=50.0) is a
    assert pick_candidate([a, b], anchor=np.array([250.0, 250.0]), gate_px=50.0) is None
    assert pick_candidate([], anchor=np.array([0.0, 0.0])) is None
