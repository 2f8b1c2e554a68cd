"""Assembling the report folder from the pieces the upstream stages produced."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
import plotly.graph_objects as go

from pipeline.body import BodyModel
from pipeline.report._beta import BETA_PLOT_ID, BetaView, beta_html, plot_beta_map, write_beta_files
from pipeline.report._cautions import Caution
from pipeline.report._config import ReportConfig
from pipeline.report._exports import write_motion_exports
from pipeline.report._header import ReportHeader
from pipeline.report._html import copy_plotly_js, write_index
from pipeline.report._moves import MoveRow, ObservedSets, move_table, totals
from pipeline.report._overlay import ClipLayers, ReplayLayer, write_overlay
from pipeline.report._plots import plot_com_path, plot_forces_torques, plot_hold_map, plot_timing
from pipeline.video import VideoInfo

__all__ = ["Motion", "ObservedPart", "ReportData", "build_report", "write_observed_part"]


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
    keyposes stage's ``climb.json`` (which video contact sets are the climb proper), copied to ``report.json``;
    ``hold_names``: hold id → name (``holds.csv``); ``cautions``: the warnings, ranked."""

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
    header: ReportHeader | None = None
    cautions: tuple[Caution, ...] = field(default_factory=tuple)
    climb: dict | None = None
    hold_names: dict[str, str] = field(default_factory=dict)
    beta: BetaView | None = None  # climbtime beta RUN: the section "Your beta and the cheapest found"


@dataclass(frozen=True)
class ObservedPart:
    """The figures of the report that do not depend on the optimal timing (their files are written)."""

    forces: go.Figure | None
    hold_map: go.Figure


WallImage = tuple[np.ndarray, tuple[float, float, float, float]]  # RGB image, extent (x0, x1, y0, y1) m


def write_observed_part(
    out: Path,
    body: BodyModel,
    seen: Motion | None,
    *,
    holds: dict[str, np.ndarray],
    route_holds: list,
    hold_names: dict[str, str],
    wall_image: WallImage | None,
) -> ObservedPart:
    """What of the report needs no optimal timing, from the ReportData fields of the same names
    (``route_holds``: ``observed.holds``; ``seen``: ``observed_motion``): the observed motion's
    exports, ``assets/`` (``plotly.min.js``, ``wall.jpg``) and the observed forces' and the hold
    map's figures. The report stage writes it while the timing is still being computed."""
    assets = out / "assets"
    assets.mkdir(parents=True, exist_ok=True)
    if seen is not None:
        write_motion_exports(out / "exports", body, "observed", seen.t, seen.q, seen.forces)
    copy_plotly_js(out)
    forces = None if seen is None else _forces_figure(body, seen, "observed")
    return ObservedPart(forces, _hold_map(assets, holds, route_holds, hold_names, wall_image))


def build_report(out: Path, data: ReportData, config: ReportConfig, observed: ObservedPart | None = None
                 ) -> list[MoveRow]:  # fmt: skip
    """Write ``index.html``, ``report.json``, ``moves.csv``, ``assets/`` and ``exports/`` into ``out``;
    ``observed``: what :func:`write_observed_part` already wrote for ``data`` (None: it is written here)."""
    if observed is None:
        observed = write_observed_part(out, data.body, data.observed_motion, holds=data.holds,
                                       route_holds=list(data.observed.holds), hold_names=data.hold_names,
                                       wall_image=data.wall_image)  # fmt: skip
    rows = move_table(
        data.observed,
        data.optimal_key_times,
        energy_optimal=data.energy_optimal,
        energy_observed=data.energy_observed,
        latency_threshold_s=config.latency_threshold_s,
        hesitation_threshold_s=config.hesitation_threshold_s,
        hold_names=data.hold_names,
    )
    video = _overlay(out / "assets", data, config)
    summary = totals(rows)
    _write_tables(out, rows, summary, data)
    write_motion_exports(out / "exports", data.body, "optimal", data.optimal.t, data.optimal.q, data.optimal.forces)
    files = [out / "report.json", out / "moves.csv", *([] if video is None else [video])]
    files += sorted(p for p in (out / "exports").rglob("*") if p.is_file())  # every export, whatever its kind
    files += [] if data.beta is None else write_beta_files(out, data.beta)
    write_index(
        out,
        title=data.title,
        subtitle=_subtitle(data, summary),
        header=data.header,
        cautions=data.cautions,
        rows=rows,
        totals=summary,
        figures=_figures(data, rows, observed),
        paired=("Hold map", "Centre of mass"),
        video=None if video is None else video.relative_to(out).as_posix(),
        files=files,
        sections=_beta_section(data),
        latency_s=config.latency_threshold_s,
        hesitation_s=config.hesitation_threshold_s,
    )
    return rows


