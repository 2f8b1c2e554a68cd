"""Contacts from a decoded state path: trimmed to seen frames, cut at long unseen gaps unless the
limb reappears on the same spot."""

from __future__ import annotations

import numpy as np

from pipeline.contacts._decode import limb_contacts


def _path(second_spot: np.ndarray) -> tuple:
    n = 60
    t = np.arange(n) / 30
    states = np.zeros(n, int)  # the chain keeps the limb on throughout
    seen = np.ones(n, bool)
    seen[20:40] = False  # hidden for 20 frames, longer than a mean move (max_gap 10)
    points = np.zeros((n, 3))
    points[40:] = second_spot
    return t, states, seen, points, np.where(seen, 0.9, 0.1)


def test_a_limb_hidden_and_seen_again_on_its_hold_is_one_contact():
    t, states, seen, points, conf = _path(np.array([0.02, 0.0, 0.0]))
    contacts = limb_contacts(0, t, states, seen, points, conf, 0.5, radius_m=0.08, max_gap=10)
    assert [(c.first, c.last) for c in contacts] == [(0, 59)]


def test_a_limb_seen_again_elsewhere_is_two_contacts():
    t, states, seen, points, conf = _path(np.array([0.3, 0.0, 0.0]))
    contacts = limb_contacts(0, t, states, seen, points, conf, 0.5, radius_m=0.08, max_gap=10)
    assert [(c.first, c.last) for c in contacts] == [(0, 19), (40, 59)]
    np.testing.assert_allclose(contacts[1].position, [0.3, 0, 0])


def _short_excursion(excursion_frames: int, back_to: np.ndarray) -> tuple:
    """A limb on a spot for 30 frames, decoded *moving* for ``excursion_frames`` (its point 30 cm
    away), then on at ``back_to`` for 30 frames; seen throughout."""
    n = 60 + excursion_frames
    t = np.arange(n) / 30
    states = np.zeros(n, int)
    states[30 : 30 + excursion_frames] = 1
    points = np.zeros((n, 3))
    points[30 : 30 + excursion_frames] = [0.0, 0.3, 0.0]
    points[30 + excursion_frames :] = back_to
    return t, states, np.ones(n, bool), points, np.full(n, 0.9)


def test_a_short_move_back_to_the_spot_it_left_is_no_move():
    t, states, seen, points, conf = _short_excursion(3, np.array([0.03, 0.0, 0.0]))
    contacts = limb_contacts(0, t, states, seen, points, conf, 0.5, radius_m=0.08, max_gap=10)
    assert [(c.first, c.last) for c in contacts] == [(0, 62)]
    np.testing.assert_allclose(contacts[0].position, [0.0, 0.0, 0.0], atol=0.03)


def test_a_short_move_to_another_spot_and_a_long_one_back_are_moves():
    t, states, seen, points, conf = _short_excursion(3, np.array([0.2, 0.0, 0.0]))  # to another hold
    contacts = limb_contacts(0, t, states, seen, points, conf, 0.5, radius_m=0.08, max_gap=10)
    assert [(c.first, c.last) for c in contacts] == [(0, 29), (33, 62)]
    t, states, seen, points, conf = _short_excursion(11, np.zeros(3))  # away longer than a mean move
    contacts = limb_contacts(0, t, states, seen, points, conf, 0.5, radius_m=0.08, max_gap=10)
    assert [(c.first, c.last) for c in contacts] == [(0, 29), (41, 70)]
