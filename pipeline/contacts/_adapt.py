"""The contact model adapted to one clip: its emissions re-estimated on the clip itself (MAP-EM).

How fast a resting limb's points seem to move depends on the clip: its resolution, how far the
camera is, how well the wall mapping holds. The fitted emissions are a prior; a few rounds of
expectation-maximisation over the clip's own frames (all four limbs; the state posteriors from
forward-backward) move each state's mean and standard deviation towards what this clip shows,
weighted against the prior as if the prior had been seen in ``prior_frames`` frames (conjugate
normal updates). The transitions are not adapted: a clip is too short to estimate durations.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from pipeline.contacts._hmm import log_transitions, posterior_on
from pipeline.contacts._intervals import frame_step
from pipeline.contacts._model import MIN_SD, ContactModel

__all__ = ["ADAPT_ROUNDS", "adapt_to_clip"]

#: Rounds of expectation-maximisation.
ADAPT_ROUNDS = 5


def adapt_to_clip(
    model: ContactModel, t: np.ndarray, features: np.ndarray, weights: np.ndarray, prior_frames: float
) -> ContactModel:
    """``model`` with its emissions adapted to one clip's ``features`` / ``weights`` (N, L, F) in the
    model's feature order; ``prior_frames`` <= 0 returns ``model`` unchanged."""
    if prior_frames <= 0 or len(t) < 2:
        return model
    log_a = log_transitions(frame_step(t), model.mean_on_s, model.mean_moving_s)
    x = np.where(np.isfinite(features), features, 0.0)
    w = np.where(np.isfinite(features), np.clip(weights, 0.0, 1.0), 0.0)
    mean0, var0 = np.asarray(model.mean, float), np.asarray(model.sd, float) ** 2
    adapted = model
    for _ in range(ADAPT_ROUNDS):
        on = np.stack(
            [posterior_on(adapted.log_emissions(features[:, j], weights[:, j]), log_a) for j in range(x.shape[1])], 1
        )
        mean, var = np.empty_like(mean0), np.empty_like(var0)
        for state, gamma in enumerate((on, 1.0 - on)):
            g = gamma[..., None] * w  # (N, L, F)
            n = g.sum(axis=(0, 1))
            mean[state] = (prior_frames * mean0[state] + (g * x).sum(axis=(0, 1))) / (prior_frames + n)
            scatter = (g * (x - mean[state]) ** 2).sum(axis=(0, 1))
            var[state] = (prior_frames * (var0[state] + (mean0[state] - mean[state]) ** 2) + scatter) / (
                prior_frames + n
            )
        adapted = replace(model, mean=mean, sd=np.maximum(np.sqrt(var), MIN_SD))
    return adapted
