"""The report's figures as interactive plotly figures (hover for values, drag to zoom, double-click
to reset): timing along the route, forces and torques over time with contact phases, the hold map
with the sequence, the centre-of-mass path.

Each function returns a ``plotly.graph_objects.Figure``; :mod:`pipeline.report._page` draws them
with the plotly.js shipped next to the page (``assets/plotly.min.js``), so nothing is fetched when
the page is viewed.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from pipeline.report._cautions import FORCE_LIMIT_BW
from pipeline.report._moves import LIMBS, MoveRow, hold_label

__all__ = ["plot_com_path", "plot_forces_torques", "plot_hold_map", "plot_timing"]

LIMB_COLOURS = {"RF": "#d62728", "LF": "#1f77b4", "RH": "#ff7f0e", "LH": "#2ca02c"}
LIMB_NAMES = {"RF": "right foot", "LF": "left foot", "RH": "right hand", "LH": "left hand"}
_G = 9.81
#: Readable at 100 % zoom on a laptop screen.
_FONT = {"family": "system-ui, sans-serif", "size": 15}


def _layout(fig: go.Figure, title: str, height: int) -> go.Figure:
    fig.update_layout(
        title={"text": title, "font": {"size": 18}},
        font=_FONT,
        height=height,
        margin={"l": 70, "r": 20, "t": 60, "b": 60},
        hovermode="closest",
        template="plotly_white",
        legend={"orientation": "h", "y": -0.15},
    )
    return fig


def plot_timing(rows: list[MoveRow]) -> go.Figure:
    """Cumulative time at each keypose: observed, observed ÷ 3 and optimal (thesis fig. 4.47)."""
    labels = [rows[0].move.split("→")[0], *(r.move.split("→")[1] for r in rows)] if rows else []
    observed = np.concatenate([[0.0], np.cumsum([r.observed_s for r in rows])])
    optimal = np.concatenate([[0.0], np.cumsum([r.optimal_s for r in rows])])
    moves = [
        "start",
        *(f"move {r.move}: {r.holds}" + (f"<br>flags: {', '.join(r.flags)}" if r.flags else "") for r in rows),
    ]
    fig = go.Figure()
    for name, y, style in (
        ("observed", observed, {"color": "#444"}),
        ("observed ÷ 3", observed / 3.0, {"color": "#999", "dash": "dash"}),
        ("optimal", optimal, {"color": "#d62728"}),
    ):
        fig.add_trace(
            go.Scatter(
                x=labels,
                y=y,
                name=name,
                mode="lines+markers",
                line=style,
                customdata=moves,
                hovertemplate="set %{x}: %{y:.2f} s<br>%{customdata}<extra>" + name + "</extra>",
            )
        )
    flagged = [r for r in rows if r.flags]
    fig.add_trace(
        go.Scatter(
            x=[labels[r.index + 1] for r in flagged],
            y=[observed[r.index + 1] for r in flagged],
            mode="markers",
            name="flagged move",
            marker={"symbol": "diamond-open", "size": 14, "color": "#e67e00", "line": {"width": 2}},
            text=[", ".join(r.flags) for r in flagged],
            hovertemplate="%{text}<extra>flags</extra>",
        )
    )
    fig.update_xaxes(title="keypose (contact set established)", type="category")
    fig.update_yaxes(title="time since the first keypose (s)")
    return _layout(fig, "Optimal vs observed timing", 460)


def plot_forces_torques(
    t: np.ndarray, forces: np.ndarray, torques: np.ndarray, in_contact: np.ndarray, *, title: str, mass_kg: float
) -> go.Figure:
    """Contact-force magnitude per limb (N) and the joint-torque magnitude (N·m) over time; a bar per
    limb below the forces marks its contact phases.

    ``t`` (N,) s, ``forces`` (N, 4, 3) N, ``torques`` (N, n_joints) N·m, ``in_contact`` (N, 4) bool.
    """
    fig = make_subplots(rows=2, cols=1, shared_xaxes=True, row_heights=[0.65, 0.35], vertical_spacing=0.06)
    weight = mass_kg * _G
    bar = 0.06 * max(float(np.nanmax(np.linalg.norm(forces, axis=2), initial=0.0)), weight)
    ts = np.round(t, 3)
    for j, limb in enumerate(LIMBS):
        norm = np.linalg.norm(forces[:, j], axis=1)
        fig.add_trace(
            go.Scatter(
                x=ts,
                y=np.round(norm, 1),
                name=limb,
                legendgroup=limb,
                line={"color": LIMB_COLOURS[limb], "width": 2},
                customdata=np.round(norm / weight, 2),
                hovertemplate="%{x:.2f} s: %{y:.0f} N (%{customdata} body weights)<extra>"
                + LIMB_NAMES[limb]
                + "</extra>",
            ),
            row=1,
            col=1,
        )
        level = np.where(in_contact[:, j], -bar * (j + 1), np.nan)
        fig.add_trace(
            go.Scatter(
                x=ts,
                y=level,
                legendgroup=limb,
                showlegend=False,
                mode="lines",
                hoverinfo="skip",
                line={"color": LIMB_COLOURS[limb], "width": 6},
                connectgaps=False,
            ),
            row=1,
            col=1,
        )
    fig.add_hline(y=weight, line={"dash": "dot", "color": "#666"}, annotation_text="1 body weight", row=1, col=1)
    if np.nanmax(np.linalg.norm(forces, axis=2), initial=0.0) > FORCE_LIMIT_BW * weight:
        fig.add_hline(
            y=FORCE_LIMIT_BW * weight,
            line={"dash": "dash", "color": "#c0392b"},
            row=1,
            col=1,
            annotation_text=f"{FORCE_LIMIT_BW:g} body weights: implausible unless jumping (see the warnings)",
        )
    fig.add_trace(
        go.Scatter(
            x=ts,
            y=np.round(np.linalg.norm(torques, axis=1), 1),
            name="‖τ‖ all joints",
            line={"color": "#333"},
            hovertemplate="%{x:.2f} s: %{y:.0f} N·m<extra>joint torques</extra>",
        ),
        row=2,
        col=1,
    )
    fig.update_yaxes(title="contact force |f| (N)<br>bars: limb on a hold", row=1, col=1)
    fig.update_yaxes(title="‖τ‖ (N·m)", row=2, col=1)
    fig.update_xaxes(title="time (s)", row=2, col=1)
    return _layout(fig, title, 560)


def plot_hold_map(
    holds: Mapping[str, np.ndarray],
    sequence: list[tuple[str | None, ...]],
    *,
    names: Mapping[str, str] | None = None,
    wall_image: str | None = None,
    extent: tuple[float, float, float, float] | None = None,
) -> go.Figure:
    """Holds on the wall (x, y in m) with each limb's sequence of holds drawn as a path.

    ``wall_image``: the URL (relative to the page) of a picture of the wall whose wall ``extent``
    is (x0, x1, y0, y1) m, drawn beneath.
    """
    names = names or {}
    fig = go.Figure()
    if wall_image is not None and extent is not None:
        x0, x1, y0, y1 = extent
        fig.add_layout_image(
            source=wall_image,
            xref="x",
            yref="y",
            x=x0,
            y=y1,
            sizex=x1 - x0,
            sizey=y1 - y0,
            sizing="stretch",
            layer="below",
            opacity=0.9,
        )
    ids = list(holds)
    xy = np.array([holds[h][:2] for h in ids]).reshape(-1, 2)
    fig.add_trace(
        go.Scatter(
            x=xy[:, 0],
            y=xy[:, 1],
            mode="markers+text",
            name="hold",
            text=[hold_label(h, names) for h in ids],
            textposition="top right",
            marker={"size": 14, "color": "rgba(0,0,0,0)", "line": {"color": "#000", "width": 2}},
            hovertemplate="hold %{text}<br>x %{x:.2f} m, y %{y:.2f} m<extra></extra>",
        )
    )
    for j, limb in enumerate(LIMBS):
        path_ids = [h for h in _dedupe([s[j] for s in sequence if s[j] is not None]) if h in holds]
        if path_ids:
            pts = np.array([holds[h][:2] for h in path_ids])
            fig.add_trace(
                go.Scatter(
                    x=pts[:, 0],
                    y=pts[:, 1],
                    mode="lines+markers",
                    name=LIMB_NAMES[limb],
                    line={"color": LIMB_COLOURS[limb], "width": 3},
                    marker={"size": 7},
                    text=[f"{k + 1}. {hold_label(h, names)}" for k, h in enumerate(path_ids)],
                    hovertemplate="%{text}<extra>" + LIMB_NAMES[limb] + "</extra>",
                )
            )
    return _wall_axes(_layout(fig, "Holds and each limb's sequence", 760))


def plot_com_path(
    paths: Mapping[str, np.ndarray], t: Mapping[str, np.ndarray], holds: Mapping[str, np.ndarray]
) -> go.Figure:
    """Centre-of-mass paths (each (N, 3) m, wall frame, at times ``t[label]`` s) on the wall plane."""
    fig = go.Figure()
    xy = np.array([p[:2] for p in holds.values()]).reshape(-1, 2)
    fig.add_trace(
        go.Scatter(
            x=xy[:, 0], y=xy[:, 1], mode="markers", name="hold", hoverinfo="skip", marker={"size": 10, "color": "#bbb"}
        )
    )
    colours = {"optimal": "#d62728", "observed": "#444"}
    for label, com in paths.items():
        fig.add_trace(
            go.Scatter(
                x=np.round(com[:, 0], 3),
                y=np.round(com[:, 1], 3),
                mode="lines",
                name=label,
                line={"color": colours.get(label), "width": 3},
                customdata=np.round(t[label], 2),
                hovertemplate="%{customdata} s: x %{x:.2f} m, y %{y:.2f} m<extra>" + label + "</extra>",
            )
        )
    return _wall_axes(_layout(fig, "Centre of mass on the wall", 760))


def _wall_axes(fig: go.Figure) -> go.Figure:
    fig.update_xaxes(title="x along the wall (m)", scaleanchor="y", scaleratio=1)
    fig.update_yaxes(title="y up the wall (m)")
    return fig


def _dedupe(ids: list[str]) -> list[str]:
    return [h for k, h in enumerate(ids) if k == 0 or h != ids[k - 1]]
