"""``run_batch``: every clip of a batch in its own run folder, as tasks on Dask distributed."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from pipeline.batch._clips import ClipJob
from pipeline.batch._cluster import TaskOutcome, open_client, run_tasks, thread_budgets
from pipeline.batch._summary import write_summary
from pipeline.batch._task import ClipResult, run_clip_job

__all__ = ["WORKER_PRELOAD", "BatchResult", "run_batch"]

#: What a local cluster's workers import before the clips come (``pipeline.batch.worker_preload``).
WORKER_PRELOAD = ("pipeline.batch.worker_preload",)


@dataclass(frozen=True)
class BatchResult:
    """The clips' results (in the order given) and the summary files."""

    results: list[ClipResult]
    summary_csv: Path
    index_html: Path

    @property
    def failed(self) -> list[ClipResult]:
        return [r for r in self.results if r.status != "ok"]


def run_batch(
    jobs: Sequence[ClipJob],
    out: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    threads: int | None = None,
    retries: int = 2,
    on_result: Callable[[ClipResult], None] | None = None,
    cache: Path | None = None,
) -> BatchResult:
    """Run every clip into ``out/<name>/`` on a Dask cluster (``scheduler``, else a LocalCluster of
    ``workers`` processes), then write ``out/summary.csv`` and ``out/index.html``.

    Clips start longest first (by file size). A clip that fails is a result with its error and
    exit code; the others go on. ``threads``:
    each run's thread budget (default: the host's cores over its worker threads). ``retries``: how
    often a task that raised unexpectedly is run again (a worker that dies is replaced anyway).
    ``cache``: a shared cache folder (``pipeline.cache.SharedCache``; the same path on every
    machine), so that clips and settings seen before, by any worker, are not computed again.
    """
    from pipeline.runner import output_folder

    out = output_folder(Path(out)).resolve()
    cache = None if cache is None else Path(cache).resolve()

    def result_of(outcome: TaskOutcome) -> ClipResult:
        if outcome.value is not None:
            return outcome.value
        job = jobs[outcome.index]
        return ClipResult(job, out / job.name, "failed", outcome.exit_code, outcome.error)

    with open_client(scheduler, workers=workers, tasks=len(jobs), preload=WORKER_PRELOAD) as client:
        budgets = thread_budgets(client, threads)
        report = (lambda o: on_result(result_of(o))) if on_result is not None else None
        outcomes = run_tasks(client, run_clip_job, list(jobs), retries=retries, name="clip", on_outcome=report,
                             priorities=[_clip_size(job) for job in jobs], out=out, budgets=budgets,
                             cache=cache)  # fmt: skip
    results = [result_of(o) for o in outcomes]
    summary_csv, index_html = write_summary(results, out)
    return BatchResult(results, summary_csv, index_html)


def _clip_size(job: ClipJob) -> int:
    """A clip's file size: longest clips first, so that a long one does not run alone at the end."""
    try:
        return job.clip.stat().st_size
    except OSError:  # it fails at once on its worker, with its error
        return 0
