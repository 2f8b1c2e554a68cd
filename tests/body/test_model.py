"""Body model: structure, de Leva masses, scaling, contact frames, default pose, limits."""

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import (
    LIMBS,
    ClimberConfig,
    SegmentLengths,
    body_data,
    build_body_model,
    check_limits,
    com,
    cone_margins,
    contact_points,
    default_pose,
    pose_from_rotations,
    with_contact_points,
)
from pipeline.body._deleva import DELEVA_1996
from pipeline.body._skeleton import segment_lengths
from pipeline.errors import InputError


@pytest.fixture(scope="module")
def body():
    return build_body_model(ClimberConfig(mass_kg=70.0, height_m=1.80, sex="male"))


def test_structure(body):
    assert body.nq == 7 + 4 + 13 * 4 and body.nv == 49
    assert len(body.body_names) == 18 and len(body.joint_names) == 18  # root + 17 joints
    kinds = [body.model.joints[body.model.getJointId(j)].shortname() for j in body.joint_names[1:]]
    assert kinds.count("JointModelSpherical") == 13 and kinds.count("JointModelRevoluteUnaligned") == 4
    assert body.contact_names == LIMBS
    assert np.allclose(body.model.gravity.linear, [0.0, -9.81, 0.0])


@pytest.mark.parametrize("sex", ["male", "female"])
def test_total_mass_is_sum_of_segments(sex):
    body = build_body_model(ClimberConfig(mass_kg=61.5, height_m=1.66, sex=sex))
    segments = sum(body.model.inertias[i].mass for i in range(1, body.model.njoints))
    assert segments == pytest.approx(61.5, abs=1e-3) and body.mass == pytest.approx(segments)
    assert sum(
        2 * r.mass_pct if k not in ("head",) and "trunk" not in k else r.mass_pct for k, r in DELEVA_1996[sex].items()
    ) == pytest.approx(100.0, abs=0.02)


def test_neutral_height_and_com(body):
    data = body_data(body)
    q = pin.neutral(body.model)
    q[1] = 1.0
    pin.framesForwardKinematics(body.model, data, q)
    foot = contact_points(body, data, q)[0]
    head_top = data.oMi[body.model.getJointId("neck")].translation[1] + (
        1.80
        - 0.039 * 1.80
        - sum(segment_lengths(body.climber)[k] for k in ("shank", "thigh", "lower_trunk", "mid_trunk", "upper_trunk"))
    )
    assert head_top - foot[1] == pytest.approx(1.80, abs=1e-9)  # sole to vertex = height
    rel = (com(body, data, q)[1] - foot[1]) / 1.80
    assert 0.53 < rel < 0.59  # whole-body CoM at ~56 % of stature


def test_scaling_with_height_and_given_lengths():
    short = segment_lengths(ClimberConfig(height_m=1.5))
    tall = segment_lengths(ClimberConfig(height_m=2.0))
    assert tall["thigh"] / short["thigh"] == pytest.approx(2.0 / 1.5)
    given = segment_lengths(ClimberConfig(segment_lengths=SegmentLengths(forearm=0.31)))
    assert given["forearm"] == 0.31 and given["thigh"] == pytest.approx(short["thigh"] * 1.75 / 1.5)


def test_default_pose_contacts_plausible(body):
    data = body_data(body)
    q0 = default_pose(body)
    p = contact_points(body, data, q0)
    assert p.shape == (4, 3)
    assert p[2, 1] > p[0, 1] + 1.0 and p[3, 1] > p[1, 1] + 1.0  # hands well above feet
    assert p[0, 0] > 0 > p[1, 0] and p[2, 0] > 0 > p[3, 0]  # right limbs at +x
    assert np.all((p[:, 2] > 0.0) & (p[:, 2] < 0.15))  # at the wall, on the camera side
    c = com(body, data, q0)
    assert 0.15 < c[2] < 0.40 and p[0, 1] < c[1] < p[2, 1]
    assert check_limits(body, q0).ok


def test_facing_the_wall(body):
    data = body_data(body)
    q = pin.neutral(body.model)
    pin.framesForwardKinematics(body.model, data, q)
    toe = contact_points(body, data, q)[0]
    ankle = data.oMi[body.model.getJointId("r_ankle")].translation
    assert toe[2] < ankle[2]  # toes point to -z (the wall), back to the camera


def test_batched_contacts_and_com_shapes(body):
    data = body_data(body)
    q = np.stack([default_pose(body)] * 3)
    assert contact_points(body, data, q).shape == (3, 4, 3) and com(body, data, q).shape == (3, 3)


def test_bad_q_shape_raises(body):
    with pytest.raises(InputError, match="expected"):
        contact_points(body, body_data(body), np.zeros(10))


def test_unknown_joint_raises(body):
    with pytest.raises(InputError, match="unknown joint"):
        pose_from_rotations(body, (0, 1, 0), {"tail": 0.3})


def test_limits_detect_violations(body):
    bad = pose_from_rotations(body, (0, 1, 0.3), {"r_knee": -0.5, "r_shoulder": (-np.pi / 2, 0, 0)})
    report = check_limits(body, bad)
    assert not report.ok and report.hinge_violation["r_knee"] == pytest.approx(0.5)
    assert report.cone_margin["r_shoulder"] < 0  # arm straight back: inside the cone
    assert cone_margins(body, np.stack([bad, bad])).shape == (2, 4)


def test_with_contact_points(body):
    walk = with_contact_points(body, {"r_heel": ("r_foot", np.zeros(3))})
    assert walk.contact_names == ("r_heel",) and body.contact_names == LIMBS
    with pytest.raises(InputError, match="unknown body"):
        with_contact_points(body, {"x": ("wing", np.zeros(3))})
