"""Tasks on Dask distributed: a LocalCluster sized to the machine, or an existing scheduler.

Workers are processes with one thread each (the stages hold the GIL for much of their work), and
each task is given a thread budget (``thread_budgets``) so that the workers of one host share its
cores instead of each taking all of them. A worker that dies takes its task with it: the scheduler
runs the task again on another worker (up to ``distributed.scheduler.allowed-failures`` deaths);
a task that raises is retried ``retries`` times. A LocalCluster's workers are forks of one fork
server that imported the tasks' code once, beside the scheduler's start (``_forkserver``).
"""

from __future__ import annotations

import logging
import os
import uuid
from collections import Counter
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import dask

from pipeline.batch._forkserver import FORKSERVER_CONFIG, worker_environ, worker_fork_server
from pipeline.errors import EXIT_INTERNAL, InputError

__all__ = ["QUIET_MONITORING", "TaskOutcome", "machine_cores", "open_client", "run_tasks", "thread_budgets"]

_POOL_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS")


@dataclass(frozen=True)
class TaskOutcome:
    """What came back for one task: its value, or the error that ended it (with its exit code)."""

    index: int
    value: Any = None
    error: str = ""
    exit_code: int = 0


def machine_cores() -> int:
    """The cores this process may use (its CPU affinity, which a container or taskset narrows)."""
    return len(os.sched_getaffinity(0))


@contextmanager
def open_client(
    scheduler: str | None = None, *, workers: int | None = None, tasks: int | None = None, preload: Sequence[str] = ()
) -> Iterator:
    """A ``distributed.Client``: on the cluster at ``scheduler`` (``tcp://HOST:PORT``), else on a
    new LocalCluster of ``workers`` processes (default: one per core, no more than ``tasks``),
    one thread each, forked from a fork server that has imported ``preload`` (module names: the
    tasks' code) while the scheduler starts. The LocalCluster is closed on exit; an existing cluster
    is left running."""
    # distributed logs every worker start and stop at INFO on its own: as loud as the command asked
    logging.getLogger("distributed").setLevel(logging.getLogger().getEffectiveLevel())
    if scheduler is not None:
        from distributed import Client

        try:
            client = Client(scheduler, timeout="20s")
        except (OSError, TimeoutError) as exc:
            raise InputError(f"--scheduler {scheduler}: no Dask scheduler answers there ({exc}); start one with "
                             "`dask scheduler` (and `dask worker ADDRESS` on each machine), or leave "
                             "--scheduler out for a local cluster") from None  # fmt: skip
        with client:
            _wait_for_a_worker(client, scheduler)
            yield client
        return
    n = workers or min(machine_cores(), max(1, tasks or machine_cores()))
    threads = max(1, machine_cores() // n)
    # the fork server imports first, on another core, while this process imports distributed
    with worker_fork_server(preload, dict.fromkeys(_POOL_VARIABLES, str(threads))):
        from distributed import Client, LocalCluster

        # for the cluster's whole life: a worker that replaces a dead one is forked too
        settings = {**_worker_environ(threads), **QUIET_MONITORING, **FORKSERVER_CONFIG, **worker_environ()}
        with dask.config.set(settings):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                   silence_logs=logging.ERROR)  # fmt: skip
            with cluster, Client(cluster) as client:
                yield client


def _wait_for_a_worker(client, scheduler: str, timeout_s: float = 60.0) -> None:
    """Tasks on a scheduler without workers would wait forever: give workers a minute to join."""
    try:
        client.wait_for_workers(1, timeout=timeout_s)
    except TimeoutError:
        raise InputError(f"--scheduler {scheduler}: the scheduler has no workers ({timeout_s:.0f} s); start "
                         f"`dask worker {scheduler}` on each machine") from None  # fmt: skip


