"""The local cluster's fixed cost: from nothing to every worker able to run a clip's stages, and its close.

Usage: .venv/bin/python scripts/bench_batch_start.py [--workers 1 2] [--repeat 3] [--trees . /tmp/main-export]

Each measurement is a process of its own, run with a source tree's ``pipeline`` first on its path
(``PYTHONPATH=TREE``), the trees and worker counts in turn within each repeat: ``open_client`` (as
``climbtime batch``: with the batch's ``preload`` where the tree has one), then every stage's code
imported on every worker (nothing left to import where the fork server did it), then the close.
``ready_s``: from ``open_client`` to that point; ``cpu_s``: the CPU time of this process and all
under it meanwhile; ``close_s``: the close (the workers' and the fork server's exit). Prints one JSON
line per measurement, with the 1-minute load average.
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _import_kernels() -> int:
    import pipeline.batch._task  # noqa: F401
    from pipeline.stages import STAGES

    for spec in STAGES:
        spec.run.import_kernel()
    return os.getpid()


def _cpu_s() -> float:
    import psutil

    me = psutil.Process()
    total = sum(me.cpu_times()[:2])
    for process in me.children(recursive=True):
        try:
            total += sum(process.cpu_times()[:2])
        except psutil.NoSuchProcess:
            continue
    return total


def measure(workers: int) -> dict:
    """One measurement in this process, with whatever ``pipeline`` is first on the path."""
    import pipeline
    from pipeline.batch import open_client

    has_preload = "preload" in inspect.signature(open_client).parameters
    kwargs = {"preload": ("pipeline.batch.worker_preload",)} if has_preload else {}
    load, start, cpu = os.getloadavg()[0], time.perf_counter(), _cpu_s()
    with open_client(workers=workers, **kwargs) as client:
        up = time.perf_counter()
        client.run(_import_kernels)
        ready, cpu = time.perf_counter(), _cpu_s() - cpu
    closed = time.perf_counter()
    return {"tree": str(Path(pipeline.__file__).parents[1]), "workers": workers, "up_s": round(up - start, 3),
            "ready_s": round(ready - start, 3), "cpu_s": round(cpu, 3), "close_s": round(closed - ready, 3),
            "load_1min": round(load, 2)}  # fmt: skip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="local cluster sizes, in turn")
    p.add_argument("--repeat", type=int, default=3, help="rounds over the trees and worker counts")
    p.add_argument("--trees", nargs="*", type=Path, default=[ROOT], help="source trees, in turn")
    p.add_argument("--one", type=int, help=argparse.SUPPRESS)  # a single measurement, in this process
    args = p.parse_args()
    if args.one is not None:
        print(json.dumps(measure(args.one)))
        return
    for _ in range(args.repeat):
        for workers in args.workers:
            for tree in args.trees:
                env = {**os.environ, "PYTHONPATH": str(tree.resolve())}
                done = subprocess.run([sys.executable, __file__, "--one", str(workers)], capture_output=True,
                                      text=True, env=env, cwd=tree)  # fmt: skip
                if done.returncode != 0:
                    raise SystemExit(f"bench_batch_start: {tree}, {workers} worker(s): {done.stderr[-2000:]}")
                print(done.stdout.strip().splitlines()[-1], flush=True)


if __name__ == "__main__":
    main()
