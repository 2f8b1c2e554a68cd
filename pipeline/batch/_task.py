"""One clip on one worker: ``run_clip_into`` its run folder within the worker's thread budget."""

from __future__ import annotations

import math
import shutil
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from pipeline.batch._clips import ClipJob
from pipeline.errors import ClimbTimeError

__all__ = ["ClipResult", "run_clip_job", "thread_budget", "worker_address"]

#: pose2d.threads' upper bound (``Pose2dConfig``).
_MAX_POSE_THREADS = 64


@dataclass(frozen=True)
class ClipResult:
    """One clip's line of the batch summary."""

    job: ClipJob
    run: Path
    status: str  # "ok" or "failed"
    exit_code: int = 0
    error: str = ""
    wall_s: float = math.nan
    cpu_s: float = math.nan  # CPU time of the worker process meanwhile: far below wall_s on busy cores
    computed: int = 0
    cached: int = 0
    threads: int = 0
    worker: str = ""

    @property
    def report(self) -> Path | None:
        """``RUN/report/index.html`` of a clip that ran."""
        return self.run / "report" / "index.html" if self.status == "ok" else None


@contextmanager
def thread_budget(threads: int) -> Iterator[None]:
    """At most ``threads`` threads in BLAS/OpenMP pools, OpenCV and FFmpeg's decoders while the block runs."""
    import cv2
    from threadpoolctl import threadpool_limits

    from pipeline.video import codec_threads

    previous = cv2.getNumThreads()
    cv2.setNumThreads(threads)
    try:
        with threadpool_limits(threads), codec_threads(threads):
            yield
    finally:
        cv2.setNumThreads(previous)


def run_clip_job(job: ClipJob, out: Path, budgets: Mapping[str, int], cache: Path | None = None) -> ClipResult:
    """Every stage on ``job.clip`` into ``out/job.name`` (cached stages reused, from ``cache`` too,
    a shared cache folder; the run folder locked while it is written). A deliberate failure (bad
    input, no estimate) is a failed result: it would fail again. Anything else raises, so that Dask retries it."""
    from pipeline.config import load_pipeline_config
    from pipeline.runner import run_clip_into

    worker = worker_address()
    threads = min(budgets.get(worker, 1), _MAX_POSE_THREADS)
    run = Path(out) / job.name
    new = not run.exists()
    start, cpu = time.perf_counter(), time.process_time()
    try:
        config = load_pipeline_config(job.config, wall=job.wall, climber=job.climber)
        # pose2d.threads is a resource setting: not in the cache key, the same landmarks
        config = config.model_copy(update={"pose2d": config.pose2d.model_copy(update={"threads": threads})})
        with thread_budget(threads):  # a one-thread worker runs the stages in turn, in its own process
            outcomes, _ = run_clip_into(run, config, job.clip, workers=threads, cache=cache)
    except ClimbTimeError as exc:
        if new and not any(run.glob(".cache/*/*/manifest.json")):  # as climbtime run: a failed start leaves nothing
            shutil.rmtree(run, ignore_errors=True)
        return ClipResult(job, run, "failed", exc.exit_code, str(exc), time.perf_counter() - start, threads=threads,
                          worker=worker)  # fmt: skip
    computed = sum(o.action == "computed" for o in outcomes)
    return ClipResult(job, run, "ok", wall_s=time.perf_counter() - start, cpu_s=time.process_time() - cpu,
                      computed=computed, cached=len(outcomes) - computed, threads=threads, worker=worker)  # fmt: skip


def worker_address() -> str:
    from distributed import get_worker

    try:
        return get_worker().address
    except ValueError:  # not on a worker (called directly)
        return ""
