"""Validation helpers (pipeline.dynamics.validation): filters, states, contacts, fallback, parsers."""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import body_data, with_contact_points
from pipeline.dynamics import dynamics_terms, torque_weights
from pipeline.dynamics.validation import (
    contact_states_from_motion,
    floor_contact_states,
    force_error_stats,
    intervals_from_states,
    kabsch,
    lowpass,
    lowpass_configurations,
    our_body,
    point_contacts,
    read_osim,
    solve_with_fallback,
    to_y_up,
)
from pipeline.errors import InputError

OSIM = """<?xml version="1.0"?><OpenSimDocument><Model><JointSet><objects>
<CustomJoint name="hip_r"><frames><PhysicalOffsetFrame name="p"><translation>-0.07 -0.06 0.08</translation>
</PhysicalOffsetFrame></frames></CustomJoint>
<CustomJoint name="hip_l"><frames><PhysicalOffsetFrame name="p"><translation>-0.07 -0.06 -0.08</translation>
</PhysicalOffsetFrame></frames></CustomJoint></objects></JointSet>
<MarkerSet><objects><Marker name="R.ASIS"><socket_parent_frame>/bodyset/pelvis</socket_parent_frame>
<location>0.02 0.03 0.13</location></Marker>
<Marker name="R.Heel"><socket_parent_frame>/bodyset/calcn_r</socket_parent_frame><location>0 0 0</location></Marker>
</objects></MarkerSet></Model></OpenSimDocument>"""


def test_lowpass_keeps_slow_kills_fast():
    t = np.arange(600) / 100.0
    slow, fast = np.sin(2 * np.pi * 1.0 * t), np.sin(2 * np.pi * 25.0 * t)
    y = lowpass(np.stack([slow, fast], axis=1), 100.0, 6.0)
    assert y.shape == (600, 2)
    assert np.abs(y[50:-50, 0] - slow[50:-50]).max() < 0.02 and np.abs(y[50:-50, 1]).max() < 0.01
    with pytest.raises(InputError, match="cutoff"):
        lowpass(slow, 10.0, 6.0)
    with pytest.raises(InputError, match="NaN"):
        lowpass(np.r_[slow[:-1], np.nan], 100.0, 6.0)


def test_lowpass_configurations_on_the_group(body):
    rng = np.random.default_rng(1)
    q0 = pin.neutral(body.model)
    q = np.stack(
        [pin.integrate(body.model, q0, 0.3 * np.sin(0.1 * k) + 0.01 * rng.normal(size=body.nv)) for k in range(60)]
    )
    qf = lowpass_configurations(body, q, 60.0, 6.0)
    assert qf.shape == q.shape
    for joint, sl in body.idx_q.items():
        if sl.stop - sl.start == 4:
            assert np.allclose(np.linalg.norm(qf[:, sl], axis=1), 1.0), joint
    still = lowpass_configurations(body, np.tile(q[0], (30, 1)), 60.0, 6.0)
    assert np.allclose(still, q[0])


def test_intervals_from_states():
    t = np.arange(8) * 0.1
    on = np.array([1, 1, 0, 0, 1, 1, 1, 0], bool)
    assert intervals_from_states(t, on) == [(0.0, 0.1), (0.4, pytest.approx(0.6))]
    with pytest.raises(InputError, match="differ"):
        intervals_from_states(t, on[:-1])


def test_kabsch_recovers_rigid_motion():
    rng = np.random.default_rng(2)
    R = pin.exp3(rng.normal(size=3))
    p = rng.normal(size=(5, 3))
    R_est, t_est = kabsch(p, p @ R.T + [1.0, 2.0, 3.0])
    assert np.allclose(R_est, R) and np.allclose(t_est, [1, 2, 3])
    with pytest.raises(InputError, match="K >= 3"):
        kabsch(p[:2], p[:2])