def _figures(data: ReportData, rows: list[MoveRow], observed: ObservedPart) -> dict[str, go.Figure]:
    figs = {"Optimal vs observed timing": plot_timing(rows)}
    if observed.forces is not None:
        figs["Forces and torques (observed)"] = observed.forces
    figs["Forces and torques (optimal)"] = _forces_figure(data.body, data.optimal, "optimal")
    figs["Hold map"] = observed.hold_map
    paths, times = {"optimal": data.optimal.com}, {"optimal": data.optimal.t}
    if data.observed_motion is not None:
        paths["observed"], times["observed"] = data.observed_motion.com, data.observed_motion.t
    figs["Centre of mass"] = plot_com_path(paths, times, data.holds)
    return figs


def _forces_figure(body: BodyModel, motion: Motion, label: str) -> go.Figure:
    m = motion
    title = f"Contact forces and joint torques, {label} motion"
    return plot_forces_torques(m.t, m.forces, m.torques, m.in_contact, title=title, mass_kg=body.mass)


def _hold_map(assets: Path, holds: dict[str, np.ndarray], route_holds: list, names: dict[str, str],
              wall_image: WallImage | None) -> go.Figure:  # fmt: skip
    image, extent = None, None
    if wall_image is not None:
        rgb, extent = wall_image
        cv2.imwrite(str(assets / "wall.jpg"), cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 85])
        image = "assets/wall.jpg"
    return plot_hold_map(holds, route_holds, names=names, wall_image=image, extent=extent)


def _beta_section(data: ReportData) -> list[tuple[str, dict[str, go.Figure]]]:
    if data.beta is None:
        return []
    figure = plot_beta_map(data.holds, data.beta, data.hold_names)
    return [(beta_html(data.beta, data.hold_names), {BETA_PLOT_ID: figure})]


def _overlay(assets: Path, data: ReportData, config: ReportConfig) -> Path | None:
    if not config.overlay_video or data.video is None or data.clip_layers is None:
        return None
    return write_overlay(
        assets / "overlay.mp4", data.video, data.clip_layers, data.replay, max_width=config.overlay_max_width
    )


def _subtitle(data: ReportData, summary: dict[str, float]) -> str:
    n_seen = data.climb["n_sets"] if data.climb else len(data.observed.names)
    seen = f" of the {n_seen} seen in the video (see the warnings)" if n_seen != len(data.observed.names) else ""
    return (
        f"{len(data.observed.names)} contact sets{seen}, {len(data.observed.names) - 1} moves; "
        f"optimal {summary['optimal_s']:.2f} s, observed {summary['observed_s']:.2f} s"
    )


def _write_tables(out: Path, rows: list[MoveRow], summary: dict[str, float], data: ReportData) -> None:
    payload = {
        "title": data.title,
        "header": None if data.header is None else data.header.to_json(),
        "warnings": [c.to_json() for c in data.cautions],
        "totals": summary,
        "moves": [r.to_json() for r in rows],
        "notes": [c.text for c in data.cautions],
        "climb": data.climb,
    }
    (out / "report.json").write_text(json.dumps(payload, indent=1, allow_nan=True) + "\n")
    with open(out / "moves.csv", "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0].to_json()))
        writer.writeheader()
        for r in rows:
            writer.writerow({**r.to_json(), "flags": ";".join(r.flags)})
