"""A batch on 2 local Dask workers against the same batch on 1 (issue 21: ratio <= 0.6).

Usage: .venv/bin/python scripts/bench_batch.py [--clips 4] [--out runs/bench_batch]

The batch is ``--clips`` copies of the synthetic demo clip (``pipeline/demo``, rendered from
``fixtures/scenes/static_vertical``) with its wall, climber and run config, each into its own run
folder, so that nothing is shared between clips. First one single-process run (``run_clip``, as
``climbtime run``), then the batch on a LocalCluster of 1 worker and on one of 2 workers
(``open_client``: one thread per worker, each run's thread budget = cores / workers). ``wall_s_*``
is the batch from submission to its last result on a started cluster (the workers' first imports
included); ``with_start_s_*`` adds starting the cluster. ``reports_equal``: every run of both
batches has the single-process run's data (``pipeline.batch.run_data``: npz/csv hashes, JSON
numbers without wall times). Prints one JSON object, with the 1-minute load average before and
after: on a loaded machine the ratio says little, run it again when the machine is quiet.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "pipeline" / "demo"
TARGET_RATIO = 0.6


def _timed_batch(jobs, out: Path, workers: int) -> dict:
    from pipeline.batch import open_client, run_batch

    start = time.perf_counter()
    with open_client(workers=workers) as client:
        started = time.perf_counter()
        done = run_batch(jobs, out, scheduler=client.scheduler.address)
        finished = time.perf_counter()
    failed = [f"{r.job.name}: {r.error}" for r in done.failed]
    if failed:
        raise SystemExit(f"bench_batch: clips failed with {workers} worker(s): {failed}")
    return {"wall_s": finished - started, "with_start_s": finished - start,
            "clip_s": [round(r.wall_s, 2) for r in done.results], "cpu_s": [round(r.cpu_s, 2) for r in done.results],
            "runs": [r.run for r in done.results]}  # fmt: skip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--clips", type=int, default=4, help="clips in the batch (copies of the demo clip)")
    p.add_argument("--out", type=Path, default=Path("runs/bench_batch"), help="folder for the runs (emptied first)")
    args = p.parse_args()

    from pipeline.api import run_clip
    from pipeline.batch import ClipJob, machine_cores, run_data

    out = args.out.resolve()
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    inputs = {"wall": DEMO / "wall.yaml", "climber": DEMO / "climber.yaml", "config": DEMO / "run.yaml"}
    load_before = os.getloadavg()[0]
    reference = run_data(run_clip(DEMO / "clip.mp4", out / "single", **inputs).path)
    jobs = []
    for k in range(args.clips):
        clip = out / "clips" / f"clip{k}.mp4"
        clip.parent.mkdir(exist_ok=True)
        shutil.copy(DEMO / "clip.mp4", clip)
        jobs.append(ClipJob(f"clip{k}", clip, **inputs))
    one = _timed_batch(jobs, out / "workers_1", 1)
    two = _timed_batch(jobs, out / "workers_2", 2)
    equal = all(run_data(run) == reference for run in one["runs"] + two["runs"])
    ratio = two["wall_s"] / one["wall_s"]
    print(json.dumps({
        "wall_s_1": round(one["wall_s"], 2),
        "wall_s_2": round(two["wall_s"], 2),
        "ratio": round(ratio, 3),
        "target_ratio": TARGET_RATIO,
        "met": ratio <= TARGET_RATIO,
        "load_1min": round(load_before, 2),
        "load_1min_after": round(os.getloadavg()[0], 2),
        "reports_equal": equal,
        "with_start_s_1": round(one["with_start_s"], 2),
        "with_start_s_2": round(two["with_start_s"], 2),
        "clip_s_1": one["clip_s"],
        "clip_s_2": two["clip_s"],
        "cpu_s_1": one["cpu_s"],
        "cpu_s_2": two["cpu_s"],
        "clips": args.clips,
        "cores": machine_cores(),
    }))  # fmt: skip


if __name__ == "__main__":
    main()
