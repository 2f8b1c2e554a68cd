"""A dyno in the report's beta section: which moves of a beta are dynos, the wall-plane point of each
one's flight, its text in the move table and its flight on the hold map.

A dyno of the beta search (``pipeline.beta._dyno``) is one move through a crouch and a flight: all
four limbs leave, both hands catch. ``beta.json`` keeps the launch and the catch of it as two
consecutive sets and marks the move in its label (``pipeline.beta._compare.move_label``:
``dyno: ...``); ``beta.yaml``, the route of the beta found, has the crouch and the flight between them,
the flight with its CoM hint."""

from __future__ import annotations

import html
from collections.abc import Mapping, Sequence

import numpy as np
import plotly.graph_objects as go
import yaml

from pipeline.report._moves import LIMBS, hold_label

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


def flight_points(route_yaml: str, holds: Sequence[Sequence[str | None]], dynos: Sequence[bool]) -> dict[int, Point]:
    """Per dyno (its move index), the (x, y) of its flight's CoM hint in ``route_yaml`` (``beta.yaml``,
    the route of ``holds``: a dyno's crouch and flight stand between its launch and its catch there).
    A dyno whose flight is not found there is left out (the map then draws its flight without it)."""
    try:
        route_sets = yaml.safe_load(route_yaml)["contact_sets"]
        sets = [(*(cs.get(limb) for limb in LIMBS), cs.get("com")) for cs in route_sets]
    except (yaml.YAMLError, KeyError, TypeError, AttributeError):
        return {}
    out: dict[int, Point] = {}
    at = 0  # index in ``sets`` of the set the k-th move starts from
    for k, dyno in enumerate(dynos):
        catch = tuple(holds[k + 1])
        end = next((j for j in range(at + 1, len(sets)) if sets[j][:4] == catch), None)
        if end is None or (not dyno and end != at + 1):
            return out  # beta.yaml is not the route of these sets
        flights = [s[4] for s in sets[at + 1 : end] if not any(s[:4]) and s[4] is not None]
        if dyno and flights:
            out[k] = (float(flights[0][0]), float(flights[0][1]))
        at = end
    return out


def dyno_text(change: Sequence[Change], names: Mapping[str, str]) -> str:
    """A dyno as the move table names it: the catch's hand holds (and where from), then the feet."""

    def at(h: str | None) -> str:
        return "off" if h is None else hold_label(h, names)

    hands = [c for c in change if c[0] in HANDS]
    feet = [c for c in change if c[0] not in HANDS]
    text = "dyno: catch " + ", ".join(f"{limb} {at(b)}" for limb, _, b, _ in hands)
    text += f" (from {', '.join(at(a) for _, a, _, _ in hands)})" if hands else ""
    return text + ("; feet " + ", ".join(f"{limb} {at(a)} → {at(b)}" for limb, a, b, _ in feet) if feet else "")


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
