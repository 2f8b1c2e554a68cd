"""A batch on 2 local Dask workers against the same batch on 1 (issue 21: ratio <= 0.6).

Usage: .venv/bin/python scripts/bench_batch.py [--clips 4] [--repeat 1] [--out runs/bench_batch]
       [--scene pan_tall] [--command [--trees . /tmp/main-export]]

The batch is ``--clips`` distinct synthetic clips with the demo's wall, climber and run config,
each into its own run folder. The clips are the demo clip (``pipeline/demo``, rendered from
``fixtures/scenes/static_vertical``, 75 frames, 3 s) re-muxed with a per-clip comment tag: distinct
files, so distinct cache keys (no clip can reuse another's artefacts, whatever cache is shared: the
batches here use none), and the same frames, so the same work and the same data. ``--scene NAME``:
the clip of ``fixtures/scenes/NAME`` instead (``pan_tall``: 342 frames, 13.7 s, a panning camera),
with the wall and climber of its truth (``bench_body_fit.clip_config``), the demo's run
config. The cluster's start is a fixed cost of the batch, the same for 1 and 2 workers, so the
ratio with it counted falls as the clips get longer: ``(start + n c2 / 2) / (start + n c1)`` for
n clips of c1 seconds alone on 1 worker and c2 on each of 2. First one single-process
run (``run_clip``, as ``climbtime run``), then the batch on a LocalCluster of 1 worker and on one of
2 (``open_client``, as ``climbtime batch``: one thread per worker, each run's thread budget = cores /
workers), ``--repeat`` times, in the order 1, 2, 2, 1, 1, 2, ... so that a change of the machine's
load falls on both alike.

``wall_s`` is a batch from submission to its last result on a started cluster; the cluster's start
is not in it (``with_start_s`` adds it, ``ratio_with_start`` compares those). The local cluster's
workers are forked from a fork server that imports the pipeline's stages while the scheduler starts
(``pipeline.batch._forkserver``): those imports are in ``with_start_s``, not in ``wall_s`` (before,
each worker imported them in its first clip, inside ``wall_s``). ``first_clip_s``: from the
cluster's start to the first clip's start (its run folder's lock file, made as it starts).
``cpu_s`` is the CPU time of every process of the batch meanwhile (this one, which holds the
scheduler and the nannies, and the fork server and the workers; ``start_cpu_s`` that of the
cluster's start): on a saturated machine, ``cpu_s / cores`` is the least wall time the batch can
take. ``reports_equal``: every run of every batch has the single-process run's data
(``pipeline.batch.run_data``: npz/csv hashes, JSON numbers without wall times).

``--command``: each batch is a ``climbtime batch`` command instead (``python -m pipeline batch ...
--workers N``, a process of its own), ``wall_s`` its whole life (Python's start, the imports, the
cluster's start, the clips, the exit) and ``cpu_s`` that of all its processes; ``--trees A B`` runs
it from each source tree in turn (``git archive REV | tar -x -C DIR`` gives one), A/B interleaved
within each batch of the order above, each with this Python and its packages.

Prints one JSON object, with the 1-minute load average around every batch: on a loaded machine the
ratio says little (each batch gets the share of the cores the other programs leave it): take the
final number on a quiet machine.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "pipeline" / "demo"
DEMO_INPUTS = {"wall": DEMO / "wall.yaml", "climber": DEMO / "climber.yaml", "config": DEMO / "run.yaml"}
TARGET_RATIO = 0.6


def distinct_clips(count: int, folder: Path, source: Path = DEMO / "clip.mp4") -> list[Path]:
    """``count`` copies of ``source`` that differ in their bytes (a comment tag), not their frames."""
    import av

    folder.mkdir(parents=True, exist_ok=True)
    clips = []
    for k in range(count):
        clips.append(folder / f"clip{k}.mp4")
        with av.open(str(source)) as original, av.open(str(clips[-1]), "w", format="mp4") as target:
            target.metadata["comment"] = f"bench_batch clip {k}"
            video = original.streams.video[0]
            stream = target.add_stream_from_template(video)
            for packet in original.demux(video):
                if packet.dts is not None:  # the demuxer's final flush packet
                    packet.stream = stream
                    target.mux(packet)
    digests = {hashlib.sha256(c.read_bytes()).hexdigest() for c in clips}
    assert len(digests) == count, "the bench clips must be distinct files"
    return clips


def scene_inputs(name: str, folder: Path) -> tuple[Path, dict[str, Path]]:
    """A synthetic scene's clip, and its wall.yaml and climber.yaml (``bench_body_fit.clip_config``:
    from its truth) with the demo's run config."""
    import yaml

    sys.path.insert(0, str(ROOT / "scripts"))
    from bench_body_fit import clip_config

    if not (ROOT / "fixtures" / "scenes" / name / "truth.json").is_file():
        raise SystemExit(f"bench_batch: --scene {name}: no such rendered scene (scripts/render_fixtures.py)")
    config, clip, _ = clip_config(name)
    folder.mkdir(parents=True, exist_ok=True)
    wall = config.wall.model_dump(mode="json", exclude_defaults=True)
    (folder / "wall.yaml").write_text(yaml.safe_dump(wall, sort_keys=False))
    (folder / "climber.yaml").write_text(yaml.safe_dump(config.climber.model_dump(mode="json", exclude_none=True)))
    return clip, {**DEMO_INPUTS, "wall": folder / "wall.yaml", "climber": folder / "climber.yaml"}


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


