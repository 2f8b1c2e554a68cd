"""The ``.osim`` model: OpenSim's file rules, the body model's numbers, and a model that the
exported ``.mot`` animates joint for joint (an independent kinematics of the file, and OpenSim
itself where the ``opensim`` wheel is installed)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from osim_reader import OsimError, check_motion, forward_kinematics, marker_positions, model_units, read_osim

from pipeline.api import run_clip
from pipeline.body import HINGE_RANGES, ClimberConfig, body_data, build_body_model, default_pose
from pipeline.formats import OPENSIM_VERSION, joint_coordinates, read_mot, read_trc, write_osim
from pipeline.report._exports import coordinates_storage, marker_trajectories, write_motion_exports

ROOT = Path(__file__).parents[2]
DEMO = ROOT / "fixtures" / "demo"
GAIT = ROOT / "../shared/data/opensim-gait2354"
MM = 1e-3


def _random_motion(body, n: int, seed: int, spread: float = 0.6) -> np.ndarray:
    """Configurations scattered about the default pose (``spread`` rad per tangent component)."""
    rng = np.random.default_rng(seed)
    q = np.stack([pin.integrate(body.model, default_pose(body), spread * rng.normal(size=body.nv)) for _ in range(n)])
    for joint, (lo, hi) in HINGE_RANGES.items():  # hinges inside their clamped ranges
        q[:, body.idx_q[joint]] = np.clip(q[:, body.idx_q[joint]], lo + 0.01, hi - 0.01)
    return q


def _joint_centres(body, q: np.ndarray) -> np.ndarray:
    """ClimbTime's pinocchio forward kinematics: every joint centre (N, njoints - 1, 3)."""
    data = body_data(body)
    out = []
    for qk in q:
        pin.forwardKinematics(body.model, data, qk)
        out.append([data.oMi[j].translation.copy() for j in range(1, body.model.njoints)])
    return np.array(out)


def _osim_joint_centres(model, body, mot) -> np.ndarray:
    """The ``.osim``'s kinematics of every ``.mot`` row: each body's origin (its joint centre)."""
    out = []
    for row in mot.data:
        values = {
            c: model_units(model.coordinates[c], v, mot.in_degrees) for c, v in zip(mot.columns, row, strict=True)
        }
        poses = forward_kinematics(model, values)
        out.append([poses[name].p for name in body.body_names])
    return np.array(out)


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    """The bundled demo, run once: its report's exports and the motions they were written from."""
    out = tmp_path_factory.mktemp("osim") / "run"
    run = run_clip(
        DEMO / "clip.mp4", out, wall=DEMO / "wall.yaml", climber=DEMO / "climber.yaml", config=DEMO / "run.yaml"
    )
    return run, run.report.parent / "exports"


def test_the_model_is_the_body_model(tmp_path: Path):
    climber = ClimberConfig(mass_kg=52.0, height_m=1.62, sex="female")
    body = build_body_model(climber)
    path = write_osim(tmp_path / "c.osim", body, name="c")
    assert OPENSIM_VERSION == "40000" and path.read_text().splitlines()[1] == '<OpenSimDocument Version="40000">'
    model = read_osim(path)  # raises on any broken file rule
    assert list(model.bodies) == list(body.body_names)
    assert sum(b.mass for b in model.bodies.values()) == pytest.approx(52.0, abs=1e-9)
    for jid, name in enumerate(body.body_names, start=1):
        inertia, osim = body.model.inertias[jid], model.bodies[name]
        I = inertia.inertia  # noqa: E741
        assert osim.mass == pytest.approx(inertia.mass, rel=1e-12)
        np.testing.assert_allclose(osim.mass_center, inertia.lever, atol=1e-12)
        np.testing.assert_allclose(osim.inertia, [I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]], atol=1e-12)
    parents = {j.child: j.parent for j in model.joints}
    for jid in range(1, body.model.njoints):
        parent = body.model.parents[jid]
        assert parents[body.body_names[jid - 1]] == (body.body_names[parent - 1] if parent else "ground")
    storage = coordinates_storage(body, np.arange(3) / 30, _random_motion(body, 3, 0), name="c")
    assert list(model.coordinates) == list(storage.columns)  # one coordinate per .mot column, same names
    assert [c for names in joint_coordinates(body).values() for c in names] == list(storage.columns)
    knee = model.coordinates["r_knee"]
    assert knee.clamped and knee.rotational and knee.range == pytest.approx(HINGE_RANGES["r_knee"])
    assert not model.coordinates["root_tx"].rotational and model.coordinates["root_rx"].rotational
    markers = marker_trajectories(body, np.arange(3) / 30, _random_motion(body, 3, 0))
    assert list(model.markers) == list(markers.names)
    assert model.markers["contact_RH"].body == "r_hand" and model.markers["r_elbow"].body == "r_forearm"


