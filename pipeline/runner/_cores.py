"""The cores other processes leave free, measured while a run goes on (Linux ``/proc/stat``).

Stages side by side only pay on cores nobody else is using: where another program keeps a core
busy (and the kernel shares the CPU fairly between sessions), two stages share what is left and
each runs at half speed, plus the cost of the fork. So an automatic run (no worker count given)
looks at how busy the machine was since it started before it forks.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["MIN_FREE_CORES", "FreeCores"]

#: Side by side only when at least this many cores were free of other work (of 2: one and a half).
MIN_FREE_CORES = 1.5
_MIN_WINDOW_S = 0.5  # a shorter window says too little


@dataclass(frozen=True)
class _Sample:
    wall: float
    busy: float  # CPU seconds of every process on the machine
    own: float  # CPU seconds of this process and its children that have ended


class FreeCores:
    """Measures, from its creation on, how many of this process's cores other processes used."""

    def __init__(self) -> None:
        self.cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
        self.start = _sample()

    def free(self) -> float | None:
        """Cores left free by other processes since the start (None: cannot tell, or too soon)."""
        now = _sample()
        if self.start is None or now is None or now.wall - self.start.wall < _MIN_WINDOW_S:
            return None
        others = max(0.0, (now.busy - self.start.busy) - (now.own - self.start.own)) / (now.wall - self.start.wall)
        return max(0.0, self.cores - others)

    def enough(self, workers: int) -> bool:
        """Whether ``workers`` stages side by side would find the cores free (True if unknown)."""
        free = self.free()
        return free is None or free >= min(MIN_FREE_CORES, workers - 0.5)


def _sample() -> _Sample | None:
    try:
        fields = [int(v) for v in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:8]]
    except (OSError, ValueError):
        return None
    times = os.times()
    idle = fields[3] + fields[4]  # idle and iowait
    return _Sample(time.perf_counter(), (sum(fields) - idle) / os.sysconf("SC_CLK_TCK"),
                   times.user + times.system + times.children_user + times.children_system)  # fmt: skip
