"""The contact model: per-state emission densities of the limb features and mean state durations.

Each feature (``_features.FEATURES``: log10 speeds) is Gaussian in each state, *on* and *moving*;
features are combined as independent, each frame's log-likelihood weighted by how sure the pose
model is of the limb (its visibility to the power ``visibility_power``, 0 where the feature is
unknown) and scaled by one
``emission_scale`` that accounts for the features' correlation from frame to frame. The chain's
transitions come from the mean time a limb stays on a hold and the mean time a move lasts
(``_hmm.log_transitions``). On a clip, the emissions are first adapted to it (``_adapt``,
``adapt_prior_frames``: how much the fitted ones weigh against the clip's own frames). All
parameters are fitted on labelled clips by ``fit_contact_model`` (``scripts/fit_contact_model.py``)
and shipped in ``contact_model.json``.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from pipeline.contacts._hmm import MOVING, ON
from pipeline.contacts._intervals import runs_of
from pipeline.contacts._model_file import DEFAULT_MODEL_PATH, model_digest
from pipeline.errors import ConfigError

__all__ = [
    "DEFAULT_MODEL_PATH",
    "ContactModel",
    "LabelledLimb",
    "fit_contact_model",
    "load_contact_model",
    "model_digest",
]

#: Floor of an emission's standard deviation (log10 m/s): a feature never becomes certain.
MIN_SD = 0.05


@dataclass(frozen=True)
class ContactModel:
    """Fitted parameters. ``mean``, ``sd``: (2, F) per state (on, moving) and feature, log10 m/s."""

    features: tuple[str, ...]
    mean: np.ndarray
    sd: np.ndarray
    mean_on_s: float
    mean_moving_s: float
    emission_scale: float
    adapt_prior_frames: float = 0.0
    visibility_power: float = 1.0
    fitted_on: tuple[str, ...] = ()
    notes: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        shape = (2, len(self.features))
        if np.shape(self.mean) != shape or np.shape(self.sd) != shape:
            raise ValueError(f"mean and sd must be {shape}, got {np.shape(self.mean)}, {np.shape(self.sd)}")
        if not (np.all(np.asarray(self.sd) > 0) and self.mean_on_s > 0 and self.mean_moving_s > 0):
            raise ValueError("contact model: sd and mean durations must be > 0")

    def log_emissions(self, features: np.ndarray, weights: np.ndarray) -> np.ndarray:
        """(N, 2) log-likelihood of each frame's ``features`` (N, F) in each state; ``weights`` (N, F)
        in [0, 1] (0 or a NaN feature: no evidence)."""
        x = np.asarray(features, float)
        w = np.where(np.isfinite(x), np.clip(weights, 0.0, 1.0) ** self.visibility_power, 0.0)
        x = np.where(np.isfinite(x), x, 0.0)
        z = (x[:, None, :] - self.mean[None]) / self.sd[None]
        ll = -0.5 * z**2 - np.log(self.sd)[None]
        return self.emission_scale * np.sum(w[:, None, :] * ll, axis=2)

    def to_json(self) -> str:
        d = asdict(self)
        d["mean"], d["sd"] = np.round(self.mean, 4).tolist(), np.round(self.sd, 4).tolist()
        return json.dumps(d, indent=1) + "\n"


def load_contact_model(path: Path | None = None) -> ContactModel:
    """The model in ``path`` (default: the shipped ``contact_model.json``).

    Raises
    ------
    ConfigError
        The file is missing or not a contact model.
    """
    path = DEFAULT_MODEL_PATH if path is None else Path(path)
    try:
        d = json.loads(path.read_text())
        return ContactModel(features=tuple(d["features"]), mean=np.array(d["mean"], float),
                            sd=np.array(d["sd"], float), mean_on_s=float(d["mean_on_s"]),
                            mean_moving_s=float(d["mean_moving_s"]), emission_scale=float(d["emission_scale"]),
                            adapt_prior_frames=float(d.get("adapt_prior_frames", 0.0)),
                            visibility_power=float(d.get("visibility_power", 1.0)),
                            fitted_on=tuple(d.get("fitted_on", ())), notes=d.get("notes", {}))  # fmt: skip
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise ConfigError(f"contacts: cannot read the contact model {path}: {e}; refit it with "
                         "scripts/fit_contact_model.py or set contacts.model to a valid file") from e  # fmt: skip


@dataclass(frozen=True)
class LabelledLimb:
    """One limb of one labelled clip: ``features`` / ``weights`` (N, F), ``states`` (N,) int
    (0 on, 1 moving, −1 unknown), frame step ``dt`` s, the clip's name, and how much each of its
    frames counts in the fit (``weight``: e.g. each clip the same in all, whatever its length)."""

    clip: str
    limb: int
    features: np.ndarray
    weights: np.ndarray
    states: np.ndarray
    dt: float
    weight: float = 1.0


def _runs(states: np.ndarray, value: int) -> list[int]:
    """Lengths (frames) of the runs of ``value`` bounded on both sides by a known other state."""
    n = len(states)
    return [b - a + 1 for a, b in runs_of(states == value)
            if a > 0 and b < n - 1 and states[a - 1] >= 0 and states[b + 1] >= 0]  # fmt: skip


def fit_contact_model(samples: list[LabelledLimb], features: tuple[str, ...], *, emission_scale: float,
                      feature_index: dict[str, int], adapt_prior_frames: float = 0.0,
                      visibility_power: float = 1.0) -> ContactModel:  # fmt: skip
    """Maximum-likelihood emissions (weighted means and standard deviations per state and
    feature) and mean durations from the labelled frames of ``samples``; ``feature_index`` maps a
    feature name to its column in the samples' arrays."""
    cols = [feature_index[f] for f in features]
    mean, sd = np.zeros((2, len(cols))), np.zeros((2, len(cols)))
    for state in (ON, MOVING):
        for c, col in enumerate(cols):
            x = np.concatenate([s.features[s.states == state, col] for s in samples])
            w = np.concatenate([s.weight * s.weights[s.states == state, col] for s in samples])
            ok = np.isfinite(x) & (w > 0)
            if ok.sum() < 10:
                raise ValueError(f"contact model: too few labelled frames ({ok.sum()}) of state {state} "
                                 f"for {features[c]}")  # fmt: skip
            mean[state, c] = np.average(x[ok], weights=w[ok])
            sd[state, c] = max(MIN_SD, float(np.sqrt(np.average((x[ok] - mean[state, c]) ** 2, weights=w[ok]))))
    on = [(n * s.dt, s.weight) for s in samples for n in _runs(s.states, ON)]
    moving = [(n * s.dt, s.weight) for s in samples for n in _runs(s.states, MOVING)]
    if not on or not moving:
        raise ValueError("contact model: the labels hold no complete on-hold interval or move")
    mean_on, mean_moving = (float(np.average([d for d, _ in r], weights=[w for _, w in r])) for r in (on, moving))
    return ContactModel(features, mean, sd, mean_on, mean_moving, float(emission_scale),
                        float(adapt_prior_frames), float(visibility_power),
                        tuple(sorted({s.clip for s in samples})))  # fmt: skip
