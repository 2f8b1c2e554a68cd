"""A dyno in the report's beta section: which moves of a beta are dynos, the wall-plane point of each
one's flight, its text in the move table and its flight on the hold map.

A dyno of the beta search (``pipeline.beta._dyno``) is one move through a crouch and a flight: all
four limbs leave, both hands catch. ``beta.json`` keeps the launch and the catch of it as two
consecutive sets and marks the move in its label (``pipeline.beta._compare.move_label``:
``dyno: ...``), and per set the CoM hint of the flight it was reached by (``flights``)."""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence

import numpy as np
import plotly.graph_objects as go

from pipeline.report._moves import hold_or_off

__all__ = ["DYNO_COLOUR", "DYNO_MARK", "add_dyno_flight", "dyno_moves", "dyno_text", "flight_points"]

DYNO_MARK = "dyno: "  # how the beta stage's move label starts for a dyno
DYNO_COLOUR = "#6a1b9a"
HANDS = ("RH", "LH")
#: (limb, hold before or None, hold after or None, hooked after), as ``pipeline.report._beta.Change``
Change = tuple[str, str | None, str | None, bool]
Point = tuple[float, float]


def dyno_moves(summary: Mapping, which: str) -> list[bool]:
    """Per move of ``which`` ("found" or "given"), whether the beta stage labelled it a dyno."""
    n_moves = len(summary[which]["holds"]) - 1
    labels = [row.get(f"{which}_move") or "" for row in summary["moves"]]
    return [k < len(labels) and labels[k].startswith(DYNO_MARK) for k in range(n_moves)]


def flight_points(summary: Mapping, which: str) -> dict[int, Point]:
    """Per dyno of ``which`` (its move index), the (x, y) of its flight's CoM hint: ``beta.json``'s
    ``flights`` of the set the dyno reaches. A dyno without one is left out (the map then draws its
    flight without it)."""
    flights, dynos = summary[which]["flights"], dyno_moves(summary, which)
    return {k: (float(flights[k + 1][0]), float(flights[k + 1][1])) for k, dyno in enumerate(dynos)
            if dyno and flights[k + 1] is not None}  # fmt: skip


def dyno_text(change: Sequence[Change], names: Mapping[str, str]) -> str:
    """A dyno as the move table names it: the catch's hand holds (and where from), then the feet."""
    hands = [c for c in change if c[0] in HANDS]
    feet = [c for c in change if c[0] not in HANDS]
    text = "dyno: catch " + ", ".join(f"{limb} {hold_or_off(b, names)}" for limb, _, b, _ in hands)
    text += f" (from {', '.join(hold_or_off(a, names) for _, a, _, _ in hands)})" if hands else ""
    moved = (f"{limb} {hold_or_off(a, names)} → {hold_or_off(b, names)}" for limb, a, b, _ in feet)
    return text + ("; feet " + ", ".join(moved) if feet else "")


def _centre(holds: Mapping[str, np.ndarray], contact_set: Sequence[str | None]) -> np.ndarray | None:
    on = [holds[h][:2] for h in contact_set if h is not None and h in holds]
    return np.mean(on, axis=0) if on else None


def add_dyno_flight(fig: go.Figure, holds: Mapping[str, np.ndarray], move: int, launch: Sequence[str | None],
                    catch: Sequence[str | None], flight: Point | None, *,
                    strong: bool, col: int, hover: str) -> None:  # fmt: skip
    """The flight of dyno ``move`` (0-based) on the hold map of column ``col``: a dashed arc from the
    centre of the launch's holds to the centre of the catch's, through the flight's CoM hint when
    ``flight`` gives it (else bowed out to the side), and one marker "N dyno" at its middle for the
    whole move (its four limb arrows carry no number of their own)."""
    p0, p2 = _centre(holds, launch), _centre(holds, catch)
    if p0 is None or p2 is None:
        return
    if flight is not None:
        mid = np.asarray(flight, float)
    else:
        span = p2 - p0
        mid = (p0 + p2) / 2 + 0.15 * np.array([-span[1], span[0]])
    control = 2 * mid - (p0 + p2) / 2  # the quadratic Bézier from p0 to p2 that passes through mid
    t = np.linspace(0.0, 1.0, 21)[:, None]
    arc = (1 - t) ** 2 * p0 + 2 * t * (1 - t) * control + t**2 * p2
    opacity = 1.0 if strong else 0.35
    first = not any(trace.legendgroup == "dyno" for trace in fig.data)
    fig.add_trace(
        go.Scatter(
            x=arc[:, 0],
            y=arc[:, 1],
            mode="lines",
            line={"color": DYNO_COLOUR, "width": 3 if strong else 1.5, "dash": "dash"},
            opacity=opacity,
            name="dyno: the flight (launch → catch)",
            legendgroup="dyno",
            showlegend=first,
            hoverinfo="skip",
        ),
        row=1,
        col=col,
    )
    where = "the flight's CoM (the search's hint)" if flight is not None else "the flight"
    fig.add_trace(
        go.Scatter(
            x=[mid[0]],
            y=[mid[1]],
            mode="markers+text",
            text=[f"{move + 1} dyno"],
            textposition="middle right",
            textfont={"color": DYNO_COLOUR, "size": 13 if strong else 10},
            marker={"symbol": "diamond", "size": 12 if strong else 8, "color": DYNO_COLOUR, "opacity": opacity},
            name="dyno",
            legendgroup="dyno",
            showlegend=False,
            hovertemplate=f"move {move + 1}{' (differs)' if strong else ''}: {html.escape(hover)}<br>"
            f"{where} x %{{x:.2f}} m, y %{{y:.2f}} m<extra></extra>",
        ),
        row=1,
        col=col,
    )
