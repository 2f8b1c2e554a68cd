"""The CLI, end to end on tiny data, asserting on the artefacts it writes."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from pipeline.cli import app

ROOT = Path(__file__).parents[2]
runner = CliRunner()


def _climbtime(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "pipeline", *args], capture_output=True, text=True, cwd=ROOT)


@pytest.mark.parametrize("command", [[], ["run"], ["stage"], ["status"], ["demo"], ["config", "show"]])
def test_help(command):
    result = runner.invoke(app, [*command, "--help"])
    assert result.exit_code == 0 and "Usage" in result.output


def test_demo_twice_then_status(tmp_path: Path):
    first = _climbtime("demo", "--out", str(tmp_path / "demo"))
    assert first.returncode == 0, first.stderr
    assert "computed  video" in first.stderr
    video = json.loads((tmp_path / "demo" / "video" / "video.json").read_text())
    assert video["frames"] == 75 and video["width"] == 640
    second = _climbtime("demo", "--out", str(tmp_path / "demo"))
    assert "cached    video" in second.stderr and "computed" not in second.stderr
    status = _climbtime("status", str(tmp_path / "demo"))
    assert status.returncode == 0 and "cached" in status.stderr


def test_run_stops_nonzero_at_an_unbuilt_stage(tmp_path: Path):
    demo = ROOT / "fixtures" / "demo"
    wall = str(demo / "wall.yaml")
    result = _climbtime("run", str(demo / "clip.mp4"), "--wall", wall, "--out", str(tmp_path / "run"))
    if result.returncode == 0:
        pytest.skip("every stage has been built: nothing left to refuse")
    assert result.returncode == 2 and "have not been built yet" in result.stderr
    assert (tmp_path / "run" / "video" / "video.json").is_file()


def test_stage_command_and_force(tmp_path: Path):
    clip = ROOT / "fixtures" / "demo" / "clip.mp4"
    _climbtime("run", str(clip), "--out", str(tmp_path / "run"))
    again = _climbtime("stage", "video", "--run", str(tmp_path / "run"))
    assert again.returncode == 0 and "cached    video" in again.stderr
    forced = _climbtime("stage", "video", "--run", str(tmp_path / "run"), "--force")
    assert "computed  video" in forced.stderr


def test_bad_inputs_exit_nonzero_with_a_clear_message(tmp_path: Path):
    missing = _climbtime("run", str(tmp_path / "nope.mp4"), "--out", str(tmp_path / "run"))
    assert missing.returncode == 2 and "nope.mp4: clip file not found" in missing.stderr
    bad = tmp_path / "bad.mp4"
    bad.write_text("definitely not a video\n" * 20)
    unreadable = _climbtime("run", str(bad), "--out", str(tmp_path / "run2"))
    assert unreadable.returncode == 2 and "not a readable video" in unreadable.stderr
    assert not (tmp_path / "run2" / "video").exists()
    unknown = _climbtime("stage", "nonsense", "--run", str(tmp_path / "run2"))
    assert unknown.returncode == 2 and "valid stages: video" in unknown.stderr
    not_a_run = _climbtime("status", str(tmp_path))
    assert not_a_run.returncode == 2 and "not a run folder" in not_a_run.stderr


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