def _first_clip_s(runs: list[Path], start_epoch: float) -> float:
    """Seconds from ``start_epoch`` to the first clip's start: its run folder's lock, made as it starts."""
    return round(min((run / ".lock").stat().st_mtime for run in runs) - start_epoch, 3)


def _timed_batch(jobs, out: Path, workers: int) -> dict:
    from pipeline.batch import WORKER_PRELOAD, open_client, run_batch

    load = os.getloadavg()[0]
    start, start_epoch, cpu = time.perf_counter(), time.time(), _cpu_s()
    with open_client(workers=workers, preload=WORKER_PRELOAD) as client:
        started, cpu_started = time.perf_counter(), _cpu_s()
        done = run_batch(jobs, out, scheduler=client.scheduler.address)
        finished, cpu_finished = time.perf_counter(), _cpu_s()
    failed = [f"{r.job.name}: {r.error}" for r in done.failed]
    if failed:
        raise SystemExit(f"bench_batch: clips failed with {workers} worker(s): {failed}")
    results = done.results
    runs = [r.run for r in results]
    return {"workers": workers, "wall_s": round(finished - started, 3), "with_start_s": round(finished - start, 3),
            "first_clip_s": _first_clip_s(runs, start_epoch), "cpu_s": round(cpu_finished - cpu_started, 2),
            "start_cpu_s": round(cpu_started - cpu, 2), "load_1min": round(load, 2),
            "load_1min_after": round(os.getloadavg()[0], 2), "clip_s": [round(r.wall_s, 2) for r in results],
            "clip_cpu_s": [round(r.cpu_s, 2) for r in results], "runs": [str(run) for run in runs]}  # fmt: skip


def _children_cpu_s() -> float:
    import resource

    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _timed_command(jobs, out: Path, workers: int, tree: Path) -> dict:
    """The batch as a ``climbtime batch`` command run from ``tree``: its whole life is timed."""
    import csv

    first = jobs[0]
    argv = [sys.executable, "-m", "pipeline", "batch", *(str(job.clip) for job in jobs), "--wall", str(first.wall),
            "--climber", str(first.climber), "--config", str(first.config), "--out", str(out),
            "--workers", str(workers)]  # fmt: skip
    load = os.getloadavg()[0]
    start, start_epoch, cpu = time.perf_counter(), time.time(), _children_cpu_s()
    done = subprocess.run(argv, capture_output=True, text=True, cwd=tree)
    finished, cpu = time.perf_counter(), _children_cpu_s() - cpu
    if done.returncode != 0:
        raise SystemExit(f"bench_batch: climbtime batch failed ({done.returncode}) with {workers} worker(s) "
                         f"in {tree}: {done.stderr[-2000:]}")  # fmt: skip
    with open(out / "summary.csv", newline="") as handle:
        rows = list(csv.DictReader(handle))
    runs = [Path(row["run"]) for row in rows]
    return {"workers": workers, "tree": str(tree), "wall_s": round(finished - start, 3),
            "first_clip_s": _first_clip_s(runs, start_epoch), "cpu_s": round(cpu, 2), "load_1min": round(load, 2),
            "load_1min_after": round(os.getloadavg()[0], 2), "clip_s": [float(row["wall_s"]) for row in rows],
            "clip_cpu_s": [float(row["cpu_s"]) for row in rows], "runs": [str(run) for run in runs]}  # fmt: skip


