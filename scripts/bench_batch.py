"""A batch on 2 local Dask workers against the same batch on 1 (issue 21: ratio <= 0.6).

Usage: .venv/bin/python scripts/bench_batch.py [--clips 4] [--repeat 1] [--out runs/bench_batch]

The batch is ``--clips`` distinct synthetic clips with the demo's wall, climber and run config,
each into its own run folder. The clips are the demo clip (``pipeline/demo``, rendered from
``fixtures/scenes/static_vertical``) re-muxed with a per-clip comment tag: distinct files, so
distinct cache keys (no clip can reuse another's artefacts, whatever cache is shared: the batches
here use none), and the same frames, so the same work and the same data. First one single-process
run (``run_clip``, as ``climbtime run``), then the batch on a LocalCluster of 1 worker and on one of
2 (``open_client``, as ``climbtime batch``: one thread per worker, each run's thread budget = cores /
workers), ``--repeat`` times, in the order 1, 2, 2, 1, 1, 2, ... so that a change of the machine's
load falls on both alike.

``wall_s`` is a batch from submission to its last result on a started cluster: the workers' imports
of the pipeline (in their first clip) are included, the cluster's start is not (``with_start_s``
adds it). ``cpu_s`` is the CPU time of every process of the batch meanwhile (this one, which holds
the scheduler, and the nannies and workers): on a saturated machine, ``cpu_s / cores`` is the least
wall time the batch can take. ``reports_equal``: every run of every batch has the single-process
run's data (``pipeline.batch.run_data``: npz/csv hashes, JSON numbers without wall times). Prints
one JSON object, with the 1-minute load average around every batch: on a loaded machine the ratio
says little (each batch gets the share of the cores the other programs leave it): take the final
number on a quiet machine.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "pipeline" / "demo"
TARGET_RATIO = 0.6


def distinct_clips(count: int, folder: Path) -> list[Path]:
    """``count`` copies of the demo clip that differ in their bytes (a comment tag), not their frames."""
    import av

    folder.mkdir(parents=True, exist_ok=True)
    clips = []
    for k in range(count):
        clips.append(folder / f"clip{k}.mp4")
        with av.open(str(DEMO / "clip.mp4")) as source, av.open(str(clips[-1]), "w", format="mp4") as target:
            target.metadata["comment"] = f"bench_batch clip {k}"
            video = source.streams.video[0]
            stream = target.add_stream_from_template(video)
            for packet in source.demux(video):
                if packet.dts is not None:  # the demuxer's final flush packet
                    packet.stream = stream
                    target.mux(packet)
    digests = {hashlib.sha256(c.read_bytes()).hexdigest() for c in clips}
    assert len(digests) == count, "the bench clips must be distinct files"
    return clips


def _cpu_s() -> float:
    """CPU seconds of this process and every process under it (the cluster's nannies and workers)."""
    import psutil

    me = psutil.Process()
    total = 0.0
    for process in [me, *me.children(recursive=True)]:
        try:
            times = process.cpu_times()
        except psutil.NoSuchProcess:
            continue
        total += times.user + times.system
    return total


def _timed_batch(jobs, out: Path, workers: int) -> dict:
    from pipeline.batch import open_client, run_batch

    load = os.getloadavg()[0]
    start = time.perf_counter()
    with open_client(workers=workers) as client:
        started, cpu = time.perf_counter(), _cpu_s()
        done = run_batch(jobs, out, scheduler=client.scheduler.address)
        finished, cpu = time.perf_counter(), _cpu_s() - cpu
    failed = [f"{r.job.name}: {r.error}" for r in done.failed]
    if failed:
        raise SystemExit(f"bench_batch: clips failed with {workers} worker(s): {failed}")
    results = done.results
    return {"workers": workers, "wall_s": round(finished - started, 3), "with_start_s": round(finished - start, 3),
            "cpu_s": round(cpu, 2), "load_1min": round(load, 2), "load_1min_after": round(os.getloadavg()[0], 2),
            "clip_s": [round(r.wall_s, 2) for r in results], "clip_cpu_s": [round(r.cpu_s, 2) for r in results],
            "runs": [str(r.run) for r in results]}  # fmt: skip


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--clips", type=int, default=4, help="clips in the batch (distinct files of the demo's frames)")
    p.add_argument("--repeat", type=int, default=1, help="pairs of batches (1 and 2 workers), interleaved")
    p.add_argument("--out", type=Path, default=Path("runs/bench_batch"), help="folder for the runs (emptied first)")
    args = p.parse_args()

    from pipeline.api import run_clip
    from pipeline.batch import ClipJob, machine_cores, run_data

    out = args.out.resolve()
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    inputs = {"wall": DEMO / "wall.yaml", "climber": DEMO / "climber.yaml", "config": DEMO / "run.yaml"}
    clips = distinct_clips(args.clips, out / "clips")
    reference = run_data(run_clip(clips[0], out / "single", **inputs).path)
    jobs = [ClipJob(clip.stem, clip, **inputs) for clip in clips]
    batches = []
    for k in range(2 * args.repeat):
        workers = (1, 2, 2, 1)[k % 4]
        batches.append(_timed_batch(jobs, out / f"batch{k}_workers_{workers}", workers))
    equal = all(run_data(Path(run)) == reference for b in batches for run in b.pop("runs"))
    ones = [b for b in batches if b["workers"] == 1]
    twos = [b for b in batches if b["workers"] == 2]
    ratios = [round(two["wall_s"] / one["wall_s"], 3) for one, two in zip(ones, twos, strict=True)]
    ratio = statistics.median(ratios)
    print(json.dumps({
        "ratio": ratio,
        "ratios": ratios,
        "target_ratio": TARGET_RATIO,
        "met": ratio <= TARGET_RATIO,
        "wall_s_1": statistics.median(b["wall_s"] for b in ones),
        "wall_s_2": statistics.median(b["wall_s"] for b in twos),
        "reports_equal": equal,
        "load_1min": batches[0]["load_1min"],
        "load_1min_after": batches[-1]["load_1min_after"],
        "clips": args.clips,
        "cores": machine_cores(),
        "batches": batches,
    }))  # fmt: skip


if __name__ == "__main__":
    main()
