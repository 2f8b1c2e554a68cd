"""The two-state chain: Viterbi against brute force, posteriors, transitions."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from pipeline.contacts._hmm import _log_start, log_transitions, posterior_on, viterbi


def _path_score(path, ll, log_a) -> float:
    steps = sum(log_a[a, b] + ll[k + 1, b] for k, (a, b) in enumerate(itertools.pairwise(path)))
    return float(_log_start(log_a)[path[0]] + ll[0, path[0]] + steps)


def test_viterbi_is_the_best_path_by_brute_force():
    rng = np.random.default_rng(3)
    log_a = log_transitions(1 / 30, 1.0, 0.3)
    for _ in range(20):
        ll = rng.normal(0, 2, (8, 2))
        best = max(itertools.product((0, 1), repeat=8), key=lambda p: _path_score(p, ll, log_a))
        assert tuple(viterbi(ll, log_a)) == best


def test_strong_evidence_wins_and_short_blips_are_smoothed():
    log_a = log_transitions(1 / 30, 2.0, 0.4)
    ll = np.zeros((60, 2))
    ll[:, 0] = 1.0  # on everywhere, except a 2-frame blip and a 20-frame move
    ll[10:12] = [-1.0, 1.0]
    ll[30:50] = [-3.0, 3.0]
    path = viterbi(ll, log_a)
    assert path[:30].tolist() == [0] * 30 and path[30:50].tolist() == [1] * 20 and path[50:].tolist() == [0] * 10
    post = posterior_on(ll, log_a)
    assert post[5] > 0.99 and post[40] < 0.01 and np.all((post >= 0) & (post <= 1))


def test_transitions_are_checked():
    with pytest.raises(ValueError, match="> 0"):
        log_transitions(0.0, 1.0, 1.0)
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        viterbi(np.zeros((3, 3)), log_transitions(0.1, 1.0, 1.0))
    assert viterbi(np.zeros((0, 2)), log_transitions(0.1, 1.0, 1.0)).shape == (0,)
