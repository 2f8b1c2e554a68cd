"""Contact ends refined by a change-point fit on the limb's track (measured, not the default)."""

from __future__ import annotations

import numpy as np

from pipeline.contacts._boundaries import refined_ends
from pipeline.contacts._intervals import Interval


def _track(rng: np.random.Generator, jitter_m: float) -> np.ndarray:
    """A limb moving at 3 cm a frame until frame 30, resting until 70, then moving again."""
    k = np.arange(100.0)
    x = np.where(k < 30, (k - 30) * 0.03, np.where(k > 70, (k - 70) * 0.03, 0.0))
    return np.stack([x, np.zeros(100), np.zeros(100)], axis=1) + rng.normal(0, jitter_m, (100, 3))


def _contact(first: int, last: int) -> Interval:
    return Interval(0, first, last, first / 30, last / 30, np.zeros(3))


def test_a_contact_decoded_short_gets_its_ends_back():
    t = np.arange(100) / 30
    joints = _track(np.random.default_rng(0), 0.003)
    (c,) = refined_ends([_contact(32, 68)], t, joints, np.ones(100), window=12)
    assert (c.first, c.last) == (30, 70) and c.t_start == t[30] and c.t_end == t[70]


def test_ends_on_a_still_limb_stay_and_unseen_frames_do_not_count():
    t = np.arange(100) / 30
    still = np.random.default_rng(1).normal(0, 0.003, (100, 3))  # jitter only: no change point to find
    (c,) = refined_ends([_contact(32, 68)], t, still, np.ones(100), window=12)
    assert (c.first, c.last) == (32, 68)
    joints = _track(np.random.default_rng(2), 0.003)
    joints[20:40] = np.nan  # the landing unseen: nothing to refine it with
    (c,) = refined_ends([_contact(40, 68)], t, joints, np.ones(100), window=12)
    assert c.first == 40 and c.last == 70