def test_the_model_opens_in_the_default_climbing_pose(tmp_path: Path):
    body = build_body_model(ClimberConfig())
    model = read_osim(write_osim(tmp_path / "c.osim", body))
    poses = forward_kinematics(model, {name: c.default for name, c in model.coordinates.items()})
    got = np.array([poses[name].p for name in body.body_names])
    np.testing.assert_allclose(got, _joint_centres(body, default_pose(body)[None])[0], atol=1e-9)


def test_the_reader_accepts_opensims_own_model():
    if not GAIT.is_dir():
        pytest.skip("../shared/data is absent")
    model = read_osim(GAIT / "subject01_simbody.osim")
    assert len(model.bodies) == 12 and len(model.coordinates) == 23 and len(model.markers) == 39
    assert model.joints[0].parent == "ground" and model.joints[0].child == "pelvis"
    assert check_motion(model, read_mot(GAIT / "subject01_walk1_ik.mot")) == []


@pytest.mark.parametrize(
    ("old", "new", "problem"),
    [
        ('<OpenSimDocument Version="40000">', '<OpenSimDocument Version="30000">', "not an OpenSim 4.x document"),
        ("<mass>", "<mass>-", "mass .* must be positive"),
        ("<mass_center>0.0 ", "<mass_center>", "mass_center> must hold 3 numbers"),
        ("<inertia>0.", "<inertia>9.", "inertia .* is not a rigid body's"),
        ("<socket_parent>/bodyset/r_thigh<", "<socket_parent>/bodyset/r_femur<", "'/bodyset/r_femur' names neither"),
        ('<Coordinate name="l_knee">', '<Coordinate name="r_knee">', "coordinate 'r_knee' is not unique"),
        ("<coordinates>r_elbow</coordinates>", "<coordinates />", "its SpatialTransform uses"),
        ("<socket_parent_frame>/bodyset/r_hand<", "<socket_parent_frame>/bodyset/hand<", "'/bodyset/hand'"),
        ('<TransformAxis name="rotation3">', '<TransformAxis name="rotation4">', "SpatialTransform axes"),
    ],
)
def test_the_reader_names_every_broken_rule(tmp_path: Path, old: str, new: str, problem: str):
    path = write_osim(tmp_path / "c.osim", build_body_model(ClimberConfig()))
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(OsimError, match=problem):
        read_osim(path)


def test_the_osim_animates_the_mot_as_pinocchio_moves_the_body(tmp_path: Path):
    body = build_body_model(ClimberConfig())
    t, q = np.arange(6) / 30, _random_motion(body, 6, 1, spread=1.0)
    write_motion_exports(tmp_path, body, "m", t, q, None)
    model, mot = read_osim(tmp_path / "m.osim"), read_mot(tmp_path / "m.mot")
    assert mot.in_degrees and check_motion(model, mot) == []
    got = _osim_joint_centres(model, body, mot)
    error = np.abs(got - _joint_centres(body, q)).max()
    assert error < 1e-6  # the .mot's 8 decimals; the rule is a millimetre
    trc = read_trc(tmp_path / "m.trc")
    for k, row in enumerate(mot.data):
        values = {c: model_units(model.coordinates[c], v, True) for c, v in zip(mot.columns, row, strict=True)}
        markers = marker_positions(model, forward_kinematics(model, values))
        np.testing.assert_allclose([markers[n] for n in trc.names], trc.positions[k], atol=1e-6)


