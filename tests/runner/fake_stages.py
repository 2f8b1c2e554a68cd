"""A three-stage toy pipeline over real config sections, for testing the framework itself.

a: reads the clip, config ``video``  ->  b: config ``climber``  ->  c: config ``report``.
Setting CLIMBTIME_TEST_HANG_IN=b makes stage b write half its output and then hang, so a test
can SIGKILL it mid-stage.
"""

from __future__ import annotations

import hashlib
import json
import os
import time
from pathlib import Path

from pipeline.cache import StageSpec

CALLS_FILE = "CLIMBTIME_TEST_CALLS"


def _log_call(name: str) -> None:
    calls = os.environ.get(CALLS_FILE)
    if calls:
        with open(calls, "a") as handle:
            handle.write(name + "\n")


def _a(video, *, inputs, out: Path) -> None:
    _log_call("a")
    digest = hashlib.sha256(inputs["clip"].path.read_bytes()).hexdigest()
    (out / "a.json").write_text(json.dumps({"digest": digest, "rotate": video.apply_rotation}))


def _b(climber, *, inputs, out: Path) -> None:
    _log_call("b")
    upstream = json.loads(inputs["a"].file("a.json").read_text())
    payload = json.dumps({"from_a": upstream["digest"][:8], "mass": climber.mass_kg})
    if os.environ.get("CLIMBTIME_TEST_HANG_IN") == "b":
        (out / "b.json").write_text(payload[: len(payload) // 2])
        Path(os.environ["CLIMBTIME_TEST_STARTED"]).write_text("started")
        time.sleep(120)
    (out / "b.json").write_text(payload)


def _c(report, *, inputs, out: Path) -> None:
    _log_call("c")
    b = json.loads(inputs["b"].file("b.json").read_text())
    (out / "c.txt").write_text(f"mass={b['mass']} a={b['from_a']}\n")


FAKE_STAGES = (
    StageSpec("a", inputs=("source:clip",), sections=("video",), version="1", run=_a),
    StageSpec("b", inputs=("a",), sections=("climber",), version="1", run=_b),
    StageSpec("c", inputs=("b",), sections=("report",), version="1", run=_c),
)


# A diamond for the side-by-side runner: a -> (b, d) -> e. b and d log when they start and end
# and in which process; CLIMBTIME_TEST_FAIL_IN=d makes d fail at once (b still runs to its end);
# CLIMBTIME_TEST_HANG_IN=both makes b and d write half their output, say so and hang.
BRANCH_SECONDS = 0.4
FAIL_IN = "CLIMBTIME_TEST_FAIL_IN"


def _branch(name: str, seconds: float = BRANCH_SECONDS):
    def run(climber, *, inputs, out: Path) -> None:
        start = time.time()
        _log_call(f"{name} start={start:.6f} pid={os.getpid()} quiet={int(bool(os.environ.get('CLIMBTIME_QUIET')))}")
        if os.environ.get(FAIL_IN) == name:
            from pipeline.errors import EstimationError

            raise EstimationError(f"stage {name} cannot estimate this clip (a test)")
        upstream = json.loads(inputs["a"].file("a.json").read_text())
        payload = json.dumps({"branch": name, "from_a": upstream["digest"][:8], "mass": climber.mass_kg})
        if os.environ.get("CLIMBTIME_TEST_HANG_IN") == "both":
            (out / f"{name}.json").write_text(payload[: len(payload) // 2])
            Path(os.environ["CLIMBTIME_TEST_STARTED"], f"{name}-{os.getpid()}").write_text("started")
            time.sleep(120)
        time.sleep(seconds)
        (out / f"{name}.json").write_text(payload)
        _log_call(f"{name} end={time.time():.6f} pid={os.getpid()}")

    return run


def _e(report, *, inputs, out: Path) -> None:
    _log_call(f"e pid={os.getpid()}")
    parts = [json.loads(inputs[n].file(f"{n}.json").read_text())["branch"] for n in ("b", "d")]
    (out / "e.txt").write_text("+".join(parts) + "\n")


def _a_logged(video, *, inputs, out: Path) -> None:
    _a(video, inputs=inputs, out=out)
    _log_call(f"a pid={os.getpid()}")


BRANCHED_STAGES = (
    StageSpec("a", inputs=("source:clip",), sections=("video",), version="1", run=_a_logged),
    StageSpec("b", inputs=("a",), sections=("climber",), version="1", run=_branch("b")),
    StageSpec("d", inputs=("a",), sections=("climber",), version="1", run=_branch("d")),
    StageSpec("e", inputs=("b", "d"), sections=("report",), version="1", run=_e),
)


# A stage with a late input, for the runner's early start: e reads d at once and b (late) last, and
# logs when it started, when it had b and in which process. a -> (b, d quick) -> e side by side; and
# the chain a -> b -> e (e also reads a), where b, the only stage ready, goes to a child so e can start.
def _e_late(report, *, inputs, out: Path) -> None:
    start = time.time()
    if os.environ.get(FAIL_IN) == "e":
        from pipeline.errors import EstimationError

        raise EstimationError("stage e cannot estimate this clip (a test)")
    early = [json.loads(inputs[n].file(f"{n}.json").read_text())["branch"] for n in ("d",) if n in inputs]
    late = json.loads(inputs["b"].file("b.json").read_text())["branch"]
    quiet = int(bool(os.environ.get("CLIMBTIME_QUIET")))
    _log_call(f"e start={start:.6f} got_b={time.time():.6f} pid={os.getpid()} quiet={quiet}")
    (out / "e.txt").write_text("+".join([late, *early]) + "\n")


_e_late.late_inputs = ("b",)  # type: ignore[attr-defined]


def _f(report, *, inputs, out: Path) -> None:
    (out / "f.txt").write_text(inputs["e"].file("e.txt").read_text())


# f's code "imported" ahead, as the real stages' is (pipeline.stages): it logs when and where
_f.import_kernel = lambda: _log_call(f"import_f at={time.time():.6f} pid={os.getpid()}")  # type: ignore[attr-defined]


def _g(report, *, inputs, out: Path) -> None:
    _log_call(f"g start={time.time():.6f} pid={os.getpid()}")
    (out / "g.txt").write_text(inputs["b"].file("b.json").read_text())


LATE_STAGES = (
    StageSpec("a", inputs=("source:clip",), sections=("video",), version="1", run=_a_logged),
    StageSpec("b", inputs=("a",), sections=("climber",), version="1", run=_branch("b")),
    StageSpec("d", inputs=("a",), sections=("climber",), version="1", run=_branch("d", seconds=0.0)),
    StageSpec("e", inputs=("b", "d"), sections=("report",), version="1", run=_e_late),
)
LATE_CHAIN = (
    StageSpec("a", inputs=("source:clip",), sections=("video",), version="1", run=_a_logged),
    StageSpec("b", inputs=("a",), sections=("climber",), version="1", run=_branch("b")),
    StageSpec("e", inputs=("a", "b"), sections=("report",), version="1", run=_e_late),
    StageSpec("f", inputs=("b", "e"), sections=("report",), version="1", run=_f),  # after e: e holds it back not
)


# e2 needs b only in some cases (a wall with references reads no pose): here it never reads it.
def _e_not_reading_b(report, *, inputs, out: Path) -> None:
    (out / "e2.txt").write_text(inputs["a"].file("a.json").read_text())
    _log_call(f"e2 end={time.time():.6f} pid={os.getpid()}")


_e_not_reading_b.late_inputs = ("b",)  # type: ignore[attr-defined]
LATE_UNREAD = (*LATE_CHAIN[:2], StageSpec("e2", inputs=("a", "b"), sections=("report",), version="1",
                                          run=_e_not_reading_b))  # fmt: skip
# g needs only b: e, started early here, would hold g back once b is done, so e must wait for b.
LATE_CHAIN_AND_G = (*LATE_CHAIN, StageSpec("g", inputs=("b",), sections=("report",), version="1", run=_g))