def test_point_contacts_and_stats():
    spec = point_contacts(np.array([[0.0, 1.0], [0.5, 0.5]]), np.array([True, False]))
    assert np.allclose(spec.weights, [[1e4, 1e-4], [1.0, 1.0]]) and spec.normals.shape == (2, 3)
    assert spec.available.tolist() == [[False, True], [True, True]]
    with pytest.raises(InputError, match="do not match"):
        point_contacts(np.zeros((3, 2)), np.ones(3, bool))
    s = force_error_stats(np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 0.0]]), np.zeros((2, 3)), 10.0)
    assert s == {"mean": pytest.approx(25.0), "rms": pytest.approx(np.sqrt(50**2 / 2))}
    with pytest.raises(InputError, match="NaN"):
        force_error_stats(np.full((1, 3), np.nan), np.zeros((1, 3)), 1.0)


def _standing(body, points):
    model = with_contact_points(body, points)
    q = pin.neutral(body.model)[None].repeat(3, axis=0)
    zero = np.zeros((3, body.nv))
    return model, dynamics_terms(model, body_data(model), q, zero, zero)


def test_fallback_only_where_infeasible(body):
    sole = {f"{s}_{z}": (f"{s}_foot", np.array([0.0, -0.07, z])) for s in "rl" for z in (0.05, -0.15)}
    sole |= {f"{s}_side_{x}": (f"{s}_foot", np.array([x, -0.07, -0.05])) for s in "rl" for x in (-0.04, 0.04)}
    model, terms = _standing(body, sole)
    sol = solve_with_fallback(terms, point_contacts(np.ones((3, 8)), np.ones(8, bool)), torque_weights(model))
    assert (sol.status == 0).all() and sol.residual.max() < 1e-6
    assert np.allclose(sol.f.sum(axis=1)[:, 1], model.mass * 9.81, rtol=1e-6)
    heel = {"heel": ("r_foot", np.array([0.0, -0.07, 0.05]))}  # one point beside the CoM: no moment
    model, terms = _standing(body, heel)
    sol = solve_with_fallback(terms, point_contacts(np.ones((3, 1)), np.ones(1, bool)), torque_weights(model))
    assert (sol.status == 1).all() and np.isfinite(sol.f).all() and sol.residual.min() > 1.0
    assert np.allclose(sol.f[:, 0, 1], model.mass * 9.81, rtol=1e-3)  # still carries the weight


def test_read_osim_and_assignments(tmp_path):
    path = tmp_path / "m.osim"
    path.write_text(OSIM)
    osim = read_osim(path)
    assert osim.body == {"R.ASIS": "pelvis", "R.Heel": "calcn_r"}
    assert np.allclose(osim.hip_centres["l"], [-0.07, -0.06, -0.08])
    assert our_body("R.Heel", osim) == "r_foot" and our_body("R.ASIS", osim) == "lower_trunk"
    assert our_body("L.Elbow") == "l_upper_arm" and our_body("Top.Head") == "head"
    with pytest.raises(InputError, match="no body assignment"):
        our_body("R.Mystery", osim)
    (tmp_path / "bad.osim").write_text("<x>")
    with pytest.raises(InputError, match="cannot read"):
        read_osim(tmp_path / "bad.osim")


def test_contact_states():
    h = np.array([0.0, 0.01, 0.05, 0.2])
    pts = np.zeros((4, 1, 2, 3))
    pts[:, 0, 0, 1], pts[:, 0, 1, 1] = h, h + 0.1
    assert floor_contact_states(pts).ravel().tolist() == [True, True, False, False]
    moving = np.zeros((10, 2, 3))
    moving[:, 1, 0] = np.arange(10) * 0.1  # 2.5 m/s at 25 fps
    moving[4, 0, 0] = 0.2  # a 2-frame blip on the still point
    states = contact_states_from_motion(moving, 25.0)
    assert states.shape == (10, 2) and not states[:, 1].any() and states[7:, 0].all()
    assert np.allclose(to_y_up([0.0, 0.0, 1.0]), [0, 1, 0]) and np.allclose(to_y_up([0.0, 1.0, 0.0]), [0, 0, -1])


