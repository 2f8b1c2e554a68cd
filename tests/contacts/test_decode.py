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
