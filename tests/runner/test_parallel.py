"""Independent stages side by side: in child processes, the same artefacts as in turn, a failing
branch fails the run while the other's artefacts stay cached, Ctrl-C and SIGKILL keep nothing
half-written and leave no stage running, and the demo's data are the same byte for byte."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fake_stages import BRANCH_SECONDS, BRANCHED_STAGES, FAIL_IN

from pipeline.config import PipelineConfig
from pipeline.errors import ConfigError, EstimationError
from pipeline.runner import WORKERS_ENV, create_run_folder, run_stages, stage_workers

ROOT = Path(__file__).resolve().parents[2]


def _run(run_dir: Path, clip: Path, workers: int, **kwargs):
    folder = create_run_folder(run_dir, PipelineConfig(), {"clip": clip})
    return folder, run_stages(folder, stages=BRANCHED_STAGES, workers=workers, **kwargs)[0]


def _log(calls: Path) -> dict[str, dict[str, float]]:
    """Per stage: its pid, and for b and d when they started and ended (s)."""
    found: dict[str, dict[str, float]] = {}
    for line in calls.read_text().splitlines():
        name, *fields = line.split()
        for key, value in (f.split("=") for f in fields):
            found.setdefault(name, {})[key] = float(value)
    return found


def test_independent_stages_run_side_by_side_in_child_processes(tmp_path, clip, calls):
    start = time.perf_counter()
    _, outcomes = _run(tmp_path / "run", clip, workers=2)
    wall = time.perf_counter() - start
    log = _log(calls)
    assert [o.name for o in outcomes] == ["a", "b", "d", "e"] and {o.action for o in outcomes} == {"computed"}
    assert log["a"]["pid"] == log["e"]["pid"] == os.getpid()  # alone: in this process
    assert len({log["b"]["pid"], log["d"]["pid"], os.getpid()}) == 3  # side by side: one child each
    assert log["b"]["start"] < log["d"]["end"] and log["d"]["start"] < log["b"]["end"]  # they overlapped
    assert wall < 2 * BRANCH_SECONDS + 1.0, wall


def test_one_worker_runs_every_stage_in_turn_here(tmp_path, clip, calls):
    _run(tmp_path / "run", clip, workers=1)
    log = _log(calls)
    assert {log[n]["pid"] for n in "abde"} == {os.getpid()}
    assert log["b"]["end"] <= log["d"]["start"]


def test_side_by_side_and_in_turn_publish_the_same_artefacts(tmp_path, clip, calls):
    both, _ = _run(tmp_path / "both", clip, workers=2)
    alone, _ = _run(tmp_path / "alone", clip, workers=1)
    for stage in ("a", "b", "d", "e"):
        assert both.store.linked_key(stage) == alone.store.linked_key(stage)
        files = sorted(p.name for p in (both.path / stage).iterdir())
        assert files == sorted(p.name for p in (alone.path / stage).iterdir())
        for name in files:
            if name != "manifest.json":  # it holds the wall time
                assert (both.path / stage / name).read_bytes() == (alone.path / stage / name).read_bytes()
    _, again = _run(tmp_path / "both", clip, workers=2)
    assert {o.action for o in again} == {"cached"}


def test_a_failing_branch_fails_the_run_and_the_other_branch_stays_cached(tmp_path, clip, calls, monkeypatch):
    monkeypatch.setenv(FAIL_IN, "d")
    seen = []
    with pytest.raises(EstimationError, match="stage d cannot estimate"):
        _run(tmp_path / "run", clip, workers=2, on_stage=lambda o: seen.append(o.name))
    assert seen == ["a", "b"]  # b, running beside d when it failed, ran to its end and was published
    folder = create_run_folder(tmp_path / "run", PipelineConfig(), {"clip": clip})
    assert folder.store.verify("b", folder.store.linked_key("b"))
    assert not (tmp_path / "run" / "d").exists() and not (tmp_path / "run" / "e").exists()
    assert not list((tmp_path / "run" / ".cache").glob("*/.partial-*"))
    monkeypatch.delenv(FAIL_IN)
    _, outcomes = _run(tmp_path / "run", clip, workers=2)
    assert {o.name: o.action for o in outcomes} == {"a": "cached", "b": "cached", "d": "computed", "e": "computed"}


_CHILD = """
import sys
sys.path.insert(0, {tests!r})
from pathlib import Path
from fake_stages import BRANCHED_STAGES
from pipeline.config import PipelineConfig
from pipeline.runner import create_run_folder, run_stages
folder = create_run_folder(Path({run!r}), PipelineConfig(), {{"clip": Path({clip!r})}})
try:
    run_stages(folder, stages=BRANCHED_STAGES, workers=2)