def _synthetic_parkour(path, n=40):
    """Our own model standing and swinging both arms (1 Hz); each foot gets half of m (a_CoM - g)."""
    import pipeline.dynamics.validation._parkour as pk
    from pipeline.body import ClimberConfig, build_body_model, marker_positions, pose_from_rotations
    from pipeline.dynamics.validation import boundary_differences, com_wrench

    names = [f"{s}_{j}" for s in "lr" for j in pk._TARGETS]
    body = build_body_model(ClimberConfig(mass_kg=60.0, height_m=1.7))
    toes = np.array([0.0, -pk.TOE_BELOW_ANKLE_M, -np.sqrt(0.12**2 - pk.TOE_BELOW_ANKLE_M**2)])
    markers = pk._marker_set(names, {"toes": toes, "fingers": np.array([0.0, -0.08, 0.0])})
    t = np.arange(n) / 25.0
    swing = [{f"{s}_shoulder": (0.8 * np.sin(2 * np.pi * tk), 0.0, 0.0) for s in "rl"} for tk in t]
    q = np.stack([pose_from_rotations(body, (0.0, 0.95, 0.0), rot) for rot in swing])
    joints = marker_positions(body, markers, q) @ pk._Y_UP  # back to z up
    v, a = boundary_differences(body, q, 1 / 25.0)
    forces = np.zeros((n, 4, 6))
    forces[:, :2, :3] = (com_wrench(body, q, v, a) @ pk._Y_UP)[:, None] / 2
    np.savez(
        path,
        joint_3d_positions=joints,
        joint_names=np.array(names),
        contact_forces=forces,
        mask_uncaptured_forces=np.zeros((n, 4), bool),
        fps=np.array(25.0),
        subject_mass_kg_estimate=np.array(60.0),
    )


def test_parkour_standing_subject_is_recovered(tmp_path):
    from pipeline.dynamics.validation import parkour_sequence

    _synthetic_parkour(tmp_path / "still.npz")
    r = parkour_sequence(tmp_path / "still.npz")
    assert r["frames_scored"] == 37 and r["infeasible_frames"] == 0
    assert r["contact_state_agreement_with_forces"] == 1.0  # feet on, swinging hands off
    assert max(r["mean_linear_force_error_N"]) < 15.0  # N, of ~294 N per foot
    assert r["floor_mean_N"] < 15.0


def test_script_prints_and_writes_json(tmp_path):
    import json
    import subprocess
    import sys

    _synthetic_parkour(tmp_path / "still.npz")
    out = tmp_path / "v.json"
    script = Path(__file__).resolve().parents[2] / "scripts" / "validate_dynamics.py"
    cmd = [sys.executable, str(script), "--opensim-dir", str(tmp_path / "none"), "--parkour-dir", str(tmp_path)]
    run = subprocess.run([*cmd, "--out", str(out)], capture_output=True, text=True, check=False)
    assert run.returncode != 0 and "missing" in run.stderr  # an absent OpenSim folder is an error
    run = subprocess.run(
        [sys.executable, str(script), "--parkour-dir", str(tmp_path), "--out", str(out)],
        capture_output=True,
        text=True,
        check=True,
        cwd=tmp_path,
    )
    report = json.loads(out.read_text())
    assert json.loads(run.stdout) == report and list(report) == ["parkour"]
    assert len(report["parkour"]["still"]["mean_linear_force_error_pct_bw"]) == 4


def test_boundary_differences_exact_for_constant_acceleration(body):
    from pipeline.dynamics.validation import boundary_differences

    dt, acc = 0.02, np.array([0.5, -1.0, 2.0])
    t = np.arange(10) * dt
    q = np.tile(pin.neutral(body.model), (10, 1))
    q[:, :3] = 0.5 * acc * t[:, None] ** 2 + [0.3, 0.0, 0.0] * t[:, None]
    v, a = boundary_differences(body, q, dt)
    assert v.shape == a.shape == (10, body.nv)
    assert np.allclose(a[:, :3], acc) and np.allclose(a[:, 3:], 0.0)  # first and last frames too
    assert np.allclose(v[:, :3], acc * (t[:, None] - dt / 2) + [0.3, 0, 0])  # backward difference
    with pytest.raises(InputError, match=">= 3 frames"):
        boundary_differences(body, q[:2], dt)


def test_calibrate_static_names_missing_markers(tmp_path):
    from pipeline.dynamics.validation import calibrate_static

    path = tmp_path / "m.osim"
    path.write_text(OSIM)
    with pytest.raises(InputError, match=r"missing markers \['R.ASIS'"):
        calibrate_static({"Top.Head": np.zeros(3)}, read_osim(path), 70.0, ())
