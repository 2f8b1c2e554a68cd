"""The fit's per-frame terms: the shoulder and hip limit cones, values and tangent-space Jacobian."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pinocchio as pin

from pipeline.body import ClimberConfig, build_body_model, cone_margins, default_pose
from pipeline.bodyfit import BodyFitConfig, make_fit_model
from pipeline.bodyfit._terms import FrameEvidence, frame_terms


def _empty_evidence(m: int) -> FrameEvidence:
    K = np.array([[500.0, 0.0, 320.0], [0.0, 500.0, 180.0], [0.0, 0.0, 1.0]])
    return FrameEvidence(np.zeros((m, 2)), np.zeros(m), np.full((4, 3), np.nan), np.zeros(12), np.zeros(12), K,
                         np.eye(3), np.array([0.0, 0.0, 4.0]), np.array([0.0, 0.0, 1.0]), 0.0)  # fmt: skip


def test_a_limb_inside_its_limit_cone_is_penalised_with_the_exact_jacobian():
    body = build_body_model(ClimberConfig())
    config = BodyFitConfig()
    fm = make_fit_model(body, config)
    data, ev, rng = fm.model.createData(), _empty_evidence(fm.n_landmarks), np.random.default_rng(3)
    checked = 0
    while checked < 3:
        q = pin.integrate(fm.model, default_pose(body), rng.normal(0.0, 1.2, fm.model.nv))
        margins = cone_margins(body, q)
        if not ((margins < -0.05).any() and (margins > -1.0).all()):
            continue
        r, J = frame_terms(fm, data, q, ev)
        assert np.allclose(r[-4:], np.maximum(-margins, 0.0) / config.hinge_sigma_rad)
        eps, numeric = 1e-6, np.zeros((4, fm.model.nv))
        for i in range(fm.model.nv):
            step = np.zeros(fm.model.nv)
            step[i] = eps
            numeric[:, i] = (frame_terms(fm, data, pin.integrate(fm.model, q, step), ev)[0][-4:] - r[-4:]) / eps
        assert np.abs(numeric - J[-4:]).max() < 1e-3
        checked += 1
    r, _ = frame_terms(fm, data, default_pose(body), ev)
    assert (r[-4:] == 0).all()  # the default pose is outside every cone


def test_the_physics_refits_centre_of_mass_rows_have_the_exact_jacobian():
    body = build_body_model(ClimberConfig())
    config = BodyFitConfig()
    fm = make_fit_model(body, config)
    data, rng = fm.model.createData(), np.random.default_rng(5)
    q = pin.integrate(fm.model, default_pose(body), rng.normal(0.0, 0.3, fm.model.nv))
    target = np.array([0.1, 1.1, 0.3])
    ev = replace(_empty_evidence(fm.n_landmarks), com_target=target)
    r, J = frame_terms(fm, data, q, ev)
    no_target, _ = frame_terms(fm, data, q, _empty_evidence(fm.n_landmarks))
    assert len(r) == len(no_target) + 3  # the rows come only with a target
    c = pin.centerOfMass(body.model, body.model.createData(), q)
    np.testing.assert_allclose(r[-3:], (c - target) / config.physics_target_sigma_m, atol=1e-9)
    eps, numeric = 1e-6, np.zeros((3, fm.model.nv))
    for i in range(fm.model.nv):
        step = np.zeros(fm.model.nv)
        step[i] = eps
        numeric[:, i] = (frame_terms(fm, data, pin.integrate(fm.model, q, step), ev)[0][-3:] - r[-3:]) / eps
    assert np.abs(numeric - J[-3:]).max() < 1e-2 * np.abs(J[-3:]).max()
