"""The report's section "Your beta and the cheapest found", from the ``beta`` stage's ``beta.json``
(``climbtime beta RUN``): the two sequences on the hold map side by side, move by move, with the moves
where they differ drawn strong and a dyno's flight dashed, and the per-move table of each beta's moves,
costs and times."""

from __future__ import annotations

import html
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import plotly.graph_objects as go
from plotly.subplots import make_subplots

from pipeline.cache import Artefact
from pipeline.report._dyno import add_dyno_flight, dyno_moves, dyno_text, flight_points
from pipeline.report._moves import LIMBS, hold_label, hold_or_off
from pipeline.report._plots import LIMB_COLOURS, LIMB_NAMES, _layout

__all__ = ["BETA_PLOT_ID", "BetaView", "beta_html", "move_changes", "plot_beta_map", "write_beta_files"]

BETA_PLOT_ID = "plot-beta"
_e = html.escape
Holds = Sequence[Sequence[str | None]]
#: (limb, hold before or None, hold after or None, hooked after)
Change = tuple[str, str | None, str | None, bool]


@dataclass(frozen=True)
class BetaView:
    """The ``beta`` artefact as the report shows it: ``summary`` is ``beta.json``, ``route_yaml`` the
    text of ``beta.yaml`` (both copied into the report's ``beta/`` folder)."""

    summary: dict
    route_yaml: str

    @classmethod
    def from_artefact(cls, artefact: Artefact) -> BetaView:
        return cls(json.loads(artefact.file("beta.json").read_text()), artefact.file("beta.yaml").read_text())

    def changes(self, which: str) -> list[tuple[Change, ...]]:
        """Per move of ``which`` ("found" or "given"), what each limb does."""
        seq = self.summary[which]
        return move_changes(seq["holds"], seq["hooks"])

    def dynos(self, which: str) -> list[bool]:
        """Per move of ``which``, whether it is a dyno (one move through a crouch and a flight)."""
        return dyno_moves(self.summary, which)

    def flights(self, which: str) -> dict[int, tuple[float, float]]:
        """Per dyno of ``which`` (its move index), the (x, y) of its flight's CoM hint (``beta.json``)."""
        return flight_points(self.summary, which)

    def differs(self) -> list[bool]:
        """Per move index (the longer sequence's), whether the two betas' moves differ there; the moves of
        yours after the top (the search stops there) are not compared."""
        found, given = self.changes("found"), self.changes("given")
        top = self.summary["given"]["moves_to_top"]
        return [
            False if k >= len(found) and top is not None and k >= top else (
                k >= len(found) or k >= len(given) or found[k] != given[k])
            for k in range(max(len(found), len(given)))
        ]  # fmt: skip


def move_changes(holds: Holds, hooks: Sequence[Sequence[str]]) -> list[tuple[Change, ...]]:
    """What each move of a sequence of sets changes: (limb, from, to, hooked) per limb that moves."""
    out = []
    for k in range(len(holds) - 1):
        a, b = holds[k], holds[k + 1]
        out.append(
            tuple(
                (limb, a[i], b[i], limb in hooks[k + 1] and limb not in hooks[k])
                for i, limb in enumerate(LIMBS)
                if a[i] != b[i]
            )
        )
    return out


def _change_text(change: tuple[Change, ...], names: Mapping[str, str], dyno: bool = False) -> str:
    if dyno:
        return dyno_text(change, names)
    parts = [
        f"{limb} {hold_or_off(a, names)} → {hold_or_off(b, names)}{' (hook)' if hooked else ''}"
        for limb, a, b, hooked in change
    ]
    return ", ".join(parts) or "hooks only"


def write_beta_files(folder: Path, beta: BetaView) -> list[Path]:
    """``beta/beta.json`` and ``beta/beta.yaml`` in the report folder (the page links them)."""
    target = folder / "beta"
    target.mkdir(parents=True, exist_ok=True)
    (target / "beta.json").write_text(json.dumps(beta.summary, indent=1) + "\n")
    (target / "beta.yaml").write_text(beta.route_yaml)
    return [target / "beta.json", target / "beta.yaml"]