def test_euler_angles_stay_continuous_through_180_degrees(tmp_path: Path):
    """A turn through 180 degrees is written unwrapped (OpenSim splines the coordinates)."""
    body = build_body_model(ClimberConfig())
    q = np.repeat(default_pose(body)[None], 21, axis=0)
    angles = np.radians(np.linspace(170.0, 190.0, 21))
    q[:, 3:7] = [pin.Quaternion(pin.exp3(np.array([0.0, 0.0, a]))).coeffs() for a in angles]
    write_motion_exports(tmp_path, body, "m", np.arange(21) / 30, q, None)
    mot = read_mot(tmp_path / "m.mot")
    np.testing.assert_allclose(mot.data[:, mot.columns.index("root_rz")], np.degrees(angles), atol=1e-6)
    assert np.abs(np.diff(mot.data, axis=0)).max() < 5.0  # degrees per frame: no wrap anywhere
    model = read_osim(tmp_path / "m.osim")
    assert check_motion(model, mot) == []
    assert np.abs(_osim_joint_centres(model, body, mot) - _joint_centres(body, q)).max() < 1e-6


def test_a_wrong_euler_order_would_be_caught(tmp_path: Path):
    """The check can fail: the same files turned Z, then Y, then X (extrinsic X-Y-Z) miss by far."""
    body = build_body_model(ClimberConfig())
    t, q = np.arange(3) / 30, _random_motion(body, 3, 2, spread=1.0)
    write_motion_exports(tmp_path, body, "m", t, q, None)
    model, mot = read_osim(tmp_path / "m.osim"), read_mot(tmp_path / "m.mot")
    model.joints = [replace(j, axes=(*j.axes[2::-1], *j.axes[3:])) for j in model.joints]
    assert np.abs(_osim_joint_centres(model, body, mot) - _joint_centres(body, q)).max() > 10 * MM


def test_the_demo_exports_carry_a_model_their_motions_animate(demo_run):
    run, exports = demo_run
    body = build_body_model(ClimberConfig(mass_kg=65.0, height_m=1.75, sex="male"))  # the demo's climber.yaml
    motions = {"optimal": run.load("timing")["q"], "observed": run.load("dynamics").q}
    for name, q in motions.items():
        model, mot, trc = (read_osim(exports / f"{name}.osim"), read_mot(exports / f"{name}.mot"),
                           read_trc(exports / f"{name}.trc"))  # fmt: skip
        q = q[: len(mot.time)]  # the report drops the optimal motion's last, short step
        assert model.name == name and list(model.coordinates) == list(mot.columns)
        assert set(trc.names) <= set(model.markers)
        frames = np.linspace(0, len(mot.time) - 1, 6).round().astype(int)
        got = _osim_joint_centres(model, body, _rows(mot, frames))
        error = np.abs(got - _joint_centres(body, q[frames])).max()
        assert error < 1e-6 < MM, f"{name}: the .osim's joint centres miss pinocchio's by {error} m"
        # outside a range: exactly the hinges that the motion bends past their limits
        bent = {j for j, (lo, hi) in HINGE_RANGES.items() if _outside(q[:, body.idx_q[j]], lo, hi)}
        assert {p.split(":")[0] for p in check_motion(model, mot)} == bent, name


def _rows(mot, frames: np.ndarray):
    return type(mot)(mot.name, mot.time[frames], mot.columns, mot.data[frames], mot.in_degrees)


def _outside(values: np.ndarray, lo: float, hi: float) -> bool:
    return bool(np.any((values < lo) | (values > hi)))


@pytest.fixture(scope="module")
def opensim():
    """The real OpenSim (the ``opensim`` wheel, a dev requirement only); skipped where it is absent."""
    osim = pytest.importorskip("opensim")
    osim.Logger.removeFileSink()  # no opensim.log in the working folder
    osim.Logger.setLevelString("warn")
    return osim


