"""A stage that starts before its late input is computed (the report before the timing): it runs
here while that input's stage runs in a child, reads it when it is published, writes the same
bytes as a run in turn, and a failure of the late input fails the run and leaves nothing half done."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest
from fake_stages import BRANCH_SECONDS, FAIL_IN, LATE_CHAIN, LATE_CHAIN_AND_G, LATE_STAGES, LATE_UNREAD

from pipeline.config import PipelineConfig
from pipeline.errors import EstimationError
from pipeline.runner import create_run_folder, run_stages
from pipeline.runner._late import LateInputs, UpstreamFailed


def _run(run_dir: Path, clip: Path, stages, workers: int, **kwargs):
    folder = create_run_folder(run_dir, PipelineConfig(), {"clip": clip})
    return folder, run_stages(folder, stages=stages, workers=workers, **kwargs)[0]


def _log(calls: Path) -> dict[str, dict[str, float]]:
    found: dict[str, dict[str, float]] = {}
    for line in calls.read_text().splitlines():
        name, *fields = line.split()
        found.setdefault(name, {}).update({k: float(v) for k, v in (f.split("=") for f in fields)})
    return found


@pytest.mark.parametrize("stages", [LATE_STAGES, LATE_CHAIN], ids=["beside-a-branch", "after-a-lone-stage"])
def test_a_stage_starts_here_before_its_late_input_and_waits_for_it(tmp_path, clip, calls, stages):
    seen = []
    _, outcomes = _run(tmp_path / "run", clip, stages, workers=2, on_stage=lambda o: seen.append(o.name))
    log = _log(calls)
    assert log["e"]["pid"] == os.getpid() != log["b"]["pid"]  # e here, b in a child
    assert log["e"]["start"] < log["b"]["end"] <= log["e"]["got_b"]  # e began before b was done, then had it
    assert seen.index("b") < seen.index("e") and {o.action for o in outcomes} == {"computed"}
    e = next(o for o in outcomes if o.name == "e")
    assert e.wall_time_s < BRANCH_SECONDS / 2  # the wait for b is not e's own time


@pytest.mark.parametrize(("stages", "b_shows_progress"), [(LATE_STAGES, False), (LATE_CHAIN, True)],
                         ids=["beside-a-branch", "after-a-lone-stage"])  # fmt: skip
def test_one_progress_bar_the_lone_child_or_the_stage_here(tmp_path, clip, calls, monkeypatch, stages,
                                                           b_shows_progress):  # fmt: skip
    monkeypatch.delenv("CLIMBTIME_QUIET", raising=False)
    _run(tmp_path / "run", clip, stages, workers=2)
    log = _log(calls)
    assert log["b"]["quiet"] == (not b_shows_progress) and log["e"]["quiet"] == b_shows_progress
    assert "CLIMBTIME_QUIET" not in os.environ  # this process's setting is back as it was


def test_while_a_stage_waits_for_its_late_input_the_later_stages_code_is_imported(tmp_path, clip, calls):
    _run(tmp_path / "run", clip, LATE_CHAIN, workers=2)
    log = _log(calls)
    assert log["import_f"]["pid"] == os.getpid() and log["import_f"]["at"] < log["b"]["end"]


def test_what_is_done_while_the_lone_child_shows_its_progress_is_told_after_it(tmp_path, clip, calls):
    """Its progress bar would erase a line printed meanwhile (e2, which never reads b, ends first)."""
    told = {}
    _run(tmp_path / "run", clip, LATE_UNREAD, workers=2, on_stage=lambda o: told.setdefault(o.name, time.time()))
    log = _log(calls)
    assert log["e2"]["pid"] == os.getpid() and log["e2"]["end"] < log["b"]["end"]
    assert told["e2"] >= log["b"]["end"] and set(told) == {"a", "b", "e2"}


def test_no_early_start_that_would_hold_back_another_stage(tmp_path, clip, calls):
    """g needs only b: had e started here beside b, g would have waited for e once b was done."""
    _, outcomes = _run(tmp_path / "run", clip, LATE_CHAIN_AND_G, workers=2)
    log = _log(calls)
    assert log["e"]["start"] >= log["b"]["end"] and log["g"]["start"] >= log["b"]["end"]
    assert len({log["e"]["pid"], log["g"]["pid"]}) == 2  # e and g side by side after b
    assert {o.action for o in outcomes} == {"computed"} and len(outcomes) == 5


@pytest.mark.parametrize("stages", [LATE_STAGES, LATE_CHAIN], ids=["beside-a-branch", "after-a-lone-stage"])
def test_an_early_start_publishes_the_bytes_of_a_run_in_turn(tmp_path, clip, calls, stages):
    early, _ = _run(tmp_path / "early", clip, stages, workers=2)
    in_turn, _ = _run(tmp_path / "turn", clip, stages, workers=1)
    assert early.store.linked_key("e") == in_turn.store.linked_key("e")
    assert (early.path / "e" / "e.txt").read_bytes() == (in_turn.path / "e" / "e.txt").read_bytes()
    _, again = _run(tmp_path / "early", clip, stages, workers=2)
    assert {o.action for o in again} == {"cached"}


def test_a_failing_late_input_fails_the_run_and_the_waiting_stage_leaves_nothing(tmp_path, clip, calls, monkeypatch):
    monkeypatch.setenv(FAIL_IN, "b")
    seen = []
    with pytest.raises(EstimationError, match="stage b cannot estimate"):
        _run(tmp_path / "run", clip, LATE_STAGES, workers=2, on_stage=lambda o: seen.append(o.name))
    assert seen == ["a", "d"]  # d, beside b, was published; e waited for b and was dropped
    assert not (tmp_path / "run" / "b").exists() and not (tmp_path / "run" / "e").exists()
    assert not list((tmp_path / "run" / ".cache").glob("*/.partial-*"))
    monkeypatch.delenv(FAIL_IN)
    _, outcomes = _run(tmp_path / "run", clip, LATE_STAGES, workers=2)
    assert {o.name: o.action for o in outcomes} == {"a": "cached", "b": "computed", "d": "cached", "e": "computed"}


def test_a_stage_started_early_that_fails_lets_its_late_input_finish_and_be_published(tmp_path, clip, calls,
                                                                                     monkeypatch):  # fmt: skip
    """As a run in turn would have: the wall failing must not cost the pose computed beside it."""
    monkeypatch.setenv(FAIL_IN, "e")
    seen = []
    with pytest.raises(EstimationError, match="stage e cannot estimate"):
        _run(tmp_path / "run", clip, LATE_CHAIN, workers=2, on_stage=lambda o: seen.append(o.name))
    assert seen == ["a", "b"] and (tmp_path / "run" / "b" / "b.json").is_file()
    assert not (tmp_path / "run" / "e").exists() and not list((tmp_path / "run" / ".cache").glob("*/.partial-*"))


def test_late_inputs_wait_only_when_read_and_count_the_wait(tmp_path):
    from pipeline.cache import Artefact

    asked = []

    def wait(name: str) -> Artefact:
        asked.append(name)
        time.sleep(0.05)
        return Artefact(name, "k", tmp_path)

    inputs = LateInputs({"a": Artefact("a", "k", tmp_path)}, ("b",), wait)
    assert "b" in inputs and "c" not in inputs and sorted(inputs) == ["a", "b"] and len(inputs) == 2
    assert inputs["a"].stage == "a" and asked == [] and inputs.waited_s == 0.0  # nothing waited for yet
    assert inputs["b"].stage == "b" and inputs["b"].stage == "b" and asked == ["b"]  # waited for once
    assert inputs.waited_s >= 0.04
    with pytest.raises(KeyError):
        inputs["c"]

    def failing(name: str) -> Artefact:
        raise UpstreamFailed(name, EstimationError("no timing"))

    with pytest.raises(UpstreamFailed, match=r"'b'.*no timing") as caught:
        LateInputs({}, ("b",), failing)["b"]
    assert isinstance(caught.value.error, EstimationError)


def test_the_report_reads_the_timing_last():
    """The wall reads the pose last (it scans the video beside pose2d), the report the timing."""
    from pipeline.runner._late import late_inputs
    from pipeline.stages import STAGES

    declared = {s.name: late_inputs(s.run) for s in STAGES if late_inputs(s.run)}
    assert declared == {"wall": ("pose2d",), "report": ("timing",)}


def test_importing_ahead_stops_once_a_child_has_answered(tmp_path):
    """Between two stages' imports: the stage waiting for that child must not wait for the imports."""
    from pipeline.cache import ArtefactStore, StageSpec
    from pipeline.runner._parallel import ParallelRun
    from pipeline.runner._plan import StagePlan

    imported, answered = [], []

    def kernel(name: str):
        def run(report, *, inputs, out: Path) -> None:
            raise AssertionError("not run")

        def load() -> None:
            imported.append(name)
            answered.append(len(imported) >= 2)

        run.import_kernel = load  # type: ignore[attr-defined]
        return run

    plans = [StagePlan(spec=StageSpec(n, inputs=(), sections=("report",), version="1", run=kernel(n)), key=n,
                       input_keys={}, config={}, runnable=True) for n in "xyz"]  # fmt: skip

    class Child:  # answers once two stages' code is imported
        def poll(self) -> bool:
            return bool(answered) and answered[-1]

    run = ParallelRun(ArtefactStore(tmp_path), {}, {}, frozenset(), None, 2)
    run._import_kernels(plans, until=[Child()])
    assert imported == ["x", "y"]
    run._import_kernels(plans)
    assert imported == ["x", "y", "z"]  # the rest when it is needed, each once
