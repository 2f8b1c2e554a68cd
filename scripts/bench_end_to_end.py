"""The whole chain from nothing, video to report, against the clip's own duration (issue 20).

Usage: .venv/bin/python scripts/bench_end_to_end.py [--clips gym_bouldering demo] [--repeats 1]
       [--modes auto parallel sequential] [--trees . /tmp/main-export]

Each clip runs as ``climbtime run`` (the demo as ``climbtime demo``) into a fresh temporary run
folder, start-up included. Prints one JSON object per clip and mode on its own line:
``{clip, mode, clip_s, wall_s, ratio, cpu_s, stages_s: {...}, stages_sum_s, load_1min, others_cores}``; ``ratio`` is
wall time over the clip's duration (the target is <= 1: the report is ready before the clip would
have finished playing). ``mode``: ``auto`` (``climbtime run`` as it is: independent stages side by
side while other processes leave the cores free), ``parallel`` (side by side whatever the load,
``CLIMBTIME_STAGE_WORKERS=2``) or ``sequential`` (``CLIMBTIME_STAGE_WORKERS=1``); with several,
each repeat runs them one after the other, so that they are compared under the same load. ``--trees``:
source trees to compare (``git archive main | tar -x -C DIR`` gives one), each run with this Python and
its packages, in turn within each repeat (A/B interleaved; ``tree`` names the one run, when not
this one). ``cpu_s``: the CPU time the run used (user + system, its children included). ``startup_and_io_s``
(wall time not spent in a stage) is given for sequential runs only: side by side, stage times
overlap. Real clips come from ``../shared/data/clips/`` (skipped when absent).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CLIPS = ROOT.parent / "shared" / "data" / "clips"
WALLS = {"moonboard_bluebird": ROOT / "fixtures" / "walls" / "moonboard_bluebird.yaml"}


def _command(clip: str, out: Path) -> tuple[list[str], Path] | None:
    if clip == "demo":
        return ["demo", "--out", str(out)], ROOT / "fixtures" / "demo" / "clip.mp4"
    path = CLIPS / f"{clip}.mp4"
    if not path.is_file():
        return None
    wall = ["--wall", str(WALLS[clip])] if clip in WALLS else []
    return ["run", str(path), "--out", str(out), *wall], path


MODES = {"auto": {}, "parallel": {"CLIMBTIME_STAGE_WORKERS": "2"}, "sequential": {"CLIMBTIME_STAGE_WORKERS": "1"}}


def bench(clip: str, mode: str = "auto", tree: Path = ROOT) -> dict | None:
    from pipeline.video import probe_video

    with tempfile.TemporaryDirectory() as tmp:
        made = _command(clip, Path(tmp) / "run")
        if made is None:
            return None
        argv, path = made
        env = {k: v for k, v in os.environ.items() if k != "CLIMBTIME_STAGE_WORKERS"} | MODES[mode]
        start = time.perf_counter()
        load, busy, own = os.getloadavg()[0], _busy_s(), _children_cpu_s()
        done = subprocess.run([sys.executable, "-m", "pipeline", *argv], capture_output=True, text=True, env=env,
                              cwd=tree)  # fmt: skip
        wall = time.perf_counter() - start
        cpu = _children_cpu_s() - own
        others = max(0.0, (_busy_s() - busy) - cpu) / wall
    if done.returncode != 0:
        raise SystemExit(f"{clip}: climbtime failed ({done.returncode}): {done.stderr[-2000:]}")
    stages = {m[1]: float(m[2]) for m in re.finditer(r"computed\s+(\w+)\s+\w+\s+\(([\d.]+) s\)", done.stderr)}
    clip_s = probe_video(path).duration_s
    found = {"clip": clip, "mode": mode, "clip_s": round(clip_s, 3), "wall_s": round(wall, 3),
             "ratio": round(wall / clip_s, 3), "cpu_s": round(cpu, 3), "stages_s": stages,
             "stages_sum_s": round(sum(stages.values()), 3)}  # fmt: skip
    if tree != ROOT:
        found = {"tree": str(tree), **found}
    if mode == "sequential":
        found["startup_and_io_s"] = round(wall - sum(stages.values()), 3)
    # what else the cores did meanwhile: the 1-minute load before and after, and the cores that other
    # processes kept busy during the run (on 2 cores, 1.0 leaves one core to the run)
    return found | {"load_1min_before": round(load, 2), "load_1min": round(os.getloadavg()[0], 2),
                    "others_cores": round(others, 2)}  # fmt: skip


def _busy_s() -> float:
    """CPU seconds all processes of the machine have used (every core), from ``/proc/stat``."""
    fields = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:]]
    idle = fields[3] + fields[4]  # idle and iowait
    return (sum(fields[:8]) - idle) / os.sysconf("SC_CLK_TCK")


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--clips", nargs="*", default=["gym_bouldering", "demo"])
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--modes", nargs="*", choices=sorted(MODES), default=["auto"])
    p.add_argument("--trees", nargs="*", type=Path, default=[ROOT], help="source trees to compare, in turn")
    args = p.parse_args()
    for clip in args.clips:
        for _ in range(args.repeats):
            for tree in args.trees:
                for mode in args.modes:
                    result = bench(clip, mode, tree.resolve())
                    print(json.dumps(result if result else {"clip": clip, "skipped": "clip not found"}), flush=True)


if __name__ == "__main__":
    main()
