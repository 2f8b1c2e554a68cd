"""A contact's position from the frames in which the pose model saw the limb (``sure_position``)."""

from __future__ import annotations

import numpy as np

from pipeline.contacts import ContactsConfig, detect_contacts
from pipeline.contacts._intervals import sure_position


def test_occluded_frames_do_not_place_the_hold():
    points = np.zeros((10, 3))
    points[6:] = [0.0, 0.15, 0.0]  # occluded: the point wanders 15 cm up
    visibility = np.array([0.7] * 6 + [0.2] * 4)
    np.testing.assert_allclose(sure_position(points, visibility, 0.5), 0.0)
    assert sure_position(points, np.full(10, 0.3), 0.5) is None  # never seen: no better position
    points[0] = np.nan
    visibility[1:6] = 0.2  # one finite seen frame only
    assert sure_position(points, visibility, 0.5) is None


def test_detect_contacts_places_a_half_occluded_hand_where_it_was_seen():
    """A hand on a hold for 2 s, occluded after 0.6 s, its point 12 cm up meanwhile: the contact is
    one (the wander is slow), and its hold is where the hand was seen."""
    t = np.arange(50) / 25.0
    xyz = np.repeat(np.array([[0.0, 0.4, 0.0], [0.4, 0.4, 0.0], [0.0, 1.6, 0.0], [0.5, 1.6, 0.0]])[None], 50, 0)
    confidence = np.full((50, 4), 0.9)
    confidence[15:, 2] = 0.3
    xyz[15:, 2, 1] += np.minimum(np.arange(35) * 0.01, 0.12)  # creeps up 1 cm per frame, then stays
    seen = detect_contacts(t, xyz, confidence, ContactsConfig())
    everywhere = detect_contacts(t, xyz, confidence, ContactsConfig(position_min_visibility=0.0))
    hand = [iv for iv in seen.intervals if iv.limb == 2]
    assert abs(hand[0].position[1] - 1.6) < 0.005, hand
    assert max(abs(iv.position[1] - 1.6) for iv in everywhere.intervals if iv.limb == 2) > 0.02
