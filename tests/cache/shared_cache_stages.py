"""Slow toy stages for the shared cache's tests: every call logged (stage and pid), so a test counts
the computations of two processes that need the same artefacts at once.

CHAIN: a (the clip) -> b -> c. DIAMOND: a -> (b, d) -> e, for the side-by-side runner.
``run_in_process`` is what a test's child process runs: it waits for a start signal (a file), so
two children start together, then runs the stages into its run folder with a shared cache.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from pathlib import Path

from pipeline.cache import StageSpec

CALLS_ENV = "CLIMBTIME_TEST_SHARED_CALLS"
STAGE_SECONDS = 0.3  # long enough that two processes started together need each artefact at once


def _stage(name: str):
    def run(section, *, inputs, out: Path) -> None:
        with open(os.environ[CALLS_ENV], "a") as log:
            log.write(f"{name} {os.getpid()}\n")
        upstream = "".join(
            hashlib.sha256(a.path.read_bytes() if a.path.is_file() else (a.path / "out.json").read_bytes()).hexdigest()
            for _, a in sorted(inputs.items())
        )
        time.sleep(STAGE_SECONDS)
        digest = hashlib.sha256(upstream.encode()).hexdigest()
        (out / "out.json").write_text(json.dumps({"stage": name, "from": digest}))
        (out / "sub").mkdir()
        (out / "sub" / "big.bin").write_bytes(hashlib.sha256(name.encode()).digest() * 4096)

    return run


CHAIN = (
    StageSpec("a", inputs=("source:clip",), sections=("video",), version="1", run=_stage("a")),
    StageSpec("b", inputs=("a",), sections=("climber",), version="1", run=_stage("b")),
    StageSpec("c", inputs=("b",), sections=("report",), version="1", run=_stage("c")),
)
DIAMOND = (
    StageSpec("a", inputs=("source:clip",), sections=("video",), version="1", run=_stage("a")),
    StageSpec("b", inputs=("a",), sections=("climber",), version="1", run=_stage("b")),
    StageSpec("d", inputs=("a",), sections=("climber",), version="1", run=_stage("d")),
    StageSpec("e", inputs=("b", "d"), sections=("report",), version="1", run=_stage("e")),
)


def run_in_process(run: str, clip: str, cache: str, graph: str, workers: int, go: str) -> None:
    from pipeline.cache import shared_cache
    from pipeline.config import PipelineConfig
    from pipeline.runner import create_run_folder, run_stages

    while not Path(go).exists():
        time.sleep(0.01)
    with shared_cache(Path(cache)) as shared:
        folder = create_run_folder(Path(run), PipelineConfig(), {"clip": Path(clip)}, shared)
        outcomes, _ = run_stages(folder, stages=CHAIN if graph == "chain" else DIAMOND, workers=workers)
    print(json.dumps({o.name: o.action for o in outcomes}))


if __name__ == "__main__":
    run_in_process(*sys.argv[1:5], int(sys.argv[5]), sys.argv[6])