def plot_beta_map(holds: Mapping[str, np.ndarray], beta: BetaView, names: Mapping[str, str] | None = None) -> go.Figure:
    """Two hold maps side by side: the observed beta (left) and the cheapest found (right). Each move is an
    arrow per limb from its hold to the next, numbered; a move that differs from the other beta's move of
    the same number is drawn strong, a shared one faint; a hold let go is a cross, the top holds stars.
    A dyno's four arrows share one marker, "N dyno", on its flight: a dashed arc from the launch to the
    catch (``pipeline.report._dyno``)."""
    names = names or {}
    fig = make_subplots(rows=1, cols=2, shared_yaxes=True, horizontal_spacing=0.04,
                        subplot_titles=("Your beta (seen in the video)", "The cheapest found"))  # fmt: skip
    ids = [h for h in holds if h in holds]
    xy = np.array([holds[h][:2] for h in ids]).reshape(-1, 2)
    differs = beta.differs()
    top = set(beta.summary["top"])
    for col, which in ((1, "given"), (2, "found")):
        seq = beta.summary[which]
        used = {h for s in seq["holds"] for h in s if h is not None}
        fig.add_trace(
            go.Scatter(
                x=xy[:, 0],
                y=xy[:, 1],
                mode="markers+text",
                text=[hold_label(h, names) for h in ids],
                textposition="top right",
                textfont={"size": 11, "color": "#666"},
                marker={
                    "size": [16 if h in top else 11 for h in ids],
                    "symbol": ["star" if h in top else "circle" for h in ids],
                    "color": ["#ffd54f" if h in top else ("#ddd" if h in used else "rgba(0,0,0,0)") for h in ids],
                    "line": {"color": "#444", "width": 1.5},
                },
                name="hold (star: top)",
                legendgroup="holds",
                showlegend=col == 1,
                hovertemplate="hold %{text}<br>x %{x:.2f} m, y %{y:.2f} m<extra></extra>",
            ),
            row=1,
            col=col,
        )
        _start_markers(fig, holds, seq["holds"][0], col)
        _move_arrows(fig, holds, beta, which, differs, col, names)
    fig.update_xaxes(title="x along the wall (m)", scaleanchor="y", scaleratio=1, row=1, col=1)
    fig.update_xaxes(title="x along the wall (m)", scaleanchor="y", scaleratio=1, row=1, col=2)
    fig.update_yaxes(title="y up the wall (m)", row=1, col=1)
    dashed = "; dashed: a dyno's flight" if any(beta.dynos("found") + beta.dynos("given")) else ""
    return _layout(fig, f"Your beta and the cheapest found, move by move (strong: where they differ{dashed})", 760)


def _start_markers(fig: go.Figure, holds: Mapping[str, np.ndarray], start: Sequence[str | None], col: int) -> None:
    for i, limb in enumerate(LIMBS):
        h = start[i]
        if h is None or h not in holds:
            continue
        x, y = holds[h][:2]
        fig.add_trace(
            go.Scatter(
                x=[x],
                y=[y],
                mode="markers",
                marker={"symbol": "square-open", "size": 18 + 4 * i, "color": LIMB_COLOURS[limb], "line": {"width": 2}},
                name=f"start: {LIMB_NAMES[limb]}",
                legendgroup=limb,
                showlegend=col == 1,
                hovertemplate=f"start: {LIMB_NAMES[limb]}<extra></extra>",
            ),
            row=1,
            col=col,
        )


def _move_arrows(fig: go.Figure, holds: Mapping[str, np.ndarray], beta: BetaView, which: str,
                 differs: list[bool], col: int, names: Mapping[str, str]) -> None:  # fmt: skip
    axis = "" if col == 1 else str(col)
    sets, dynos, flights = beta.summary[which]["holds"], beta.dynos(which), beta.flights(which)
    for k, change in enumerate(beta.changes(which)):
        strong = differs[k]
        if dynos[k]:  # one marker on its flight for the whole move, not a number per limb
            add_dyno_flight(fig, holds, k, sets[k], sets[k + 1], flights.get(k), strong=strong, col=col,
                            hover=_change_text(change, names, dyno=True))  # fmt: skip
        for limb, a, b, _ in change:
            colour = LIMB_COLOURS[limb]
            opacity = 1.0 if strong else 0.3
            if b is not None and b in holds:
                x1, y1 = holds[b][:2]
                if a is not None and a in holds:  # the limb moves from hold a to hold b
                    x0, y0 = holds[a][:2]
                    fig.add_annotation(x=x1, y=y1, ax=x0, ay=y0, xref=f"x{axis}", yref=f"y{axis}", axref=f"x{axis}",
                                       ayref=f"y{axis}", showarrow=True, arrowhead=3, arrowsize=1.2,
                                       arrowwidth=3 if strong else 1.5, arrowcolor=colour, opacity=opacity,
                                       text="")  # fmt: skip
                label_x, label_y = (x1, y1) if a is None or a not in holds else ((x0 + x1) / 2, (y0 + y1) / 2)
            elif a is not None and a in holds:  # let go: a cross on the hold left
                label_x, label_y = holds[a][:2]
            else:
                continue
            if dynos[k]:  # its number is on its flight
                continue
            fig.add_trace(
                go.Scatter(
                    x=[label_x],
                    y=[label_y],
                    mode="markers+text",
                    text=[str(k + 1)],
                    textposition="middle right",
                    textfont={"color": colour, "size": 13 if strong else 10},
                    marker={
                        "symbol": "x" if b is None else "circle",
                        "size": 10 if strong else 6,
                        "color": colour,
                        "opacity": opacity,
                    },
                    name=LIMB_NAMES[limb],
                    legendgroup=limb,
                    showlegend=False,
                    hovertemplate=f"move {k + 1}{' (differs)' if strong else ''}: "
                    f"{html.escape(_change_text(change, names))}<extra></extra>",
                ),
                row=1,
                col=col,
            )


