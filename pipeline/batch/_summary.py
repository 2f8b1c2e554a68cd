"""The batch summary: ``summary.csv`` (one row per clip) and ``index.html`` linking every report."""

from __future__ import annotations

import csv
import html
import math
import os
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

from pipeline.batch._task import ClipResult

__all__ = ["SUMMARY_COLUMNS", "write_summary"]

SUMMARY_COLUMNS = ("name", "status", "exit_code", "error", "wall_s", "cpu_s", "stages_computed", "stages_cached",
                   "clip", "wall", "climber", "config", "run", "report", "threads", "worker")  # fmt: skip


def write_summary(results: Sequence[ClipResult], out: Path) -> tuple[Path, Path]:
    """Write ``out/summary.csv`` and ``out/index.html``; return both paths."""
    out = Path(out)
    rows = [_row(r) for r in results]
    table = out / "summary.csv"
    with open(table, "w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=SUMMARY_COLUMNS)
        writer.writeheader()
        writer.writerows(rows)
    index = out / "index.html"
    index.write_text(_html(results, out), encoding="utf-8")
    return table, index


def _row(r: ClipResult) -> dict[str, object]:
    path = lambda p: "" if p is None else str(p)  # noqa: E731
    return {
        "name": r.job.name,
        "status": r.status,
        "exit_code": r.exit_code,
        "error": r.error,
        "wall_s": "" if math.isnan(r.wall_s) else f"{r.wall_s:.3f}",
        "cpu_s": "" if math.isnan(r.cpu_s) else f"{r.cpu_s:.3f}",
        "stages_computed": r.computed,
        "stages_cached": r.cached,
        "clip": path(r.job.clip),
        "wall": path(r.job.wall),
        "climber": path(r.job.climber),
        "config": path(r.job.config),
        "run": path(r.run),
        "report": path(r.report),
        "threads": r.threads,
        "worker": r.worker,
    }


def _html(results: Sequence[ClipResult], out: Path) -> str:
    failed = sum(r.status != "ok" for r in results)
    lines = []
    for r in results:
        esc = html.escape
        if r.report is not None:
            link = os.path.relpath(r.report, out)
            what = f'<a href="{esc(link)}">report</a>'
        else:
            what = f'<span class="error">exit {r.exit_code}: {esc(r.error)}</span>'
        wall = "" if math.isnan(r.wall_s) else f"{r.wall_s:.1f}"
        lines.append(f"<tr class=\"{esc(r.status)}\"><td>{esc(r.job.name)}</td><td>{esc(r.status)}</td>"
                     f"<td>{wall}</td><td>{r.computed} / {r.cached}</td><td>{what}</td>"
                     f"<td class=\"path\">{esc(str(r.job.clip))}</td></tr>")  # fmt: skip
    created = datetime.now(UTC).isoformat(timespec="seconds")
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>ClimbTime batch: {len(results)} clips</title>
<style>
body {{ font-family: sans-serif; margin: 2em; }} table {{ border-collapse: collapse; }}
td, th {{ border-bottom: 1px solid #ddd; padding: 0.3em 0.8em; text-align: left; vertical-align: top; }}
tr.failed td {{ background: #fdecea; }} .error {{ color: #a00; }} .path {{ color: #666; font-size: 0.85em; }}
</style></head><body>
<h1>ClimbTime batch</h1>
<p>{len(results)} clips, {len(results) - failed} done, {failed} failed ({created});
the table: <a href="summary.csv">summary.csv</a>.</p>
<table><thead><tr><th>clip</th><th>status</th><th>wall time (s)</th><th>stages computed / cached</th>
<th>report or error</th><th>source</th></tr></thead>
<tbody>
{chr(10).join(lines)}
</tbody></table>
</body></html>
"""