except KeyboardInterrupt:
    sys.exit(130)
"""


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _hang_both(tmp_path: Path, clip: Path) -> tuple[subprocess.Popen, list[int]]:
    """A run whose b and d hang side by side, half their output written; the children's pids."""
    started = tmp_path / "started"
    started.mkdir()
    env = {**os.environ, "CLIMBTIME_TEST_HANG_IN": "both", "CLIMBTIME_TEST_STARTED": str(started)}
    code = _CHILD.format(tests=str(Path(__file__).parent), run=str(tmp_path / "run"), clip=str(clip))
    # Ctrl-C as a terminal gives it: a shell without job control starts background jobs with SIGINT
    # ignored, and a Python started so never raises KeyboardInterrupt (how CI was once launched here)
    proc = subprocess.Popen([sys.executable, "-c", code], env=env, preexec_fn=_default_sigint)
    deadline = time.monotonic() + 60
    while len(list(started.iterdir())) < 2 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    pids = [int(p.name.split("-")[1]) for p in started.iterdir()]
    assert len(pids) == 2, "b and d never ran side by side"
    return proc, pids


def _gone(pid: int, timeout: float = 10.0) -> bool:
    """Whether ``pid`` has exited (a zombie nobody reaped counts as gone)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (FileNotFoundError, ProcessLookupError):
            return True
        if state in ("Z", "X"):
            return True
        time.sleep(0.05)
    return False


def test_ctrl_c_stops_the_children_and_keeps_nothing_half_written(tmp_path, clip, calls):
    proc, pids = _hang_both(tmp_path, clip)
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=30) == 130
    assert all(_gone(pid) for pid in pids)
    assert not list((tmp_path / "run" / ".cache").glob("*/.partial-*"))  # removed once the children were dead
    assert not (tmp_path / "run" / "b").exists() and not (tmp_path / "run" / "d").exists()


def test_sigkill_takes_the_children_along_and_a_rerun_equals_a_clean_run(tmp_path, clip, calls):
    proc, pids = _hang_both(tmp_path, clip)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
    assert all(_gone(pid) for pid in pids), "a child outlived its killed parent"
    assert not (tmp_path / "run" / "b").exists() and not (tmp_path / "run" / "d").exists()
    assert list((tmp_path / "run" / ".cache" / "b").glob(".partial-*")), "the partial output should remain"
    _, outcomes = _run(tmp_path / "run", clip, workers=2)
    assert {o.name: o.action for o in outcomes} == {"a": "cached", "b": "computed", "d": "computed", "e": "computed"}
    assert not list((tmp_path / "run" / ".cache").glob("*/.partial-*"))
    _run(tmp_path / "clean", clip, workers=1)
    for stage, name in (("b", "b.json"), ("d", "d.json"), ("e", "e.txt")):
        assert (tmp_path / "run" / stage / name).read_bytes() == (tmp_path / "clean" / stage / name).read_bytes()


def test_stage_workers_from_the_argument_the_environment_or_the_cores(monkeypatch):
    monkeypatch.delenv(WORKERS_ENV, raising=False)
    assert stage_workers() == len(os.sched_getaffinity(0))
    monkeypatch.setenv(WORKERS_ENV, "1")
    assert stage_workers() == 1 and stage_workers(3) == 3  # an explicit budget wins
    monkeypatch.setenv(WORKERS_ENV, "two")
    with pytest.raises(ConfigError, match="CLIMBTIME_STAGE_WORKERS='two'"):
        stage_workers()
    with pytest.raises(ConfigError, match="expected 1 or more"):
        stage_workers(0)


def test_the_demo_side_by_side_computes_the_same_data_as_in_turn(tmp_path, monkeypatch):
    """Every npz/csv/ply byte and every JSON value (times and dates aside) of the real demo."""
    from pipeline.batch._compare import run_data
    from pipeline.cli._pipeline_cmds import DEMO_DIR
    from pipeline.config import load_pipeline_config
    from pipeline.runner import run_clip_into

    monkeypatch.setenv("CLIMBTIME_QUIET", "1")
    cfg = load_pipeline_config(DEMO_DIR / "run.yaml", wall=DEMO_DIR / "wall.yaml", climber=DEMO_DIR / "climber.yaml")
    done = {}
    for workers in (2, 1):
        outcomes, _ = run_clip_into(tmp_path / f"w{workers}", cfg, DEMO_DIR / "clip.mp4", skip_unavailable=True,
                                    workers=workers)  # fmt: skip
        assert {o.action for o in outcomes} == {"computed"} and len(outcomes) >= 10
        done[workers] = run_data(tmp_path / f"w{workers}")
    assert done[2] == done[1]
    assert any(re.search(r"\.(npz|csv)$", name) for name in done[2])
    # the report, begun before the timing side by side: its exports, overlay and page too (the date aside)
    report = {w: tmp_path / f"w{w}" / "report" for w in (2, 1)}
    names = sorted(str(p.relative_to(report[1])) for p in report[1].rglob("*") if p.is_file())
    assert names == sorted(str(p.relative_to(report[2])) for p in report[2].rglob("*") if p.is_file())
    date = re.compile(rb"\d{4}-\d\d-\d\d \d\d:\d\d UTC")
    for name in (n for n in names if n != "manifest.json"):
        assert date.sub(b"", (report[2] / name).read_bytes()) == date.sub(b"", (report[1] / name).read_bytes()), name


@pytest.mark.parametrize(("free", "side_by_side"), [(2.0, True), (1.0, False), (None, True)])
def test_without_a_count_stages_go_side_by_side_only_on_free_cores(tmp_path, clip, calls, monkeypatch, free,
                                                                   side_by_side):  # fmt: skip
    from pipeline.runner._cores import FreeCores

    monkeypatch.delenv(WORKERS_ENV, raising=False)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1})
    monkeypatch.setattr(FreeCores, "free", lambda self: free)  # another program keeps one of 2 cores busy, or not
    folder = create_run_folder(tmp_path / "run", PipelineConfig(), {"clip": clip})
    run_stages(folder, stages=BRANCHED_STAGES)
    log = _log(calls)
    assert (log["b"]["pid"] != os.getpid()) is side_by_side and (log["d"]["pid"] != os.getpid()) is side_by_side


def test_free_cores_counts_what_other_processes_use(tmp_path):
    from pipeline.runner._cores import FreeCores

    cores = FreeCores()
    spinner = subprocess.Popen([sys.executable, "-c", "import time\nt = time.time()\nwhile time.time() - t < 3: pass"])
    try:
        time.sleep(1.5)
        free = cores.free()
    finally:
        spinner.kill()
        spinner.wait()
    assert free is not None and free <= cores.cores - 0.7, free  # the spinner held about one core


def test_a_childs_failure_comes_back_as_plain_json_and_is_raised_as_the_same_kind():
    """No pickle crosses the pipe: a ClimbTime error keeps its class, message and exit code, an
    OSError its errno (the CLI's file-system advice), anything else becomes a RuntimeError naming it."""
    import errno
    import json

    from pipeline.runner._child import _described, _rebuilt

    def round_trip(exc):
        return _rebuilt(json.loads(json.dumps(_described(exc))))

    again = round_trip(EstimationError("contacts: no climber found"))
    assert type(again) is EstimationError and str(again) == "contacts: no climber found"
    assert again.exit_code == EstimationError.exit_code
    disk = round_trip(OSError(errno.ENOSPC, "No space left on device", "/tmp/x"))
    assert isinstance(disk, OSError) and disk.errno == errno.ENOSPC and disk.filename == "/tmp/x"
    other = round_trip(ValueError("bad shape"))
    assert type(other) is RuntimeError and "ValueError: bad shape" in str(other)


_DECODING_CHILDREN = """
import sys
from pathlib import Path
from pipeline.cache import StageSpec
from pipeline.config import PipelineConfig
from pipeline.runner import create_run_folder, run_stages
from pipeline.video import iter_frames, probe_video

clip = Path({clip!r})
for _ in iter_frames(probe_video(clip)):  # this thread's PyAV reformatter, with FFmpeg's slice threads
    pass

def decode(name):
    def run(climber, *, inputs, out):
        n = sum(1 for _ in iter_frames(probe_video(inputs["clip"].path)))
        (out / f"{{name}}.txt").write_text(str(n))
    return run

stages = tuple(StageSpec(n, inputs=("source:clip",), sections=("climber",), version="1", run=decode(n)) for n in "bd")
folder = create_run_folder(Path({run!r}), PipelineConfig(), {{"clip": clip}})
run_stages(folder, stages=stages, workers=2)
print((folder.path / "b" / "b.txt").read_text(), (folder.path / "d" / "d.txt").read_text())
"""


def test_children_decode_video_after_this_process_has(tmp_path):
    """A fork copies no thread: a child converting frames with the reformatter its parent's thread
    had used (and FFmpeg's slice threads) waited for them forever; it makes its own."""
    from pipeline.cli._pipeline_cmds import DEMO_DIR

    code = _DECODING_CHILDREN.format(clip=str(DEMO_DIR / "clip.mp4"), run=str(tmp_path / "run"))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.split() == ["75", "75"]  # every frame of the demo, in each child