def beta_html(beta: BetaView, names: Mapping[str, str]) -> str:
    """The section: what it shows, each beta's totals, the hold map's placeholder and the per-move table."""
    s = beta.summary
    found, given, search = s["found"], s["given"], s["search"]
    to_top = given["moves_to_top"]
    differs = beta.differs()
    f_changes, g_changes = beta.changes("found"), beta.changes("given")
    f_dynos, g_dynos = beta.dynos("found"), beta.dynos("given")
    rows = []
    for k, row in enumerate(s["moves"]):
        after_top = to_top is not None and k >= to_top
        if after_top and k >= len(f_changes):
            mark = "yours, after the top (not compared)"
        else:
            mark = ("they part here" if s["part_at_move"] == k + 1 else "differs") if differs[k] else "same"
        cells = (
            str(k + 1),
            _change_text(g_changes[k], names, g_dynos[k]) if k < len(g_changes) else "",
            _num(row["given_cost"]),
            _num(row["given_T_s"], ".2f"),
            _change_text(f_changes[k], names, f_dynos[k]) if k < len(f_changes) else "",
            _num(row["found_cost"]),
            _num(row["found_T_s"], ".2f"),
            mark,
        )
        tds = "".join(f"<td{' class=l' if i in (1, 4, 7) else ''}>{_e(c)}</td>" for i, c in enumerate(cells))
        rows.append(f"<tr class='{'flag' if differs[k] else ''}'>{tds}</tr>")
    head = "".join(
        f"<th{' class=l' if i in (1, 4, 7) else ''}>{_e(h)}</th>"
        for i, h in enumerate(("#", "your move", "cost", "time (s)", "cheapest found", "cost", "time (s)", ""))
    )
    totals = "".join(
        f"<div>{label}<b>{_num(seq['optimal_cost'])}</b><small>{_e(_total_note(seq))}</small></div>"
        for label, seq in (("your beta", given), ("cheapest found", found))
    )
    n_cands = len(s.get("candidates", []))
    top = _e(", ".join(hold_label(h, names) for h in s["top"]))
    if search.get("mode") == "through given":
        what = (
            "The search from the first contact set to both hands on the top holds "
            f"({top}) on the holds alone did not reach the top in its budget, so the beta shown is the cheapest "
            "found between the sets of your beta: for each of your moves, your move itself or a sequence of "
            "one-limb moves through other sets, whichever costs less; of that beta and yours, the one that "
            "costs less optimised whole."
        )
    else:
        what = (
            "The cheapest sequence of moves the beta search found on the holds of this climb, from its first "
            f"contact set to both hands on the top holds ({top}), against the beta seen in the video."
        )
    return (
        "<h2 id='beta'>Your beta and the cheapest found</h2>"
        f"<p class='sub'>{what} A move's cost is the optimal timing cost of that move alone (effort and time, "
        "eq. 4.28; lower is easier) and its time the optimal duration; the totals are each beta up to the "
        "top optimised whole in one go. The search is a heuristic: the cheapest it found within its budget, "
        f"not a proven optimum ({search['moves_priced']} moves priced in {search['cpu_s']:.0f} CPU s; "
        f"{n_cands} candidate betas re-ranked by the whole cost). Highlighted rows: the moves where the two "
        "differ.</p>"
        f"<div class='tot' id='beta-totals'>{totals}</div>"
        f"<div class='plot' id='{BETA_PLOT_ID}'></div>"
        f"<table id='beta-moves'><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"
    )


def _total_note(seq: dict) -> str:
    n = seq["moves_to_top"]
    moves = len(seq["sets"]) - 1 if n is None else n
    time = "" if seq["optimal_T_s"] is None else f", {seq['optimal_T_s']:.2f} s"
    summed = _num(seq["sum_of_move_costs_to_top"] if n is not None else seq["sum_of_move_costs"])
    return f"{moves} moves to the top{time}; sum of its moves priced apart {summed}"


def _num(value: float | None, spec: str = ".3g") -> str:
    return "–" if value is None else format(value, spec)
