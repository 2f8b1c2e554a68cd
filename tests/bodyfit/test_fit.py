"""The body fit on synthetic truth: cameras from the homographies, landmarks on the body, the solver."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pinocchio as pin
import pytest
from bodyfit_helpers import truth_evidence

from pipeline.body import ClimberConfig, build_body_model, default_pose
from pipeline.bodyfit import BodyFitConfig, fit_body, make_fit_model
from pipeline.bodyfit._evidence import frame_evidence
from pipeline.bodyfit._quality import fit_quality
from pipeline.bodyfit._resample import regular_motion
from pipeline.wall._camera import wall_cameras

SCENES = Path(__file__).resolve().parents[2] / "fixtures" / "scenes"


def _scene(name: str):
    z = np.load(SCENES / name / "truth.npz")
    meta = json.loads((SCENES / name / "truth.json").read_text())
    climber = ClimberConfig(**{k: meta["climber"][k] for k in ("mass_kg", "height_m", "sex")})
    return z, meta, climber


@pytest.mark.parametrize("name", ["static_vertical", "pan_tall", "overhang"])
def test_cameras_from_the_homographies_are_the_renderers(name):
    z, meta, _ = _scene(name)
    wall = SimpleNamespace(mapped=np.ones(len(z["t"]), bool), wall_H_image=z["wall_H_image"], surface=None,
                           tilt_deg=meta["wall"].get("tilt_deg", 0.0), approximate=False)  # fmt: skip
    cams = wall_cameras(wall, (meta["width"], meta["height"]), prior_hfov_deg=60.0)
    assert cams.K[0, 0, 0] == pytest.approx(z["K"][0, 0], rel=1e-6)
    assert np.allclose(cams.camera_R_world, z["camera_R_world"], atol=1e-6)
    assert np.allclose(cams.camera_t_world, z["camera_t_world"], atol=1e-6)
    px = cams.project(5, z["landmarks_W"][5])
    assert np.allclose(px, z["landmarks_px"][5], atol=1e-6)


def test_pose_landmarks_sit_on_the_joints_they_name():
    z, meta, climber = _scene("static_vertical")
    body = build_body_model(climber)
    fm = make_fit_model(body, BodyFitConfig())
    data = fm.model.createData()
    pin.framesForwardKinematics(fm.model, data, z["q"][10])
    where = {int(i): data.oMf[f].translation for i, f in zip(fm.landmark_index, fm.landmark_frames, strict=True)}
    names = meta["landmarks"]
    for index, joint in ((12, "r_shoulder"), (13, "l_elbow"), (16, "r_wrist"), (23, "l_hip"), (26, "r_knee"),
                         (27, "l_ankle")):  # fmt: skip
        assert np.allclose(where[index], z["landmarks_W"][10, names.index(joint)], atol=1e-9), joint
    assert np.allclose(where[32], z["contacts_W"][10, 0], atol=1e-9)  # right toe tip = contact RF


def _truth_evidence(name: str, frames: slice, noise_px: float, config: BodyFitConfig):
    """Landmarks projected from the truth body (model-consistent), with Gaussian pixel noise."""
    z, _, climber = _scene(name)
    body = build_body_model(climber)
    fm = make_fit_model(body, config)
    q, evidence, seen = truth_evidence(fm, fm, z, frames, noise_px, 0, config)
    return fm, body, z["t"][frames], q, evidence, seen


def _joint_errors(body, q_fit: np.ndarray, q_true: np.ndarray) -> np.ndarray:
    d_fit, d_true = body.model.createData(), body.model.createData()
    errs = []
    for a, b in zip(q_fit, q_true, strict=True):
        pin.forwardKinematics(body.model, d_fit, a)
        pin.forwardKinematics(body.model, d_true, b)
        errs.append(
            [np.linalg.norm(x.translation - y.translation) for x, y in zip(d_fit.oMi[1:], d_true.oMi[1:], strict=True)]
        )
    return np.array(errs)


def test_the_fit_recovers_the_truth_body_from_noisy_landmarks_and_pins():
    config = BodyFitConfig()
    fm, body, t, q_true, evidence, seen = _truth_evidence("static_vertical", slice(0, 40), 1.5, config)
    assert (seen == fm.n_landmarks).all()
    fit = fit_body(fm, t, evidence, np.repeat(default_pose(body)[None], len(t), axis=0))
    errors = _joint_errors(body, fit.q, q_true)
    assert errors.mean() < 0.015, errors.mean()  # measured 1.0 cm over the whole clip
    data = fm.model.createData()
    for qk, ev in zip(fit.q, evidence, strict=True):
        pin.framesForwardKinematics(fm.model, data, qk)
        pinned = np.isfinite(ev.pins).all(1)
        pc = np.array([data.oMf[f].translation for f in fm.contact_frames])
        assert np.all(np.linalg.norm(pc[pinned] - ev.pins[pinned], axis=1) < 0.02)


def test_frames_without_landmarks_are_bridged_not_invented():
    config = BodyFitConfig()
    fm, body, t, q_true, evidence, _ = _truth_evidence("static_vertical", slice(0, 30), 0.0, config)
    hidden = range(12, 18)
    for k in hidden:
        evidence[k] = evidence[k].__class__(**{**evidence[k].__dict__, "weight": np.zeros(fm.n_landmarks),
                                               "depth_weight": np.zeros_like(evidence[k].depth_weight)})  # fmt: skip
    fit = fit_body(fm, t, evidence, np.repeat(default_pose(body)[None], len(t), axis=0))
    assert np.isfinite(fit.q).all()
    errors = _joint_errors(body, fit.q, q_true).mean(axis=1)
    assert errors[list(hidden)].max() < 0.05  # held by the pins and the smoothness prior meanwhile


def test_a_refit_moves_only_the_windows_it_is_asked_to_and_draws_the_centre_of_mass_there():
    from dataclasses import replace

    from pipeline.body import body_data, com

    config = BodyFitConfig()
    fm, body, t, _, evidence, _ = _truth_evidence("static_vertical", slice(0, 60), 1.5, config)
    first = fit_body(fm, t, evidence, np.repeat(default_pose(body)[None], len(t), axis=0)).q
    c = com(body, body_data(body), first)
    changed = np.zeros(len(t), bool)
    changed[20:25] = True
    moved = list(evidence)
    for k in np.flatnonzero(changed):
        moved[k] = replace(evidence[k], com_target=c[k] + [0.0, 0.0, -0.03])  # 3 cm nearer the wall
    again = fit_body(fm, t, moved, first, q_init=first, only=changed).q
    np.testing.assert_array_equal(again[:15], first[:15])  # windows (20, kept 15) without a target
    np.testing.assert_array_equal(again[45:], first[45:])  # nor after the window that joins them back
    shift = com(body, body_data(body), again)[20:25, 2] - c[20:25, 2]
    assert (shift < -0.015).all()  # drawn most of the 3 cm towards the target, pins and landmarks allowing


def test_regular_motion_keeps_regular_frames_and_resamples_jittered_ones():
    _, _, climber = _scene("static_vertical")
    body = build_body_model(climber)
    z = np.load(SCENES / "static_vertical" / "truth.npz")
    t, q = z["t"][:20], z["q"][:20]
    t_reg, q_reg, observed = regular_motion(body, t, q, np.ones(20, bool))
    assert np.allclose(t_reg, t) and np.allclose(q_reg, q, atol=1e-12) and observed.all()
    jitter = t + np.r_[0.0, 0.004 * (-1) ** np.arange(18), 0.0]
    t_reg, q_reg, _ = regular_motion(body, jitter, q, np.ones(20, bool))
    assert np.allclose(np.diff(t_reg), np.diff(t_reg)[0])


def test_the_report_draws_the_fitted_body_where_the_camera_sees_it():
    from pipeline.report._layers import fitted_body_px

    z, meta, climber = _scene("static_vertical")
    body = build_body_model(climber)
    n = 5
    K = np.broadcast_to(z["K"], (n, 3, 3))
    fitted = np.array([True, True, False, True, True])
    px = fitted_body_px(body, z["q"][:n], fitted, K, z["camera_R_world"][:n], z["camera_t_world"][:n])
    names = meta["landmarks"]
    rows = [names.index(j) for j in body.joint_names]  # joints 1.. in pinocchio order
    assert np.allclose(px[fitted], z["landmarks_px"][:n][fitted][:, rows], atol=1e-6)
    assert np.isnan(px[2]).all()


def test_unmapped_frames_have_no_camera_and_a_clip_without_one_is_refused():
    z, meta, _ = _scene("static_vertical")
    mapped = np.zeros(len(z["t"]), bool)
    mapped[3:6] = True
    wall = SimpleNamespace(mapped=mapped, wall_H_image=z["wall_H_image"], surface=None, tilt_deg=0.0, approximate=False)
    cams = wall_cameras(wall, (meta["width"], meta["height"]), prior_hfov_deg=60.0)
    assert cams.valid.tolist() == mapped.tolist() and np.isnan(cams.camera_R_world[0]).all()
    fm = make_fit_model(build_body_model(ClimberConfig()), BodyFitConfig())
    lm = np.zeros((len(mapped), 33, 3))
    pins = np.full((len(mapped), 4, 3), np.nan)
    evidence, seen = frame_evidence(fm, lm, None, cams, pins, np.array([0.0, 0.0, 1.0]), 0.0, BodyFitConfig())
    assert np.isfinite(evidence[0].R).all() and (seen == 0).all()  # borrowed camera, nothing seen
    none = SimpleNamespace(**{**wall.__dict__, "mapped": np.zeros_like(mapped)})
    with pytest.raises(ValueError, match="no frame has a camera"):
        frame_evidence(fm, lm, None, wall_cameras(none, (640, 360), 60.0), pins, np.zeros(3), 0.0, BodyFitConfig())


def test_sfm_cameras_are_the_registered_poses():
    from pipeline.wall._sfm_register import ClipRegistration

    z, meta, _ = _scene("dihedral_sweep")
    n = len(z["t"])
    camera_T_world = np.tile(np.eye(4), (n, 1, 1))
    camera_T_world[:, :3, :3], camera_T_world[:, :3, 3] = z["camera_R_world"], z["camera_t_world"]
    K = z["K"]
    params = np.tile([K[0, 0], K[0, 2] + 0.5, K[1, 2] + 0.5, 0.0, 0.0], (n, 1))  # COLMAP: pixel centres at +0.5
    registered = np.ones(n, bool)
    registered[4] = False
    reg = ClipRegistration(np.linalg.inv(camera_T_world), params, registered, np.zeros(n, int), (640, 360))
    wall = SimpleNamespace(surface=SimpleNamespace(registration=reg), approximate=False)
    cams = wall_cameras(wall, (meta["width"], meta["height"]), prior_hfov_deg=60.0)
    assert cams.valid.tolist() == registered.tolist()
    assert np.allclose(cams.camera_R_world[registered], z["camera_R_world"][registered], atol=1e-9)
    assert np.allclose(cams.K[0], K, atol=1e-9)
    x = (z["landmarks_W"][2] @ z["camera_R_world"][2].T + z["camera_t_world"][2]) @ K.T  # the pinhole, no radial
    assert np.allclose(cams.project(2, z["landmarks_W"][2]), x[:, :2] / x[:, 2:3], atol=1e-6)


def test_the_quality_names_the_landmark_the_fit_does_not_follow():
    config = BodyFitConfig()
    fm, _, _, q_true, evidence, _ = _truth_evidence("static_vertical", slice(0, 5), 0.0, config)
    moved = 3  # one landmark's pixels moved 12 px in every frame, the others where the truth projects them
    evidence = [replace(ev, px=ev.px + np.where(np.arange(fm.n_landmarks)[:, None] == moved, 12.0, 0.0))
                for ev in evidence]  # fmt: skip
    quality = fit_quality(fm, q_true, evidence, torso_px=60.0)
    error = quality["landmark_error_px"]
    assert error.shape == (5, fm.n_landmarks)
    np.testing.assert_allclose(error[:, moved], 12.0 * np.sqrt(2), rtol=1e-6)
    assert np.nanmax(np.delete(error, moved, axis=1)) < 1e-6
    np.testing.assert_allclose(quality["reprojection_px"], np.nanmedian(error, axis=1))
