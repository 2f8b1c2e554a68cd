"""Fitting the contact model, its file, and its adaptation to a clip."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pipeline.contacts import ContactModel, LabelledLimb, fit_contact_model, load_contact_model, model_digest
from pipeline.contacts._adapt import adapt_to_clip
from pipeline.errors import ConfigError


def _sample(rng, n=600, on=(-1.2, 0.2), moving=(0.1, 0.3), weight=1.0, clip="a"):
    states = np.zeros(n, int)
    for k in range(n // 60):
        states[k * 60 + 45 : k * 60 + 60] = 1  # 1.5 s on, 0.5 s moving at 30 fps
    x = np.where(states == 0, rng.normal(*on, n), rng.normal(*moving, n))
    return LabelledLimb(clip, 0, x[:, None], np.ones((n, 1)), states, 1 / 30, weight)


def test_fit_recovers_the_emissions_and_durations():
    model = fit_contact_model([_sample(np.random.default_rng(0))], ("f",), emission_scale=0.5, feature_index={"f": 0})
    np.testing.assert_allclose(model.mean[:, 0], [-1.2, 0.1], atol=0.06)  # 450 and 150 samples
    np.testing.assert_allclose(model.sd[:, 0], [0.2, 0.3], atol=0.05)
    assert model.mean_on_s == pytest.approx(1.5, abs=0.05) and model.mean_moving_s == pytest.approx(0.5, abs=0.05)


def test_weights_make_each_clip_count_the_same():
    rng = np.random.default_rng(1)
    a, b = _sample(rng, on=(-1.0, 0.1), clip="a"), _sample(rng, n=1200, on=(-0.5, 0.1), clip="b")
    equal = [LabelledLimb(s.clip, 0, s.features, s.weights, s.states, s.dt, 1 / len(s.states)) for s in (a, b)]
    model = fit_contact_model(equal, ("f",), emission_scale=1.0, feature_index={"f": 0})
    assert model.mean[0, 0] == pytest.approx(-0.75, abs=0.03)


def test_too_few_labels_are_an_error():
    s = _sample(np.random.default_rng(2), n=8)
    with pytest.raises(ValueError, match="too few labelled frames"):
        fit_contact_model([s], ("f",), emission_scale=1.0, feature_index={"f": 0})


def test_the_file_round_trips_and_bad_files_name_the_fix(tmp_path):
    model = fit_contact_model([_sample(np.random.default_rng(3))], ("f",), emission_scale=0.5, feature_index={"f": 0})
    path = tmp_path / "m.json"
    path.write_text(model.to_json())
    back = load_contact_model(path)
    np.testing.assert_allclose(back.mean, model.mean, atol=1e-4)
    assert back.features == ("f",) and back.emission_scale == 0.5 and model_digest(path) != model_digest()
    path.write_text(json.dumps({"features": ["f"]}))
    with pytest.raises(ConfigError, match=r"fit_contact_model\.py"):
        load_contact_model(path)
    with pytest.raises(ValueError, match="must be"):
        ContactModel(("f", "g"), np.zeros((2, 1)), np.ones((2, 1)), 1.0, 1.0, 1.0)


def test_the_shipped_model_loads_and_says_how_it_was_fitted():
    model = load_contact_model()
    assert model.fitted_on and "chosen_by" in model.notes and np.all(model.sd > 0)
    assert np.all(model.mean[0] < model.mean[1])  # resting limbs are slower than moving ones, in every feature


def test_adaptation_moves_the_emissions_towards_the_clip():
    rng = np.random.default_rng(4)
    prior = ContactModel(("f",), np.array([[-1.5], [0.0]]), np.array([[0.2], [0.3]]), 1.5, 0.5, 0.5)
    clip = _sample(rng, on=(-0.9, 0.2))  # this clip's resting limbs jitter more
    t = np.arange(len(clip.states)) / 30
    f, w = clip.features[:, None, :], clip.weights[:, None, :]
    assert adapt_to_clip(prior, t, f, w, 0.0) is prior
    adapted = adapt_to_clip(prior, t, f, w, 50.0)
    assert -1.0 < adapted.mean[0, 0] < -0.8
    assert abs(adapt_to_clip(prior, t, f, w, 1e6).mean[0, 0] + 1.5) < 0.01  # a strong prior stays put
