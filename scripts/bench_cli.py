"""How fast the command line answers: ``climbtime --help`` and a fully cached ``climbtime demo``.

Usage: .venv/bin/python scripts/bench_cli.py [--repeats 5] [--out runs/bench_cli]

Each command runs as its own process (start-up included), ``--repeats`` times; the demo is run
once first so that every stage is cached. Prints one JSON object: the median and every time (s)
per command, the targets of issue 19 (``--help`` <= 0.5 s, cached demo <= 1 s) and the 1-minute
load average.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

TARGETS_S = {"help": 0.5, "cached_demo": 1.0}


def _timed(args: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "pipeline", *args], check=True, capture_output=True)
    return time.perf_counter() - start


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--out", type=Path, default=Path("runs/bench_cli"))
    args = p.parse_args()
    _timed(["demo", "--out", str(args.out)])  # every stage computed once, then cached
    commands = {"help": ["--help"], "cached_demo": ["demo", "--out", str(args.out)]}
    result = {}
    for name, argv in commands.items():
        times = [_timed(argv) for _ in range(args.repeats)]
        median = statistics.median(times)
        result[name] = {"median_s": round(median, 3), "times_s": [round(t, 3) for t in times],
                        "target_s": TARGETS_S[name], "met": median <= TARGETS_S[name]}  # fmt: skip
    result["load_1min"] = round(os.getloadavg()[0], 2)
    print(json.dumps(result))


if __name__ == "__main__":
    main()
