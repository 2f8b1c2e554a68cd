"""Where the held-out contact errors come from: every missed and false event of the real clips.

Usage::

    python scripts/contact_errors.py [--work /tmp/fit_contacts] [--out errors.json]

Each real clip is decoded with the model fitted without it (``fit_contact_model.fitted``, the
shipped model's features and emission scale), as ``scripts/fit_contact_model.py`` scores it. For
each limb it lists:

- every missed labelled event (``kind``, ``frame``): the labelled contact's length (frames), the
  pose model's mean visibility of the limb within ±3 frames, and what the decoder did: ``contact
  missed`` (on in under 30 % of the contact's frames), ``moves merged`` (on in over 70 % of the
  labelled move next to the event), ``off by N`` (the nearest detected event of that kind within
  10 frames), else ``other``;
- every false event: whether the labels have the limb on there (a contact broken in pieces) and
  the visibility;
- on clips whose ``fixtures/labels/<clip>_holds.csv`` gives each hold's pixel position, for each
  labelled contact the median pixel distance of the limb's contact point and of its twin's (the
  other foot or hand) from the hold, and the share of frames in which the twin is closer: left
  and right swapped, or both limbs on one hold.

And, per clip, what the timing of the contacts' ends owes to the evidence:

- ``timing_bias``: the median signed error (detected − labelled frame) of the landings and
  releases matched within 10 frames (a landing found late and a release found early shorten the
  contact);
- ``boundary_profile``: around the labelled landings and releases (offsets −6..6 frames), the
  share of events at which each feature alone favours *on* (its Gaussian log-likelihood under the
  held-out model), and at which the decoded contacts are on: where a feature steps later than the
  label, its window or what it sees lags the limb;
- ``one_euro_lag_frames``: how far pose2d's One-Euro landmarks lag its raw ones on the limbs' last
  joints in the labelled moves (the lag, in quarter frames up to 3, that best aligns them; the
  contacts read the raw landmarks).

Prints one JSON object (and writes ``--out``).
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fit_contact_model import LABELS, fitted, labelled_clips, samples

from pipeline.cache import Artefact
from pipeline.contacts import LIMBS, ContactsConfig, detect_contacts, load_contact_model
from pipeline.contacts._events import boundary_profile, event_errors, signed_timing_errors
from pipeline.contacts._features import FEATURES
from pipeline.pose2d import contact_points, load_pose2d

TWIN = (1, 0, 3, 2)
#: BlazePose indices of the limbs' last joints, in LIMBS order (ankles, wrists).
LAST_JOINTS = (28, 27, 16, 15)


def feature_verdicts(clip: dict, model) -> dict[str, np.ndarray]:
    """Per model feature, (N, 4): 1 where the feature alone favours *on*, 0 *moving*, NaN unknown."""
    out = {}
    for q, name in enumerate(model.features):
        x = clip["features"][:, :, FEATURES.index(name)]
        ll = -0.5 * ((x[..., None] - model.mean[:, q]) / model.sd[:, q]) ** 2 - np.log(model.sd[:, q])
        known = np.isfinite(x) & (clip["weights"][:, :, FEATURES.index(name)] > 0)
        out[name] = np.where(known, (ll[..., 0] > ll[..., 1]).astype(float), np.nan)
    return out


def one_euro_lag_frames(raw: np.ndarray, smoothed: np.ndarray, moving: np.ndarray) -> float:
    """The lag (frames, 0..3 by quarters) that best aligns ``smoothed`` (N, L, 2) px with ``raw``
    shifted by it (linear interpolation), by the median distance over the ``moving`` (N, L) frames."""
    k = np.arange(len(raw))
    best = (np.inf, 0.0)
    for lag in np.arange(0.0, 3.01, 0.25):
        lo = np.clip(np.floor(k - lag).astype(int), 0, len(k) - 1)
        f = (k - lag - np.floor(k - lag))[:, None, None]
        shifted = raw[lo] * (1 - f) + raw[np.clip(lo + 1, 0, len(k) - 1)] * f
        err = np.linalg.norm(smoothed - shifted, axis=2)
        ok = moving & np.isfinite(err) & (k[:, None] >= 3)
        if ok.any() and float(np.median(err[ok])) < best[0]:
            best = (float(np.median(err[ok])), float(lag))
    return best[1]


def twin_check(name: str, points_px: np.ndarray) -> list[dict]:
    """Per labelled contact on a hold with a pixel position: the limb's and its twin's distance from it."""
    holds_csv = LABELS / f"{name}_holds.csv"
    if not holds_csv.is_file():
        return []
    with open(holds_csv, newline="") as f:
        holds = {r["id"]: np.array([float(r["x_px"]), float(r["y_px"])]) for r in csv.DictReader(f)}
    out = []
    with open(LABELS / f"{name}_intervals.csv", newline="") as f:
        for r in csv.DictReader(f):
            if r["hold"] not in holds:
                continue
            j, a, b = LIMBS.index(r["limb"]), int(r["first_frame"]), int(r["last_frame"])
            own = np.linalg.norm(points_px[a : b + 1, j, :2] - holds[r["hold"]], axis=1)
            twin = np.linalg.norm(points_px[a : b + 1, TWIN[j], :2] - holds[r["hold"]], axis=1)
            out.append({"limb": r["limb"], "hold": r["hold"], "frames": [a, b],
                        "own_px": round(float(np.nanmedian(own)), 1), "twin_px": round(float(np.nanmedian(twin)), 1),
                        "twin_closer_share": round(float(np.mean(twin < own)), 2)})  # fmt: skip
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--work", type=Path, default=Path("/tmp/fit_contacts"))
    p.add_argument("--out", type=Path, default=None)
    args = p.parse_args()
    shipped = load_contact_model()
    hyper = {"features": shipped.features, "emission_scale": shipped.emission_scale, "adapt_prior_frames": 0.0,
             "synthetic_weight": 0.0, "visibility_power": shipped.visibility_power}  # fmt: skip
    contacts = ContactsConfig()
    clips = labelled_clips(args.work)
    result = {"hyper": {**hyper, "features": list(hyper["features"])}, "clips": {}}
    for k, c in enumerate(clips):
        if not c["real"]:
            continue
        train = [s for i, o in enumerate(clips) if i != k for s in samples(o, contacts, hyper["synthetic_weight"])]
        model = fitted(train, hyper)
        samples(c, contacts)  # the clip's own features, for the boundary profile
        found = detect_contacts(c["t"], c["xyz"], c["confidence"], contacts, joints=c["joints"],
                                flow_speed=c["flow"], model=model)  # fmt: skip
        confidence = np.nan_to_num(c["confidence"])
        limbs = {LIMBS[j]: event_errors(found.hold_per_frame[:, j] >= 0, c["labels"][:, j], confidence[:, j])
                 for j in range(4)}  # fmt: skip
        pose = load_pose2d(Artefact("pose2d", "", args.work / c["name"] / "pose2d"))
        px = contact_points(pose.landmarks_raw, foot_reach=contacts.foot_reach, hand_reach=contacts.hand_reach)
        on = found.hold_per_frame >= 0
        bias = {kind: float(np.median(e)) if e else None for kind, e in signed_timing_errors(on, c["labels"]).items()}
        profile = {name: boundary_profile(v, c["labels"]) for name, v in feature_verdicts(c, model).items()}
        profile["decoded"] = boundary_profile(on.astype(float), c["labels"])
        lag = one_euro_lag_frames(pose.landmarks_raw[:, LAST_JOINTS, :2], pose.landmarks[:, LAST_JOINTS, :2],
                                  c["labels"] == 0)  # fmt: skip
        result["clips"][c["name"]] = {"limbs": limbs, "twin_check": twin_check(c["name"], px), "timing_bias": bias,
                                      "boundary_profile": profile, "one_euro_lag_frames": lag}  # fmt: skip
    text = json.dumps(result, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
