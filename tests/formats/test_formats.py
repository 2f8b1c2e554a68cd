"""OpenSim .mot/.trc and BVH: OpenSim's conventions, and files that read back into the same numbers."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from scipy.spatial.transform import Rotation

from pipeline.body import ClimberConfig, body_data, build_body_model, default_pose
from pipeline.errors import InputError
from pipeline.formats import BVH_SCALE, MarkerTrajectories, Storage, read_mot, read_trc, write_bvh, write_mot, write_trc

OPENSIM = Path(__file__).parents[2] / "../shared/data/opensim-gait2354"


def test_mot_round_trip_and_header(tmp_path: Path):
    rng = np.random.default_rng(0)
    columns = ("hip_flexion_r", "knee_angle_r")
    storage = Storage("Coordinates", np.arange(5) / 60, columns, rng.normal(size=(5, 2)), True)
    write_mot(tmp_path / "x.mot", storage)
    lines = (tmp_path / "x.mot").read_text().splitlines()
    assert lines[:6] == ["Coordinates", "version=1", "nRows=5", "nColumns=3", "inDegrees=yes", "endheader"]
    assert lines[6].split("\t") == ["time", "hip_flexion_r", "knee_angle_r"]
    back = read_mot(tmp_path / "x.mot")
    np.testing.assert_allclose(back.data, storage.data, atol=1e-8)
    np.testing.assert_allclose(back.time, storage.time, atol=1e-8)
    assert back.columns == storage.columns and back.in_degrees


def test_trc_round_trip_with_missing_markers(tmp_path: Path):
    rng = np.random.default_rng(1)
    positions = rng.normal(size=(4, 3, 3))
    positions[2, 1] = np.nan
    positions[3, 2] = np.nan  # the last marker missing: its row must keep every cell (OpenSim counts them)
    markers = MarkerTrajectories(("RH", "LH", "C7"), np.arange(4) / 30, positions, 30.0)
    write_trc(tmp_path / "m.trc", markers)
    lines = (tmp_path / "m.trc").read_text().splitlines()
    assert lines[0].split("\t")[:3] == ["PathFileType", "4", "(X/Y/Z)"]
    assert lines[1].split("\t")[:5] == ["DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units"]
    assert lines[3].split("\t")[:3] == ["Frame#", "Time", "RH"] and lines[4].split("\t")[2:5] == ["X1", "Y1", "Z1"]
    rows = lines[6:]
    assert all(r.endswith("\t") and len(r.split("\t")) == 2 + 9 + 1 for r in rows)  # OpenSim's trailing tab
    back = read_trc(tmp_path / "m.trc")
    assert back.names == markers.names and back.rate_hz == 30.0
    np.testing.assert_allclose(back.positions, positions, atol=1e-8, equal_nan=True)


def test_real_opensim_files_read_and_rewrite(tmp_path: Path):
    if not OPENSIM.is_dir():
        pytest.skip("../shared/data is absent")
    ik = read_mot(OPENSIM / "subject01_walk1_ik.mot")
    assert ik.data.shape == (73, 23) and ik.columns[0] == "pelvis_tilt" and ik.in_degrees
    write_mot(tmp_path / "ik.mot", ik)
    np.testing.assert_allclose(read_mot(tmp_path / "ik.mot").data, ik.data, atol=1e-7)
    trc = read_trc(OPENSIM / "subject01_walk1.trc")
    assert trc.positions.shape == (151, 41, 3) and trc.names[0] == "R.ASIS" and trc.rate_hz == 60.0
    assert 0.5 < np.nanmean(trc.positions[:, 0, 1]) < 1.5  # mm converted to metres: ASIS ~1 m high
    write_trc(tmp_path / "w.trc", trc)
    np.testing.assert_allclose(read_trc(tmp_path / "w.trc").positions, trc.positions, atol=1e-8, equal_nan=True)


def test_bad_files_are_named(tmp_path: Path):
    (tmp_path / "a.mot").write_text("nothing\n")
    (tmp_path / "a.trc").write_text("nothing\n")
    with pytest.raises(InputError, match="endheader"):
        read_mot(tmp_path / "a.mot")
    with pytest.raises(InputError, match="not a TRC file"):
        read_trc(tmp_path / "a.trc")


def _bvh_joint_positions(path: Path) -> np.ndarray:
    """Forward kinematics of a BVH file (independent of pinocchio), joint origins in metres."""
    tokens = path.read_text().split()
    offsets, parents, stack, channels = [], [], [], []
    i = 0
    while tokens[i] != "MOTION":
        if tokens[i] in ("ROOT", "JOINT"):
            parents.append(stack[-1] if stack else -1)
            stack.append(len(offsets))
            offsets.append(np.array(tokens[i + 4 : i + 7], float))
            channels.append(int(tokens[i + 8]))
            i += 9
        elif tokens[i] == "End":
            i += 8  # End Site { OFFSET x y z }
        elif tokens[i] == "}":
            stack.pop()
            i += 1
        else:
            i += 1
    frames = int(tokens[i + 2])
    values = np.array(tokens[i + 6 :], float).reshape(frames, -1)
    out = np.zeros((frames, len(offsets), 3))
    for f in range(frames):
        col, world = 0, []
        for j, (off, par) in enumerate(zip(offsets, parents, strict=True)):
            pos = values[f, col : col + 3] if channels[j] == 6 else off
            rot = Rotation.from_euler("ZXY", values[f, col + channels[j] - 3 : col + channels[j]], degrees=True)
            col += channels[j]
            if par < 0:
                world.append((rot, pos))
            else:
                prot, ppos = world[par]
                world.append((prot * rot, ppos + prot.apply(pos)))
            out[f, j] = world[j][1] / BVH_SCALE
    return out


def test_bvh_reproduces_the_model_joint_positions(tmp_path: Path):
    body = build_body_model(ClimberConfig())
    rng = np.random.default_rng(2)
    q = np.stack([pin.integrate(body.model, default_pose(body), 0.3 * rng.normal(size=body.nv)) for _ in range(3)])
    write_bvh(tmp_path / "m.bvh", body, np.arange(3) / 30, q)
    got = _bvh_joint_positions(tmp_path / "m.bvh")
    data = body_data(body)
    for f in range(3):
        pin.forwardKinematics(body.model, data, q[f])
        want = np.array([data.oMi[j].translation for j in range(1, body.model.njoints)])
        np.testing.assert_allclose(got[f], want, atol=1e-5)
