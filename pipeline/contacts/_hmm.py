"""Two-state hidden Markov chain of one limb, *on a hold* or *moving*, decoded by Viterbi.

Pure functions over arrays: log emissions (N, 2) in, the most likely state path (N,) and the
posterior of *on* (N,) out. State 0 is *on*, 1 is *moving*; the chain starts in either with the
stationary probabilities of its transition matrix.
"""

from __future__ import annotations

import numpy as np
from scipy.special import logsumexp

__all__ = ["MOVING", "ON", "log_transitions", "posterior_on", "viterbi"]

ON, MOVING = 0, 1


def log_transitions(dt_s: float, mean_on_s: float, mean_moving_s: float) -> np.ndarray:
    """(2, 2) log transition matrix for frames ``dt_s`` apart whose states last ``mean_on_s`` and
    ``mean_moving_s`` on average (geometric durations: leave with probability dt / mean per frame)."""
    if dt_s <= 0 or mean_on_s <= 0 or mean_moving_s <= 0:
        raise ValueError(f"dt and mean durations must be > 0, got {dt_s}, {mean_on_s}, {mean_moving_s}")
    leave = np.clip([dt_s / mean_on_s, dt_s / mean_moving_s], 1e-9, 0.5)
    return np.log(np.array([[1 - leave[0], leave[0]], [leave[1], 1 - leave[1]]]))


def _log_start(log_a: np.ndarray) -> np.ndarray:
    a = np.exp(log_a)
    stationary = np.array([a[1, 0], a[0, 1]]) / (a[0, 1] + a[1, 0])
    return np.log(stationary)


def viterbi(log_emission: np.ndarray, log_a: np.ndarray) -> np.ndarray:
    """Most likely state path (N,) int of the chain ``log_a`` (2, 2) given ``log_emission`` (N, 2)."""
    log_emission = np.asarray(log_emission, float)
    if log_emission.ndim != 2 or log_emission.shape[1] != 2:
        raise ValueError(f"log_emission must be (N, 2), got {log_emission.shape}")
    n = len(log_emission)
    if n == 0:
        return np.zeros(0, int)
    score = _log_start(log_a) + log_emission[0]
    back = np.zeros((n, 2), int)
    for k in range(1, n):
        cand = score[:, None] + log_a  # from i (rows) to j (columns)
        back[k] = np.argmax(cand, axis=0)
        score = cand[back[k], [0, 1]] + log_emission[k]
    path = np.zeros(n, int)
    path[-1] = int(np.argmax(score))
    for k in range(n - 1, 0, -1):
        path[k - 1] = back[k, path[k]]
    return path


def posterior_on(log_emission: np.ndarray, log_a: np.ndarray) -> np.ndarray:
    """Posterior probability (N,) of *on* in each frame (forward-backward)."""
    n = len(log_emission)
    if n == 0:
        return np.zeros(0)
    fwd, bwd = np.zeros((n, 2)), np.zeros((n, 2))
    fwd[0] = _log_start(log_a) + log_emission[0]
    for k in range(1, n):
        fwd[k] = logsumexp(fwd[k - 1][:, None] + log_a, axis=0) + log_emission[k]
    for k in range(n - 2, -1, -1):
        bwd[k] = logsumexp(log_a + (log_emission[k + 1] + bwd[k + 1])[None, :], axis=1)
    joint = fwd + bwd
    return np.exp(joint[:, ON] - logsumexp(joint, axis=1))