def _transform(t) -> tuple[np.ndarray, np.ndarray]:
    return np.array([[t.R().get(r, c) for c in range(3)] for r in range(3)]), np.array([t.p().get(i) for i in range(3)])


def test_opensim_loads_the_model_and_the_mot_animates_it(demo_run, opensim, tmp_path: Path):
    run, exports = demo_run
    body = build_body_model(ClimberConfig(mass_kg=65.0, height_m=1.75, sex="male"))
    motions = {"optimal": run.load("timing")["q"], "observed": run.load("dynamics").q}
    for name, q in motions.items():
        model = opensim.Model(str(exports / f"{name}.osim"))
        state = model.initSystem()
        assert model.getNumBodies() == 18 and model.getNumCoordinates() == body.nv and model.getNumMarkers() == 22
        assert model.getTotalMass(state) == pytest.approx(body.mass, rel=1e-12)
        model.printToXML(str(tmp_path / f"{name}_resaved.osim"))  # OpenSim's own writing of it
        resaved = read_osim(tmp_path / f"{name}_resaved.osim")
        assert resaved.version > 40000 and set(resaved.coordinates) == set(
            read_osim(exports / f"{name}.osim").coordinates
        )
        table = opensim.TimeSeriesTable(str(exports / f"{name}.mot"))
        assert table.getTableMetaDataAsString("inDegrees") == "yes"
        labels, coordinates = list(table.getColumnLabels()), model.getCoordinateSet()
        assert all(coordinates.contains(label) for label in labels)
        trc = read_trc(exports / f"{name}.trc")
        data = body_data(body)
        for k in np.linspace(0, table.getNumRows() - 1, 6).round().astype(int):
            row = table.getRowAtIndex(int(k))
            for i, label in enumerate(labels):
                coordinate = coordinates.get(label)
                rotational = coordinate.getMotionType() == opensim.Coordinate.Rotational
                coordinate.setValue(state, np.radians(row[i]) if rotational else row[i], False)
            model.realizePosition(state)
            pin.forwardKinematics(body.model, data, q[k])
            for jid, segment in enumerate(body.body_names, start=1):
                R, p = _transform(model.getBodySet().get(segment).getTransformInGround(state))
                np.testing.assert_allclose(p, data.oMi[jid].translation, atol=1e-6)
                np.testing.assert_allclose(R, data.oMi[jid].rotation, atol=1e-6)
            markers = model.getMarkerSet()
            for m, marker in enumerate(trc.names):
                where = markers.get(marker).getLocationInGround(state)
                np.testing.assert_allclose([where.get(i) for i in range(3)], trc.positions[k, m], atol=1e-6)


def test_opensim_inverse_kinematics_follows_the_trc(demo_run, opensim, tmp_path: Path):
    """OpenSim's IK on the exported markers, from the model's default pose, finds the motion again."""
    _, exports = demo_run
    for name in ("optimal", "observed"):
        model = opensim.Model(str(exports / f"{name}.osim"))  # kept referenced: the tool does not own it
        tool = opensim.InverseKinematicsTool()
        tool.setModel(model)
        tool.setMarkerDataFileName(str(exports / f"{name}.trc"))
        trc = read_trc(exports / f"{name}.trc")
        tool.setStartTime(float(trc.time[0]))
        tool.setEndTime(float(trc.time[-1]))
        tool.setResultsDir(str(tmp_path / name))
        tool.setOutputMotionFileName(str(tmp_path / f"{name}_ik.mot"))
        tool.set_report_errors(True)
        assert tool.run()
        errors = opensim.TimeSeriesTable(str(tmp_path / name / "_ik_marker_errors.sto"))
        rms = errors.getDependentColumn("marker_error_RMS").to_numpy()
        worst = errors.getDependentColumn("marker_error_max").to_numpy()
        assert len(rms) == len(trc.time) and rms.max() < 2 * MM and worst.max() < 10 * MM, (
            name,
            rms.max(),
            worst.max(),
        )
