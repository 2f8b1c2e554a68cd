"""Assembling the report folder from the pieces the upstream stages produced."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pipeline.body import BodyModel
from pipeline.report._config import ReportConfig
from pipeline.report._exports import write_motion_exports
from pipeline.report._html import write_index
from pipeline.report._moves import MoveRow, ObservedSets, move_table, totals
from pipeline.report._overlay import ClipLayers, ReplayLayer, write_overlay
from pipeline.report._plots import plot_com_path, plot_forces_torques, plot_hold_map, plot_timing
from pipeline.video import VideoInfo

__all__ = ["Motion", "ReportData", "build_report"]


@dataclass(frozen=True)
class Motion:
    """A timed motion with its dynamics: ``t`` (N,) s, ``q`` (N, nq), ``forces`` (N, 4, 3) N (wall
    frame), ``torques`` (N, nv − 6) N·m, ``in_contact`` (N, 4) bool, ``com`` (N, 3) m."""

    t: np.ndarray
    q: np.ndarray
    forces: np.ndarray
    torques: np.ndarray
    in_contact: np.ndarray
    com: np.ndarray


@dataclass(frozen=True)
class ReportData:
    """Everything the report shows. ``optimal_key_times`` (K,) s and ``energy_*`` (K − 1,); ``climb``: the
    keyposes stage's ``climb.json`` (which video contact sets are the climb proper), copied to ``report.json``."""

    title: str
    observed: ObservedSets
    holds: dict[str, np.ndarray]
    optimal_key_times: np.ndarray
    energy_optimal: np.ndarray
    body: BodyModel
    optimal: Motion
    observed_motion: Motion | None = None
    energy_observed: np.ndarray | None = None
    video: VideoInfo | None = None
    clip_layers: ClipLayers | None = None
    replay: ReplayLayer | None = None
    wall_image: tuple[np.ndarray, tuple[float, float, float, float]] | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)
    climb: dict | None = None


def build_report(out: Path, data: ReportData, config: ReportConfig) -> list[MoveRow]:
    """Write ``index.html``, ``report.json``, ``moves.csv``, ``assets/`` and ``exports/`` into ``out``."""
    rows = move_table(
        data.observed,
        data.optimal_key_times,
        energy_optimal=data.energy_optimal,
        energy_observed=data.energy_observed,
        latency_threshold_s=config.latency_threshold_s,
        hesitation_threshold_s=config.hesitation_threshold_s,
    )
    assets = out / "assets"
    assets.mkdir(parents=True, exist_ok=True)
    figures = _figures(assets, data, rows, config.plot_dpi)
    video = _overlay(assets, data, config)
    summary = totals(rows)
    write_index(
        out,
        title=data.title,
        subtitle=_subtitle(data, summary),
        rows=rows,
        totals=summary,
        figures={k: f"assets/{p.name}" for k, p in figures.items()},
        video=None if video is None else f"assets/{video.name}",
        notes=data.notes,
    )
    _write_tables(out, rows, summary, data)
    _exports(out / "exports", data)
    return rows


def _figures(assets: Path, data: ReportData, rows: list[MoveRow], dpi: int) -> dict[str, Path]:
    figs = {"Optimal vs observed timing": plot_timing(rows, assets / "timing.png", dpi=dpi)}
    for label, motion in (("optimal", data.optimal), ("observed", data.observed_motion)):
        if motion is not None:
            figs[f"Forces and torques ({label})"] = plot_forces_torques(
                motion.t,
                motion.forces,
                motion.torques,
                motion.in_contact,
                assets / f"forces_{label}.png",
                title=f"{label} motion",
                dpi=dpi,
            )
    image, extent = data.wall_image if data.wall_image is not None else (None, None)
    figs["Hold map"] = plot_hold_map(
        data.holds, list(data.observed.holds), assets / "holds.png", dpi=dpi, wall_image=image, extent=extent
    )
    paths = {"optimal": data.optimal.com}
    if data.observed_motion is not None:
        paths["observed"] = data.observed_motion.com
    figs["Centre of mass"] = plot_com_path(paths, data.holds, assets / "com.png", dpi=dpi)
    return figs


def _overlay(assets: Path, data: ReportData, config: ReportConfig) -> Path | None:
    if not config.overlay_video or data.video is None or data.clip_layers is None:
        return None
    return write_overlay(
        assets / "overlay.mp4", data.video, data.clip_layers, data.replay, max_width=config.overlay_max_width
    )


def _subtitle(data: ReportData, summary: dict[str, float]) -> str:
    return (
        f"{len(data.observed.names)} contact sets, {len(data.observed.names) - 1} moves; "
        f"optimal {summary['optimal_s']:.2f} s, observed {summary['observed_s']:.2f} s"
    )


def _write_tables(out: Path, rows: list[MoveRow], summary: dict[str, float], data: ReportData) -> None:
    payload = {
        "title": data.title,
        "totals": summary,
        "moves": [r.to_json() for r in rows],
        "notes": list(data.notes),
        "climb": data.climb,
    }
    (out / "report.json").write_text(json.dumps(payload, indent=1, allow_nan=True) + "\n")
    with open(out / "moves.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0].to_json()))
        writer.writeheader()
        for r in rows:
            writer.writerow({**r.to_json(), "flags": ";".join(r.flags)})


def _exports(folder: Path, data: ReportData) -> None:
    write_motion_exports(folder, data.body, "optimal", data.optimal.t, data.optimal.q, data.optimal.forces)
    if data.observed_motion is not None:
        m = data.observed_motion
        write_motion_exports(folder, data.body, "observed", m.t, m.q, m.forces)
