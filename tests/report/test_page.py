"""The report folder end to end on small synthetic inputs, checked in headless Chromium."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from browser import broken_links, chromium, load_page

from pipeline.body import ClimberConfig, body_data, build_body_model, com, contact_points, default_pose
from pipeline.formats import read_mot, read_trc
from pipeline.report import ClipLayers, Motion, ObservedSets, ReplayLayer, ReportConfig, ReportData, build_report
from pipeline.report._cautions import trimmed_caution, wall_caution
from pipeline.report._exports import write_motion_exports
from pipeline.report._header import report_header
from pipeline.video import probe_video

DEMO_CLIP = Path(__file__).parents[2] / "fixtures" / "demo" / "clip.mp4"
CLIMB = {
    "format": "climbtime.climb/1",
    "n_sets": 6,
    "first": 2,
    "last": 4,
    "left_out": [
        {"set": 1, "reason": "before the start (set 2: the first with 1 hand and 1 foot on holds)"},
        {"set": 5, "reason": "after the climber left the wall (move 4→5 changes 3 limbs ...)"},
        {"set": 6, "reason": "after the climber left the wall (move 4→5 changes 3 limbs ...)"},
    ],
}


def _motion(body, n: int, seed: int) -> Motion:
    rng = np.random.default_rng(seed)
    q0 = default_pose(body)
    q = np.stack([pin.integrate(body.model, q0, 0.05 * np.sin(k / 5) * rng.normal(size=body.nv)) for k in range(n)])
    data = body_data(body)
    return Motion(
        t=np.arange(n) / 25,
        q=q,
        forces=rng.normal(0, 100, (n, 4, 3)),
        torques=rng.normal(0, 20, (n, 43)),
        in_contact=np.ones((n, 4), bool),
        com=com(body, data, q),
    )


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> tuple[Path, ReportData]:
    out = tmp_path_factory.mktemp("report")
    body = build_body_model(ClimberConfig())
    info = probe_video(DEMO_CLIP)
    optimal = _motion(body, 40, 0)
    holds = {
        "f1": np.array([0.1, 0.3, 0]),
        "f2": np.array([0.4, 0.3, 0]),
        "h1": np.array([0.0, 1.8, 0]),
        "h2": np.array([0.5, 1.8, 0]),
        "h3": np.array([0.1, 2.2, 0]),
    }
    observed = ObservedSets(
        ("A", "B", "C"),
        (("f1", "f2", "h1", "h2"), ("f1", "f2", None, "h2"), ("f1", "f2", "h3", "h2")),
        np.array([0.0, 1.0, 2.0]),
        np.array([1.0, 2.0, 3.0]),
    )
    n = info.frames
    holds_px = np.tile(np.array([[100, 300], [200, 300], [80, 60], [220, 60], [120, 30]], float), (n, 1, 1))
    contact_px = np.tile(np.array([[100, 300], [200, 300], [80, 60], [220, 60]], float), (n, 1, 1))
    clip = ClipLayers(None, holds_px, contact_px, contact_px + np.array([0.0, -40.0]), tuple("A→B" for _ in range(n)))
    data = body_data(body)
    joints = np.stack([_joints(body, data, qk) for qk in optimal.q])
    replay = ReplayLayer(
        optimal.t,
        joints,
        contact_points(body, data, optimal.q),
        tuple((int(body.model.parents[j]) - 1, j - 1) for j in range(2, body.model.njoints)),
        np.array(list(holds.values())),
        0.0,
    )
    rd = ReportData(
        title="Test route",
        observed=observed,
        holds=holds,
        optimal_key_times=np.array([0.0, 0.5, 1.2]),
        energy_optimal=np.array([10.0, 12.0]),
        body=body,
        optimal=optimal,
        observed_motion=_motion(body, 30, 1),
        energy_observed=np.array([20.0, 30.0]),
        video=info,
        clip_layers=clip,
        replay=replay,
        header=report_header("synthetic.mp4", ClimberConfig(), {"type": "fronto_parallel", "approximate": True}, {}),
        cautions=(wall_caution(True), trimmed_caution(CLIMB, 3)),
        climb=CLIMB,
        hold_names={"h3": "F12"},
        wall_image=(np.full((60, 40, 3), 200, np.uint8), (-0.5, 0.9, 0.0, 2.5)),
    )
    build_report(out, rd, ReportConfig(overlay_max_width=320))
    return out, rd


def _joints(body, data, q):
    pin.forwardKinematics(body.model, data, q)
    return np.array([data.oMi[j].translation for j in range(1, body.model.njoints)])


def test_report_files(report):
    out, _ = report
    for name in (
        "index.html",
        "report.json",
        "moves.csv",
        "assets/plotly.min.js",
        "assets/overlay.mp4",
        "assets/wall.jpg",
        "exports/optimal.mot",
        "exports/optimal.osim",
        "exports/observed.osim",
        "exports/observed.trc",
        "exports/optimal.bvh",
        "exports/observed_forces.csv",
    ):
        assert (out / name).is_file(), name
    payload = json.loads((out / "report.json").read_text())
    assert len(payload["moves"]) == 2 and payload["totals"]["observed_s"] == pytest.approx(2.0)
    assert payload["totals"]["optimal_s"] == pytest.approx(1.2)
    assert payload["climb"] == CLIMB  # which video contact sets the moves are, and which were left out
    assert payload["header"]["clip"] == "synthetic.mp4" and payload["header"]["climber_defaulted"]
    assert [w["title"] for w in payload["warnings"]] == ["Approximate wall", "3 of 6 contact sets analysed"]
    assert payload["moves"][1]["holds"] == "RH → F12"
    info = probe_video(out / "assets" / "overlay.mp4")
    assert info.frames == probe_video(DEMO_CLIP).frames and info.width == 640  # two 320 px halves


def test_exports_read_back_into_the_same_numbers(report):
    out, rd = report
    mot = read_mot(out / "exports" / "optimal.mot")
    np.testing.assert_allclose(mot.time, rd.optimal.t, atol=1e-8)
    np.testing.assert_allclose(mot.data[:, :3], rd.optimal.q[:, :3], atol=1e-7)
    assert mot.columns[:6] == ("root_tx", "root_ty", "root_tz", "root_rx", "root_ry", "root_rz")
    assert "r_knee" in mot.columns and "r_shoulder_rz" in mot.columns and mot.in_degrees
    knee = rd.body.idx_q["r_knee"].start
    np.testing.assert_allclose(mot.data[:, mot.columns.index("r_knee")], np.degrees(rd.optimal.q[:, knee]), atol=1e-6)
    trc = read_trc(out / "exports" / "optimal.trc")
    data = body_data(rd.body)
    np.testing.assert_allclose(trc.positions[:, -4:], contact_points(rd.body, data, rd.optimal.q), atol=1e-6)
    assert trc.names[-4:] == ("contact_RF", "contact_LF", "contact_RH", "contact_LH")


def test_page_loads_in_headless_chromium(report, tmp_path):
    if chromium() is None:
        pytest.skip("Debian chromium is not installed (scripts/setup.sh installs it)")
    out, _ = report
    dom, console, shot = load_page(out / "index.html", tmp_path)
    assert console == [], console
    assert 'data-plots-ok="yes"' in dom, "a plot of the report was not drawn"
    assert 'data-video-ready="yes"' in dom, "the overlay video did not load"
    assert broken_links(dom, out / "index.html") == []
    assert '<table id="moves">' in dom and dom.count("<tr") == 3 + 4  # the moves, and the header table
    assert "RH → F12" in dom and "synthetic.mp4" in dom and "DEFAULT values" in dom
    assert dom.index("Approximate wall") < dom.index("3 of 6 contact sets analysed")  # most serious first
    assert 'xlink:href="assets/wall.jpg"' in dom  # the hold map's picture of the wall
    assert shot.is_file() and shot.stat().st_size > 10_000


def test_every_file_of_the_report_is_linked_even_a_new_kind_of_export(tmp_path, monkeypatch):
    """The page links what exports/ holds, whatever its kind: a new export needs no change to the page."""
    import pipeline.report._build as build

    def exports_and_a_model(folder, *args):
        written = write_motion_exports(folder, *args)
        (folder / "climber.osim").write_text("<OpenSimDocument/>\n")
        return written

    monkeypatch.setattr(build, "write_motion_exports", exports_and_a_model)
    rd = _small_report_data()
    build_report(tmp_path, rd, ReportConfig(overlay_video=False))
    page = (tmp_path / "index.html").read_text()
    written = sorted(p.relative_to(tmp_path).as_posix() for p in (tmp_path / "exports").iterdir())
    assert "exports/climber.osim" in written and "exports/optimal.mot" in written
    for name in [*written, "report.json", "moves.csv"]:
        assert f"href='{name}'" in page, name
    assert "id='warnings'" not in page and "Warnings" not in page  # no warning, no box


def _small_report_data() -> ReportData:
    body = build_body_model(ClimberConfig())
    holds = {"a": np.array([0.0, 0.5, 0]), "b": np.array([0.3, 0.5, 0]), "c": np.array([0.0, 1.8, 0])}
    observed = ObservedSets(
        ("1", "2"), (("a", "b", "c", None), ("a", "b", "c", "c")), np.array([0.0, 1.0]), np.array([0.5, 1.5])
    )
    return ReportData(
        title="small",
        observed=observed,
        holds=holds,
        optimal_key_times=np.array([0.0, 0.6]),
        energy_optimal=np.array([5.0]),
        body=body,
        optimal=_motion(body, 20, 2),
    )


def test_plausibility_notes_flag_reach_and_slow_optimum():
    from pipeline.report._notes import plausibility_notes

    assert plausibility_notes(0.01, 5.0, 10.0) == ()
    reach, slow = plausibility_notes(0.9, 48.3, 11.1)
    assert "90 cm" in reach and "48.3 s" in slow and "11.1 s" in slow
    assert len(plausibility_notes(0.01, 12.0, 10.0)) == 1


def test_climb_notes_name_the_sets_left_out_and_why():
    from pipeline.report._notes import climb_notes

    assert climb_notes(None) == () and climb_notes({**CLIMB, "left_out": []}) == ()
    (note,) = climb_notes(CLIMB)
    assert "contact sets 2-4 of the 6 seen in the video" in note
    assert "set 1 before the start (set 2" in note and "sets 5-6 after the climber left the wall (move 4→5" in note