#: Dask's own monitoring, slowed down or off for the local cluster: by default every scheduler, nanny
#: and worker wakes every 20 ms (event-loop tick), samples its system every 0.5 s and its memory every
#: 0.1 s, and each worker samples its task's stack every 10 ms (the dashboard's profile, and there is
#: no dashboard here). Idle, that took 4 % of a core for 2 workers (0.26 CPU s in 6 s, against 0.05
#: so tuned); in a batch of the demo clip the sampling alone cost the clips 3-14 % more CPU time
#: (measured on a loaded machine), time the stages lose where every core runs a worker. Memory
#: limits still act within 1 s.
QUIET_MONITORING = {
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.worker.profile.enabled": False,
}


def _worker_environ(threads: int) -> dict[str, object]:
    """The environment of the LocalCluster's worker processes: BLAS/OpenMP pools of the thread
    budget, and glibc's own malloc tuning: Dask's default MALLOC_TRIM_THRESHOLD_=65536 (it returns
    freed memory to the system at once) also fixes the mmap threshold, and the stages' large numpy
    temporaries then cost 60 % more CPU time (the timing stage: 2.2 s against 1.4 s). Dask's nanny
    sets it in this process's environment before it starts a worker; a forked worker has the fork
    server's (given the same pools), so the malloc setting matters in that it keeps Dask's default
    out of this process and so out of a later fork server's."""
    environ = {"MALLOC_TRIM_THRESHOLD_": None, **dict.fromkeys(_POOL_VARIABLES, threads)}
    return {f"distributed.nanny.pre-spawn-environ.{name}": value for name, value in environ.items()}


def thread_budgets(client, threads: int | None = None) -> dict[str, int]:
    """Each worker's thread budget per task: its host's cores over the worker threads on that host
    (at least 1), or ``threads`` for every worker."""
    workers = client.scheduler_info(n_workers=-1)["workers"]
    if threads is not None:
        return {address: threads for address in workers}
    cores = client.run(machine_cores)
    on_host = Counter()
    for info in workers.values():
        on_host[info["host"]] += info["nthreads"]
    return {a: max(1, cores.get(a, 1) // max(1, on_host[info["host"]])) for a, info in workers.items()}


def run_tasks(
    client,
    function: Callable,
    items: Sequence[Any],
    *,
    retries: int,
    name: str,
    on_outcome: Callable[[TaskOutcome], None] | None = None,
    priorities: Sequence[float] | None = None,
    **kwargs: Any,
) -> list[TaskOutcome]:
    """``function(item, **kwargs)`` for every item on the cluster, in any order (``priorities``:
    higher first, else in the order given); the outcomes in the order of ``items``. A task that
    raised (after its retries) or was lost is an outcome with its error, never an exception here:
    the other tasks go on."""
    from distributed import as_completed

    token = uuid.uuid4().hex[:8]
    order = sorted(range(len(items)), key=lambda k: -priorities[k]) if priorities is not None else range(len(items))
    futures = {}
    for rank, k in enumerate(order):
        key = f"climbtime-{name}-{k}-{token}"
        futures[client.submit(function, items[k], **kwargs, key=key, retries=retries, pure=False,
                              priority=len(items) - rank)] = k  # fmt: skip
    outcomes: dict[int, TaskOutcome] = {}
    for future in as_completed(futures):
        outcome = _outcome(futures[future], future)
        outcomes[outcome.index] = outcome
        future.release()
        if on_outcome is not None:
            on_outcome(outcome)
    return [outcomes[k] for k in range(len(items))]


def _outcome(index: int, future) -> TaskOutcome:
    from distributed.scheduler import KilledWorker

    from pipeline.cli._errors import describe_failure

    if future.status == "finished":
        return TaskOutcome(index, value=future.result())
    if future.status == "cancelled":
        return TaskOutcome(index, error="cancelled: the scheduler dropped the task (it restarted or was shut down); "
                                        "run the batch again", exit_code=EXIT_INTERNAL)  # fmt: skip
    exc = future.exception()
    if isinstance(exc, KilledWorker):
        return TaskOutcome(index, error="every worker that ran it died (killed, or out of memory: give the workers "
                                        "more memory or run fewer per machine)", exit_code=EXIT_INTERNAL)  # fmt: skip
    message, code = describe_failure(exc)
    return TaskOutcome(index, error=message, exit_code=code)