def _ratios(batches: list[dict], field: str) -> list[float]:
    ones = [b for b in batches if b["workers"] == 1]
    twos = [b for b in batches if b["workers"] == 2]
    return [round(two[field] / one[field], 3) for one, two in zip(ones, twos, strict=True)]


def _summary(batches: list[dict]) -> dict:
    """The ratio of 2 workers to 1 (median over the pairs) and the median times of each."""
    ratios = _ratios(batches, "wall_s")
    found = {"ratio": statistics.median(ratios), "ratios": ratios}
    if "with_start_s" in batches[0]:
        with_start = _ratios(batches, "with_start_s")
        found |= {"ratio_with_start": statistics.median(with_start), "ratios_with_start": with_start}
    for workers in (1, 2):
        mine = [b for b in batches if b["workers"] == workers]
        for field in ("wall_s", "with_start_s", "first_clip_s", "cpu_s"):
            if field in mine[0]:
                found[f"{field}_{workers}"] = statistics.median(b[field] for b in mine)
    return found


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--clips", type=int, default=4, help="clips in the batch (distinct files of the demo's frames)")
    p.add_argument("--repeat", type=int, default=1, help="pairs of batches (1 and 2 workers), interleaved")
    p.add_argument("--out", type=Path, default=Path("runs/bench_batch"), help="folder for the runs (emptied first)")
    p.add_argument("--scene", help="a fixtures/scenes scene's clip, wall and climber instead of the demo's")
    p.add_argument("--command", action="store_true", help="each batch as a `climbtime batch` command, all timed")
    p.add_argument("--trees", nargs="*", type=Path, default=[ROOT], help="with --command: source trees, in turn")
    args = p.parse_args()
    if len(args.trees) > 1 and not args.command:
        p.error("--trees needs --command (a batch in this process runs this tree's code)")

    from pipeline.api import run_clip
    from pipeline.batch import ClipJob, machine_cores, run_data

    out = args.out.resolve()
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    source, inputs = scene_inputs(args.scene, out / "inputs") if args.scene else (DEMO / "clip.mp4", DEMO_INPUTS)
    clips = distinct_clips(args.clips, out / "clips", source)
    reference = run_data(run_clip(clips[0], out / "single", **inputs).path)
    jobs = [ClipJob(clip.stem, clip, **inputs) for clip in clips]
    trees = [tree.resolve() for tree in args.trees]
    batches = []
    for k in range(2 * args.repeat):
        workers = (1, 2, 2, 1)[k % 4]
        for t, tree in enumerate(trees if k % 2 == 0 else trees[::-1]):
            folder = out / f"batch{k}_{t}_workers_{workers}"
            batches.append(_timed_command(jobs, folder, workers, tree) if args.command
                           else _timed_batch(jobs, folder, workers))  # fmt: skip
    equal = all(run_data(Path(run)) == reference for b in batches for run in b.pop("runs"))
    per_tree = {str(tree): _summary([b for b in batches if b.get("tree", str(ROOT)) == str(tree)]) for tree in trees}
    found = per_tree[str(trees[0])]
    print(json.dumps({
        **found,
        "target_ratio": TARGET_RATIO,
        # the batch as a user waits for it: the cluster's start counted (a command's whole life with --command)
        "met": found.get("ratio_with_start", found["ratio"]) <= TARGET_RATIO,
        "scene": args.scene or "demo",
        "reports_equal": equal,
        "mode": "command" if args.command else "in-process",
        **({"trees": per_tree} if len(trees) > 1 else {}),
        "load_1min": batches[0]["load_1min"],
        "load_1min_after": batches[-1]["load_1min_after"],
        "clips": args.clips,
        "cores": machine_cores(),
        "batches": batches,
    }))  # fmt: skip


if __name__ == "__main__":
    main()
