"""A real Dask cluster for the tests: ``dask scheduler`` and ``dask worker`` processes on 127.0.0.1."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

DASK = Path(sys.executable).parent / "dask"


@dataclass
class Cluster:
    address: str
    workers: dict[str, subprocess.Popen]  # worker address -> its process


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def dask_cluster(n_workers: int, tmp: Path) -> Iterator[Cluster]:
    """A scheduler and ``n_workers`` one-thread workers (no nanny: a killed worker stays dead; the
    stages' code preloaded), all stopped on exit."""
    from distributed import Client

    procs: list[subprocess.Popen] = []
    logs = tmp / "dask-logs"
    logs.mkdir(parents=True, exist_ok=True)

    def start(name: str, *args: str) -> subprocess.Popen:
        with open(logs / f"{name}.log", "w") as log:  # the process keeps its own copy of the file
            proc = subprocess.Popen([str(DASK), *args], stdout=log, stderr=subprocess.STDOUT,
                                    start_new_session=True, cwd=tmp)  # fmt: skip
        procs.append(proc)
        return proc

    try:
        port = free_port()
        address = f"tcp://127.0.0.1:{port}"
        start("scheduler", "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard")
        workers = {}
        for k in range(n_workers):
            worker_port = free_port()
            workers[f"tcp://127.0.0.1:{worker_port}"] = start(
                f"worker-{k}", "worker", address, "--nthreads", "1", "--no-nanny", "--host", "127.0.0.1",
                "--worker-port", str(worker_port), "--no-dashboard", "--local-directory", str(tmp / f"w{k}"),
                "--preload", "pipeline.batch.worker_preload",  # as the README's workers: the stages imported at start
            )  # fmt: skip
        deadline = time.monotonic() + 90
        while True:  # the scheduler must be up before a client can wait on its workers
            try:
                with Client(address, timeout="5s") as client:
                    client.wait_for_workers(n_workers, timeout=max(1.0, deadline - time.monotonic()))
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.5)
        yield Cluster(address, workers)
    finally:
        for proc in reversed(procs):
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGTERM)
        for proc in procs:
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
