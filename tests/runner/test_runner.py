"""The stage framework: cache hits and misses, partial recompute, SIGKILL, corruption, --force."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fake_stages import FAKE_STAGES

from pipeline.cache import StageSpec
from pipeline.config import PipelineConfig
from pipeline.errors import StageNotAvailableError
from pipeline.runner import create_run_folder, run_stages, run_status


def _run(run_dir: Path, clip: Path, config: PipelineConfig | None = None, **kwargs):
    folder = create_run_folder(run_dir, config or PipelineConfig(), {"clip": clip})
    return run_stages(folder, stages=FAKE_STAGES, **kwargs)[0]


def _actions(outcomes) -> dict[str, str]:
    return {o.name: o.action for o in outcomes}


def test_second_run_recomputes_nothing(tmp_path, clip, calls):
    first = _run(tmp_path / "run", clip)
    second = _run(tmp_path / "run", clip)
    assert _actions(first) == {"a": "computed", "b": "computed", "c": "computed"}
    assert _actions(second) == {"a": "cached", "b": "cached", "c": "cached"}
    assert calls.read_text().split() == ["a", "b", "c"]


def test_changed_setting_recomputes_that_stage_and_later_only(tmp_path, clip, calls):
    _run(tmp_path / "run", clip)
    heavier = PipelineConfig(climber={"mass_kg": 80.0})
    outcomes = _run(tmp_path / "run", clip, heavier)
    assert _actions(outcomes) == {"a": "cached", "b": "computed", "c": "computed"}
    assert (tmp_path / "run" / "c" / "c.txt").read_text().startswith("mass=80.0")


def test_changed_source_recomputes_everything(tmp_path, clip, calls):
    _run(tmp_path / "run", clip)
    clip.write_bytes(b"another clip")
    assert set(_actions(_run(tmp_path / "run", clip)).values()) == {"computed"}


def test_force_recomputes_only_that_stage(tmp_path, clip, calls):
    _run(tmp_path / "run", clip)
    outcomes = _run(tmp_path / "run", clip, force=frozenset({"b"}))
    assert _actions(outcomes) == {"a": "cached", "b": "computed", "c": "cached"}


def test_corrupted_artefact_is_detected_and_recomputed(tmp_path, clip, calls):
    _run(tmp_path / "run", clip)
    target = tmp_path / "run" / "b" / "b.json"
    good = target.read_text()
    target.write_text('{"tampered": true}')
    folder = create_run_folder(tmp_path / "run", PipelineConfig(), {"clip": clip})
    assert dict((p.spec.name, s) for p, s in run_status(folder, FAKE_STAGES))["b"] == "corrupted"
    outcomes = _run(tmp_path / "run", clip)
    assert _actions(outcomes) == {"a": "cached", "b": "computed", "c": "cached"}
    assert (tmp_path / "run" / "b" / "b.json").read_text() == good


def test_status_reports_cached_stale_missing(tmp_path, clip, calls):
    folder = create_run_folder(tmp_path / "run", PipelineConfig(), {"clip": clip})
    assert {s for _, s in run_status(folder, FAKE_STAGES)} == {"missing"}
    _run(tmp_path / "run", clip)
    changed = create_run_folder(tmp_path / "run", PipelineConfig(climber={"mass_kg": 70.0}), {"clip": clip})
    states = {p.spec.name: s for p, s in run_status(changed, FAKE_STAGES)}
    assert states == {"a": "cached", "b": "stale", "c": "stale"}


def test_manifest_records_inputs_config_and_versions(tmp_path, clip, calls):
    _run(tmp_path / "run", clip)
    folder = create_run_folder(tmp_path / "run", PipelineConfig(), {"clip": clip})
    plan_b = next(p for p, _ in run_status(folder, FAKE_STAGES) if p.spec.name == "b")
    manifest = folder.store.manifest("b", plan_b.key)
    assert manifest.inputs == {"a": plan_b.input_keys["a"]}
    assert manifest.config == {"climber": PipelineConfig().climber.model_dump(mode="json")}
    assert "numpy" in manifest.libraries and manifest.wall_time_s >= 0
    assert set(manifest.files) == {"b.json"}


def test_unavailable_stage_raises_after_running_those_before(tmp_path, clip, calls):
    stages = (*FAKE_STAGES[:2], StageSpec("c", inputs=("b",), sections=("report",), version="0", issue="#99"))
    folder = create_run_folder(tmp_path / "run", PipelineConfig(), {"clip": clip})
    with pytest.raises(StageNotAvailableError, match=r"c \(issue #99\)"):
        run_stages(folder, stages=stages)
    assert calls.read_text().split() == ["a", "b"]
    outcomes, blocked = run_stages(folder, stages=stages, skip_unavailable=True)
    assert _actions(outcomes) == {"a": "cached", "b": "cached"} and [p.spec.name for p in blocked] == ["c"]


_CHILD = """
import sys
sys.path.insert(0, {tests!r})
from pathlib import Path
from fake_stages import FAKE_STAGES
from pipeline.config import PipelineConfig
from pipeline.runner import create_run_folder, run_stages
folder = create_run_folder(Path({run!r}), PipelineConfig(), {{"clip": Path({clip!r})}})
run_stages(folder, stages=FAKE_STAGES)
"""


def test_sigkill_mid_stage_then_rerun_equals_uninterrupted_run(tmp_path, clip, calls):
    started = tmp_path / "started"
    env = {**os.environ, "CLIMBTIME_TEST_HANG_IN": "b", "CLIMBTIME_TEST_STARTED": str(started)}
    code = _CHILD.format(tests=str(Path(__file__).parent), run=str(tmp_path / "killed"), clip=str(clip))
    child = subprocess.Popen([sys.executable, "-c", code], env=env)
    deadline = time.monotonic() + 60
    while not started.exists() and time.monotonic() < deadline and child.poll() is None:
        time.sleep(0.05)
    assert started.exists(), "the child never reached stage b"
    child.send_signal(signal.SIGKILL)
    child.wait()
    assert not (tmp_path / "killed" / "b").exists()
    assert list((tmp_path / "killed" / ".cache" / "b").glob(".partial-*")), "the partial output should remain"
    resumed = _run(tmp_path / "killed", clip)
    assert _actions(resumed) == {"a": "cached", "b": "computed", "c": "computed"}
    _run(tmp_path / "clean", clip)
    for stage, name in (("a", "a.json"), ("b", "b.json"), ("c", "c.txt")):
        assert (tmp_path / "killed" / stage / name).read_bytes() == (tmp_path / "clean" / stage / name).read_bytes()
    assert not list((tmp_path / "killed" / ".cache").glob("*/.partial-*"))


def test_planning_a_run_loads_no_stage_library():
    """The runner and the stage declarations are imported before any stage runs, by every command:
    the stages' libraries load when their stage first runs (or ahead, beside another stage)."""
    heavy = ("scipy", "cv2", "av", "onnxruntime", "pinocchio", "plotly")
    code = f"import sys, pipeline.runner, pipeline.stages\nprint([m for m in {heavy!r} if m in sys.modules])"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]", done.stdout
