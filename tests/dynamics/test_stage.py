"""The dynamics stage files and the ``climbtime dynamics`` command, on a tiny trajectory."""

import json

import numpy as np
import pinocchio as pin
import pytest
from typer.testing import CliRunner

from pipeline.body import ClimberConfig, build_body_model, default_pose
from pipeline.cli import app
from pipeline.dynamics import DynamicsConfig, DynamicsOutput, read_intervals, read_trajectory, run_files
from pipeline.errors import InputError


@pytest.fixture()
def files(tmp_path):
    body = build_body_model(ClimberConfig(mass_kg=60, height_m=1.7))
    t = np.arange(30) * 0.02
    w = np.random.default_rng(0).normal(size=body.nv) * 0.1
    q = np.stack([pin.integrate(body.model, default_pose(body), w * (1 - np.cos(2 * tk))) for tk in t])
    np.savez(tmp_path / "traj.npz", t=t, q=q)
    (tmp_path / "c.csv").write_text("limb,hold,t_start,t_end\nRF,1,0,1\nLF,2,0,1\nRH,3,0,0.3\nLH,5,0,1\n")
    (tmp_path / "climber.yaml").write_text("mass_kg: 60\nheight_m: 1.7\n")
    return tmp_path


def test_run_files_writes_documented_artefacts(files):
    summary = run_files(
        DynamicsConfig(), ClimberConfig(mass_kg=60, height_m=1.7), files / "traj.npz", files / "c.csv", files / "out"
    )
    out = DynamicsOutput.read(files / "out" / "dynamics.npz")
    assert out.f.shape == (30, 4, 3) and out.tau.shape == (30, 43) and out.alpha.shape == (30, 4)
    assert summary["frames"] == 30 and summary["max_residual"] < 1e-6
    assert out.alpha[0, 2] == 0 and out.alpha[10, 2] == pytest.approx(0.4) and out.alpha[16, 2] == 0  # eq. 3.8
    assert out.alpha[10, 3] == pytest.approx(0.8) and out.alpha[20, 3] == 1.0
    header = (files / "out" / "frames.csv").read_text().splitlines()[0]
    assert header.startswith("t,status,residual") and header.endswith("LH_fz")


def test_cli_dynamics(files):
    result = CliRunner().invoke(
        app,
        [
            "dynamics",
            str(files / "traj.npz"),
            "--climber",
            str(files / "climber.yaml"),
            "--contacts",
            str(files / "c.csv"),
            "--out",
            str(files / "cli"),
        ],
    )
    assert result.exit_code == 0, result.output
    assert json.loads((files / "cli" / "summary.json").read_text())["frames"] == 30


def test_bad_inputs(files):
    np.savez(files / "bad.npz", t=np.arange(3.0))
    with pytest.raises(InputError, match="missing array 'q'"):
        read_trajectory(files / "bad.npz", 63)
    (files / "bad.csv").write_text("limb,t_start,t_end\nXX,0,1\n")
    with pytest.raises(InputError, match="not one of"):
        read_intervals(files / "bad.csv")
    (files / "cols.csv").write_text("limb,start\n")
    with pytest.raises(InputError, match="missing column"):
        read_intervals(files / "cols.csv")


def test_on_a_wall_of_two_faces_each_foot_pushes_within_its_holds_face_cone(files):
    """Hold 2 on a second face turned 80° (mu 0.3: its cone and the wall's share no direction): LF
    pushes inside that face's standing cone in every frame, where the planar run's LF force lies
    outside it; RF stays in the wall's. Without faces the run is the planar one, byte for byte."""
    from pipeline.dynamics import cone_facets, foot_normal

    config, climber = DynamicsConfig(foot_mu=0.3), ClimberConfig(mass_kg=60, height_m=1.7)
    wall, face = np.array([0.0, 0.0, 1.0]), np.array([np.sin(np.radians(80.0)), 0.0, np.cos(np.radians(80.0))])
    args = (config, climber, files / "traj.npz", files / "c.csv")
    run_files(*args, files / "plain")
    run_files(*args, files / "empty", hold_faces={})
    assert (files / "plain" / "dynamics.npz").read_bytes() == (files / "empty" / "dynamics.npz").read_bytes()
    run_files(*args, files / "faces", hold_faces={"1": wall, "2": face})
    plain, faced = (DynamicsOutput.read(files / d / "dynamics.npz") for d in ("plain", "faces"))
    ok = (faced.status == 0) & (plain.status == 0)
    assert ok.sum() >= 10 and np.nanmax(faced.friction_violation[ok]) < 1e-6
    in_face = cone_facets(foot_normal(30.0, face), 0.3)
    assert (faced.f[ok, 1] @ in_face.T).max() <= 1e-6 and (
        faced.f[ok, 0] @ cone_facets(foot_normal(30.0, wall), 0.3).T
    ).max() <= 1e-6
    assert (plain.f[ok, 1] @ in_face.T).max() > 1.0  # the planar cone's force is not in the face's


def test_a_hooking_foot_on_a_wall_of_two_faces(files):
    """A heel hook (per-frame cones already) on a wall of two faces: the faces turn the other foot's
    cone and the hook keeps its own (this crashed on the dihedral scene's SfM run: 4-D normals)."""
    from pipeline.dynamics import cone_facets, foot_normal, hook_normal

    (files / "h.csv").write_text(
        "limb,hold,t_start,t_end,kind\nRF,1,0,1,hook\nLF,2,0,1,foot\nRH,3,0,0.3,hand\nLH,5,0,1,hand\n"
    )
    config, climber = DynamicsConfig(foot_mu=0.3), ClimberConfig(mass_kg=60, height_m=1.7)
    wall, face = np.array([0.0, 0.0, 1.0]), np.array([np.sin(np.radians(80.0)), 0.0, np.cos(np.radians(80.0))])
    args = (config, climber, files / "traj.npz", files / "h.csv")
    run_files(*args, files / "hook", hold_faces={"1": wall, "2": face})
    run_files(*args, files / "hook_plain")
    faced, plain = (DynamicsOutput.read(files / d / "dynamics.npz") for d in ("hook", "hook_plain"))
    ok = (faced.status == 0) & (plain.status == 0)
    assert ok.sum() >= 10
    assert (faced.f[ok, 1] @ cone_facets(foot_normal(30.0, face), 0.3).T).max() <= 1e-6
    assert (faced.f[ok, 0] @ cone_facets(hook_normal(30.0, wall), 0.3).T).max() <= 1e-6  # the hook's own cone
    assert not np.allclose(faced.f[ok, 1], plain.f[ok, 1])
