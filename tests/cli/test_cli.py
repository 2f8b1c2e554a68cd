"""The CLI, end to end on the bundled demo, asserting on the artefacts it writes.

The whole pipeline runs once (module fixture); the other commands reuse that run folder.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pipeline.cli import app
from pipeline.stages import STAGES

ROOT = Path(__file__).parents[2]
DEMO = ROOT / "fixtures" / "demo"
runner = CliRunner()


def _climbtime(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pipeline", *args], capture_output=True, text=True, cwd=ROOT)


def _demo_inputs() -> list[str]:
    return [
        str(DEMO / "clip.mp4"),
        "--wall",
        str(DEMO / "wall.yaml"),
        "--climber",
        str(DEMO / "climber.yaml"),
        "--config",
        str(DEMO / "run.yaml"),
    ]


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    out = tmp_path_factory.mktemp("demo") / "run"
    return out, _climbtime("demo", "--out", str(out))


@pytest.mark.parametrize("command", [[], ["run"], ["stage"], ["status"], ["demo"], ["config", "show"]])
def test_help(command):
    result = runner.invoke(app, [*command, "--help"])
    assert result.exit_code == 0 and "Usage" in result.output


def test_demo_runs_every_stage_and_ends_with_the_report(demo_run):
    out, first = demo_run
    assert first.returncode == 0, first.stderr
    for spec in STAGES:
        assert f"computed  {spec.name}" in first.stderr, spec.name
    video = json.loads((out / "video" / "video.json").read_text())
    assert video["frames"] == 75 and video["width"] == 640
    assert (out / "report" / "index.html").is_file()
    report = json.loads((out / "report" / "report.json").read_text())
    assert report["moves"] and report["totals"]["optimal_s"] > 0


def test_second_run_recomputes_nothing_and_status_says_so(demo_run):
    out, _ = demo_run
    again = _climbtime("run", *_demo_inputs(), "--out", str(out))
    assert again.returncode == 0, again.stderr
    assert "computed" not in again.stderr and again.stderr.count("cached") == len(STAGES)
    status = _climbtime("status", str(out))
    assert status.returncode == 0 and status.stderr.count("cached") == len(STAGES)


def test_one_changed_setting_recomputes_that_stage_and_later_only(demo_run, tmp_path):
    out, _ = demo_run
    config = tmp_path / "run.yaml"
    config.write_text((DEMO / "run.yaml").read_text() + "report:\n  latency_threshold_s: 0.7\n")
    inputs = _demo_inputs()
    inputs[inputs.index("--config") + 1] = str(config)
    changed = _climbtime("run", *inputs, "--out", str(out))
    assert changed.returncode == 0, changed.stderr
    assert "computed  report" in changed.stderr and changed.stderr.count("computed") == 1
    manifest = json.loads((out / "report" / "manifest.json").read_text())
    assert manifest["config"]["report"]["latency_threshold_s"] == 0.7


def test_demo_observed_motion_is_the_fitted_body_and_the_physics_holds(demo_run):
    """The demo is the synthetic static_vertical clip: its observed dynamics come from the body fit."""
    out, _ = demo_run
    fit = json.loads((out / "bodyfit" / "bodyfit.json").read_text())
    assert fit["status_counts"]["fitted"] == fit["frames"] == 75
    assert fit["reprojection_rel_median"] < 0.035 and fit["pin_error_m_median"] < 0.03  # measured 0.027, 0.023
    dyn = json.loads((out / "dynamics" / "summary.json").read_text())
    assert dyn["max_residual"] < 1e-6 and dyn["max_friction_violation_N"] < 1e-6
    assert dyn["status_counts"]["unsupported"] <= 0.10 * dyn["frames"]  # measured 6 of 75


def test_stage_command_and_force(demo_run):
    out, _ = demo_run
    again = _climbtime("stage", "contacts", "--run", str(out))
    assert again.returncode == 0 and "cached    contacts" in again.stderr and "computed" not in again.stderr
    forced = _climbtime("stage", "video", "--run", str(out), "--force")
    assert "computed  video" in forced.stderr


def test_bad_inputs_exit_nonzero_with_a_clear_message(tmp_path: Path):
    missing = _climbtime("run", str(tmp_path / "nope.mp4"), "--out", str(tmp_path / "run"))
    assert missing.returncode == 3 and "nope.mp4: clip file not found" in missing.stderr
    bad = tmp_path / "bad.mp4"
    bad.write_text("definitely not a video\n" * 20)
    unreadable = _climbtime("run", str(bad), "--out", str(tmp_path / "run2"))
    assert unreadable.returncode == 3 and "not a readable video" in unreadable.stderr
    assert not (tmp_path / "run2" / "video").exists()
    unknown = _climbtime("stage", "nonsense", "--run", str(tmp_path / "run2"))
    assert unknown.returncode == 3 and "valid stages: video" in unknown.stderr
    not_a_run = _climbtime("status", str(tmp_path))
    assert not_a_run.returncode == 3 and "not a run folder" in not_a_run.stderr
    shutil.rmtree(tmp_path / "run2", ignore_errors=True)


def test_config_show_prints_every_section():
    result = runner.invoke(app, ["config", "show"])
    assert result.exit_code == 0
    assert "climber:" in result.output and "mass_kg: 65.0" in result.output


def test_climber_box_option_sets_the_pose2d_hint():
    from pipeline.cli._pipeline_cmds import with_climber_box
    from pipeline.config import PipelineConfig
    from pipeline.errors import ConfigError

    cfg = with_climber_box(PipelineConfig(), "40,380,300,880")
    assert cfg.pose2d.climber_box == (40.0, 380.0, 300.0, 880.0)
    with pytest.raises(ConfigError, match="four numbers"):
        with_climber_box(PipelineConfig(), "1,2,3")
    with pytest.raises(ConfigError, match="x1 > x0"):
        with_climber_box(PipelineConfig(), "300,380,40,880")


def test_demo_report_loads_in_headless_chromium(demo_run, tmp_path):
    from browser import chromium, load_page

    if chromium() is None:
        pytest.skip("Debian chromium is not installed (scripts/setup.sh installs it)")
    out, _ = demo_run
    dom, console, shot = load_page(out / "report" / "index.html", tmp_path)
    assert console == [], console
    assert 'data-images-ok="yes"' in dom and 'data-video-ready="yes"' in dom
    assert '<table id="moves">' in dom and "assets/plotly.min.js" in dom and "assets/overlay.mp4" in dom
    assert shot.is_file() and shot.stat().st_size > 10_000


def test_version_and_help_answer_without_loading_the_stages():
    """``--help`` and ``--version`` import no stage (issue 19: they took ~5 s)."""
    code = (
        "import sys, pipeline.cli as c; sys.argv = ['climbtime', '--version']\n"
        "try:\n    c.main()\nexcept SystemExit as e:\n    assert e.code == 0\n"
        "heavy = [m for m in ('cv2', 'pinocchio', 'onnxruntime', 'open3d', 'pipeline.stages') if m in sys.modules]\n"
        "print(heavy)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    lines = done.stdout.strip().splitlines()
    assert done.returncode == 0 and lines[0].startswith("climbtime ") and lines[1] == "[]", done.stdout + done.stderr


def test_status_json_is_machine_readable(demo_run):
    out, _ = demo_run
    done = _climbtime("status", str(out), "--json")
    states = json.loads(done.stdout)
    assert done.returncode == 0 and [s["stage"] for s in states][:3] == ["video", "pose2d", "wall"]
    assert {s["state"] for s in states} == {"cached"} and all(s["key"] == s["linked"] for s in states)


def test_a_run_without_wall_references_warns_at_the_console(tmp_path):
    """No --wall: the approximate fronto-parallel wall is said at the console, not only in the report."""
    done = _climbtime("run", str(DEMO / "clip.mp4"), "--out", str(tmp_path / "run"))
    assert done.returncode == 0, done.stderr
    said = " ".join(done.stderr.split())
    assert "warning: no wall references: the wall is APPROXIMATE" in said
    assert "note: no --climber: the climber is taken to be 65 kg and 1.75 m tall" in said


def test_quiet_says_nothing_but_errors(demo_run):
    out, _ = demo_run
    quiet = _climbtime("-q", "demo", "--out", str(out))
    assert quiet.returncode == 0 and quiet.stderr.strip() == "" and quiet.stdout.strip() == ""
    failed = _climbtime("-q", "status", str(out / "nowhere"))
    assert failed.returncode == 3 and "not a run folder" in failed.stderr


@pytest.mark.parametrize("argv", [["--version"], ["stage", "nosuchstage", "--run", "nowhere"]], ids=["ok", "error"])
def test_main_freezes_the_collector_before_the_interpreter_exits(argv, monkeypatch):
    """So the collections at exit skip every object of the run (0.12 s of the demo's 3 s)."""
    import gc

    from pipeline.cli import main

    monkeypatch.setattr(sys, "argv", ["climbtime", *argv])
    gc.unfreeze()
    try:
        with pytest.raises(SystemExit):
            main()
        assert gc.get_freeze_count() > 0
    finally:
        gc.unfreeze()
