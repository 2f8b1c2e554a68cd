"""Where the pose model marks each landmark: per-clip offsets estimated from the fitted clip."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
from bodyfit_helpers import truth_evidence

from pipeline.body import ClimberConfig, build_body_model, default_pose
from pipeline.bodyfit import BodyFitConfig, fit_body, make_fit_model
from pipeline.bodyfit._calibrate import landmark_offsets
from pipeline.bodyfit._stage import _calibrated_model

SCENES = Path(__file__).resolve().parents[2] / "fixtures" / "scenes"
#: Offsets (right side, m, in the landmark's body frame) put into the synthetic "detector": the
#: elbow 3 cm up the upper arm, the knuckles 4 cm towards the wrist, the toe 3 cm above the sole.
INJECTED = {14: (0.0, 0.03, 0.0), 18: (0.0, 0.04, 0.0), 20: (0.0, 0.04, 0.0), 32: (0.0, 0.03, 0.0)}


def _offsets(index: np.ndarray, table: dict) -> np.ndarray:
    out = np.zeros((len(index), 3))
    for row, i in enumerate(index):
        right = int(i) + int(i) % 2
        if right in table:
            out[row] = table[right]
            out[row, 0] *= -1.0 if right != i else 1.0
    return out


def _evidence(frames: slice, offsets_table: dict, noise_px: float = 1.0):
    z = np.load(SCENES / "static_vertical" / "truth.npz")
    meta = json.loads((SCENES / "static_vertical" / "truth.json").read_text())
    climber = ClimberConfig(**{k: meta["climber"][k] for k in ("mass_kg", "height_m", "sex")})
    body, config = build_body_model(climber), BodyFitConfig()
    fm = make_fit_model(body, config)
    injected = _offsets(fm.landmark_index, offsets_table)
    seen_by = make_fit_model(body, config, injected)  # the "detector": landmarks where it marks them
    q, evidence, _ = truth_evidence(fm, seen_by, z, frames, noise_px, 1, config)
    return fm, body, config, z["t"][frames], q, evidence, injected


def _mpjpe(body, q_fit, q_true) -> float:
    d_fit, d_true = body.model.createData(), body.model.createData()
    errs = []
    for a, b in zip(q_fit, q_true, strict=True):
        pin.forwardKinematics(body.model, d_fit, a)
        pin.forwardKinematics(body.model, d_true, b)
        pairs = zip(d_fit.oMi[1:], d_true.oMi[1:], strict=True)
        errs += [np.linalg.norm(x.translation - y.translation) for x, y in pairs]
    return float(np.mean(errs))


def test_offsets_the_detector_puts_on_the_landmarks_are_found_and_the_fit_improves():
    # 40 frames: every 2nd is calibrated (the default, every 8th, would leave 5 frames of this short clip)
    fm, body, config, t, q_true, evidence, _ = _evidence(slice(0, 40), INJECTED)
    start = np.repeat(default_pose(body)[None], len(t), axis=0)
    plain = fit_body(fm, t, evidence, start).q
    fm_cal, found = _calibrated_model(
        fm, body, t, evidence, start, config.model_copy(update={"calibration_passes": 2, "calibration_stride": 2})
    )
    calibrated = fit_body(fm_cal, t, evidence, start).q
    row = {int(i): r for r, i in enumerate(fm.landmark_index)}
    toes, knuckles = [row[31], row[32]], [row[i] for i in (17, 18, 19, 20)]
    assert np.abs(found[toes, 1] - 0.03).max() < 0.01, found[toes]
    assert (found[knuckles, 1] > 0.5 * 0.04).all(), found[knuckles]
    # the elbow's shift along the upper arm is mostly taken for depth (a tilted upper arm looks shorter)
    assert _mpjpe(body, calibrated, q_true) < 0.8 * _mpjpe(body, plain, q_true)


def test_model_consistent_landmarks_get_no_offsets():
    fm, _, _, _, q_true, evidence, _ = _evidence(slice(0, 30), {})
    found = landmark_offsets(fm, q_true, evidence, np.zeros((fm.n_landmarks, 3)))
    # 1 px noise, truth poses: nothing to explain across the image (a foot's z, along the foot, points
    # into the wall, along the camera's ray: the prior holds it, within 2 cm)
    assert np.abs(found[:, :2]).max() < 0.01, found
    assert np.linalg.norm(found, axis=1).max() < 0.02, found


def test_the_prior_holds_the_offsets_the_frames_do_not_fix():
    fm, body, config, _, q_true, evidence, _ = _evidence(slice(0, 30), {})
    for ev in evidence:
        ev.px[:] += np.array([5.0, 0.0])  # every landmark 5 px to the right: the poses explain none of it
    loose = landmark_offsets(fm, q_true, evidence, np.zeros((fm.n_landmarks, 3)))
    tight_fm = make_fit_model(body, config.model_copy(update={"landmark_offset_sigma_m": 0.002}))
    tight = landmark_offsets(tight_fm, q_true, evidence, np.zeros((fm.n_landmarks, 3)))
    assert np.linalg.norm(tight, axis=1).max() < 0.5 * np.linalg.norm(loose, axis=1).max()
