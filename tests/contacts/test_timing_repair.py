"""Move re-timing by minimum-jerk fits, same-hold bridging, extension to the clip's ends."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.contacts._repair import bridge_same_hold, extend_to_clip_ends
from pipeline.contacts._stillness import Interval
from pipeline.contacts._timing import fit_min_jerk, min_jerk, move_profile, refine_moves

FPS = 30.0


def _iv(limb, t, first, last, position) -> Interval:
    return Interval(limb, first, last, float(t[first]), float(t[last]), np.asarray(position, float))


def test_min_jerk_profile():
    tau = np.array([-1.0, 0.0, 0.5, 1.0, 2.0])
    np.testing.assert_allclose(min_jerk(tau), [0.0, 0.0, 0.5, 1.0, 1.0])
    assert np.all(np.diff(min_jerk(np.linspace(0, 1, 50))) > 0)


def test_fit_min_jerk_recovers_start_and_duration():
    t = np.arange(0, 2, 1 / FPS)
    progress = min_jerk((t - 0.7) / 0.55) + np.random.default_rng(0).normal(0, 0.01, len(t))
    t0, duration, rms = fit_min_jerk(t, progress, t_half=1.0, duration=0.3)
    assert abs(t0 - 0.7) < 0.5 / FPS and abs(duration - 0.55) < 1 / FPS and rms < 0.02


def _move(noise: float = 0.003) -> tuple[np.ndarray, np.ndarray]:
    """A hand on (0, 1) until 1.0 s, moving to (0.4, 1.3) by 1.6 s (minimum jerk), then still."""
    t = np.arange(0, 3, 1 / FPS)
    s = min_jerk((t - 1.0) / 0.6)[:, None]
    path = np.array([0.0, 1.0, 0.0]) + s * np.array([0.4, 0.3, 0.0])
    return t, path + np.random.default_rng(1).normal(0, noise, path.shape) * [1, 1, 0]


def test_refine_moves_times_release_and_landing():
    t, path = _move()
    late = [_iv(2, t, 0, 36, [0, 1, 0]), _iv(2, t, 44, 89, [0.4, 1.3, 0])]  # as thresholds see it: 1.2 s, 1.47 s
    a, b = refine_moves(t, path, late, margin_s=0.3, min_move_m=0.05, max_rms=0.1, max_shift_s=0.1, max_adjust_s=0.3)
    assert abs(a.t_end - 1.0) < 1 / FPS and abs(b.t_start - 1.6) < 1 / FPS
    assert t[a.last] <= a.t_end < t[a.last + 1] and t[b.first - 1] < b.t_start <= t[b.first]  # frames follow
    kept = refine_moves(t, path, late, margin_s=0.3, min_move_m=0.05, max_rms=0.1, max_shift_s=0.1, max_adjust_s=0.05)
    assert kept == late  # a fit that moves a time too far is not trusted


def test_refine_moves_never_inverts_a_short_contact():
    """A contact seen on one frame before the fitted landing (the gym clip had one) keeps t_start <= t_end."""
    t, path = _move()
    late = [_iv(2, t, 0, 36, [0, 1, 0]), _iv(2, t, 44, 44, [0.4, 1.3, 0])]  # landing fit ~1.6 s > 1.47 s
    out = refine_moves(t, path, late, margin_s=0.3, min_move_m=0.05, max_rms=0.1, max_shift_s=0.1, max_adjust_s=0.3)
    assert all(iv.t_start <= iv.t_end and iv.first <= iv.last for iv in out)


def test_refine_moves_leaves_short_moves_and_bad_fits():
    t, path = _move()
    late = [_iv(2, t, 0, 36, [0, 1, 0]), _iv(2, t, 44, 89, [0.4, 1.3, 0])]
    assert refine_moves(t, path, late, margin_s=0.3, min_move_m=1.0, max_rms=0.1, max_shift_s=0.1,
                        max_adjust_s=0.3) == late  # fmt: skip
    noisy = path + np.random.default_rng(2).normal(0, 0.2, path.shape)
    assert refine_moves(t, noisy, late, margin_s=0.3, min_move_m=0.05, max_rms=0.05, max_shift_s=0.1,
                        max_adjust_s=0.3) == late  # fmt: skip


def test_bridge_same_hold_joins_a_glitch_but_not_a_real_release():
    t = np.arange(0, 2, 1 / FPS)
    path = np.zeros((len(t), 3))
    path[28:32, 0] = 0.04  # a 4 cm glitch
    parts = [_iv(0, t, 0, 27, [0, 0, 0]), _iv(0, t, 32, 59, [0, 0, 0])]
    (joined,) = bridge_same_hold(path, parts, same_m=0.1, stray_m=0.06)
    assert (joined.first, joined.last) == (0, 59)
    path[28:32, 0] = 0.12  # the hand really left (12 cm) and came back
    assert bridge_same_hold(path, parts, same_m=0.1, stray_m=0.06) == parts
    path[28:32] = np.nan  # unknown in between (a long occlusion): not invented
    assert bridge_same_hold(path, parts, same_m=0.1, stray_m=0.06) == parts


def test_extend_to_clip_ends():
    t = np.arange(0, 2, 1 / FPS)
    path = np.zeros((len(t), 3))
    (iv,) = extend_to_clip_ends(t, path, [_iv(1, t, 3, 55, [0, 0, 0])], edge_s=0.2, radius_m=0.05)
    assert (iv.first, iv.last, iv.t_start, iv.t_end) == (0, 59, 0.0, pytest.approx(t[-1]))
    far = [_iv(1, t, 10, 40, [0, 0, 0])]  # 0.33 s from the start: a real arrival
    assert extend_to_clip_ends(t, path, far, edge_s=0.2, radius_m=0.05) == far
    assert extend_to_clip_ends(t, path, [], edge_s=0.2, radius_m=0.05) == []


def test_move_profile_orders_and_errors():
    tau = np.linspace(-0.5, 1.5, 41)
    np.testing.assert_allclose(move_profile(tau, 3.0), min_jerk(tau))
    u = np.clip(tau, 0, 1)
    np.testing.assert_allclose(move_profile(tau, 2.0), 3 * u**2 - 2 * u**3, atol=1e-12)  # smoothstep
    np.testing.assert_allclose(move_profile(0.5, 4.2), 0.5)  # symmetric
    assert move_profile(0.1, 5.0) < move_profile(0.1, 3.0)  # a higher order starts flatter
    with pytest.raises(ValueError, match="order must be >= 1"):
        move_profile(tau, 0.5)


def _profile_move(order: float, noise: float = 0.002) -> tuple[np.ndarray, np.ndarray]:
    """A straight 40 cm move from 1.0 s to 1.5 s with the ``order`` profile (at 25 fps)."""
    t = np.arange(0, 3, 1 / 25)
    s = move_profile((t - 1.0) / 0.5, order)[:, None]
    path = np.array([0.0, 1.0, 0.0]) + s * np.array([0.0, 0.4, 0.0])
    return t, path + np.random.default_rng(3).normal(0, noise, path.shape) * [1, 1, 0]


def test_whole_move_fit_recovers_both_ends_with_its_profile():
    t, path = _profile_move(4.2)
    late = [_iv(2, t, 0, 28, [0, 1, 0]), _iv(2, t, 35, 74, [0, 1.4, 0])]  # thresholds: 1.12 s, 1.40 s
    kw = dict(margin_s=0.3, min_move_m=0.05, max_rms=0.1, max_shift_s=0.1, max_adjust_s=0.2)
    a, b = refine_moves(t, path, late, order=4.2, **kw)
    assert abs(a.t_end - 1.0) < 0.25 / 25 and abs(b.t_start - 1.5) < 0.25 / 25
    a3, b3 = refine_moves(t, path, late, order=3.0, **kw)  # min jerk on a flatter move: both ends inside
    assert a3.t_end - 1.0 > 0.5 / 25 and 1.5 - b3.t_start > 0.5 / 25
    ah, bh = refine_moves(t, path, late, order=4.2, whole=False, **kw)  # halves: same profile, also close
    assert abs(ah.t_end - 1.0) < 1 / 25 and abs(bh.t_start - 1.5) < 1 / 25


def test_refine_moves_fits_from_where_a_drifting_point_rests():
    """A pose point that slid 18 cm across the move's direction during its contact (after 0.5 s of 1 s)
    and rests there before the move: the move is fitted from where the limb rests just before it,
    not from the contact's median position, and re-timed within a frame."""
    t, path = _move()
    across = np.array([-0.6, 0.8, 0.0]) * 0.18
    offset = np.where(t < 1.0, np.clip((t - 0.3) / 0.2, 0, 1), 1.0 - min_jerk((t - 1.0) / 0.6))[:, None] * across
    path = path + offset
    late = [_iv(2, t, 0, 36, [0, 1, 0]), _iv(2, t, 44, 89, [0.4, 1.3, 0])]
    a, b = refine_moves(t, path, late, margin_s=0.3, min_move_m=0.05, max_rms=0.1, max_shift_s=0.1, max_adjust_s=0.3)
    assert abs(a.t_end - 1.0) < 1 / FPS and abs(b.t_start - 1.6) < 1 / FPS
