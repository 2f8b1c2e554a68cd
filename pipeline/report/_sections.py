"""The report page's sections as HTML strings: header, warnings, totals, move table with its
legend, and the links to the report's files. Every text is escaped here."""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path

from pipeline.report._cautions import Caution
from pipeline.report._header import ReportHeader
from pipeline.report._moves import MoveRow

__all__ = ["files_html", "header_html", "table_html", "totals_html", "warnings_html"]

_e = html.escape

#: (heading, unit or None, explanation); the table's columns in order.
COLUMNS = (
    ("#", None, "Move number."),
    ("move", None, "From contact set a to set b (the sets are numbered as they were seen in the video)."),
    (
        "limb → hold",
        None,
        "Each limb that moves and the hold it goes to: RF/LF right/left foot, RH/LH right/left "
        "hand; a hold by its name, or #id (its id in contacts/holds.csv) when it has no name; "
        "'off': the limb is released.",
    ),
    ("starts at", "s", "Video time at which the move's first contact set is established."),
    ("observed", "s", "Time the climber took, from contact set a to contact set b."),
    ("optimal", "s", "Least-effort time of the same move from the timing optimisation."),
    ("observed − optimal", "s", "Positive: slower than the optimum."),
    (
        "still before",
        "s",
        "How long all four limbs stayed on set a's holds before the move: adjusting "
        "contacts, looking, resting. The optimum has no such pause.",
    ),
    (
        "holds kept",
        "used / available",
        "Holds that stay loaded during the move, against how many could have "
        "been: fewer means the move was made on fewer contacts than possible.",
    ),
    (
        "effort optimal",
        "10³ N²·m²·s",
        "∫‖τ‖² dt: the squared joint torques summed over all joints and integrated "
        "over the move, an index of muscular effort (lower is easier).",
    ),
    ("effort observed", "10³ N²·m²·s", "The same for the motion fitted to the video."),
    ("flags", None, None),
)


_LEFT = (1, 2, 11)  # text columns


def header_html(header: ReportHeader | None) -> str:
    if header is None:
        return ""
    climber = f"{header.mass_kg:g} kg, {header.height_m:g} m"
    climber += " (DEFAULT values: no climber given)" if header.climber_defaulted else " (given)"
    rows = (("Clip", header.clip), ("Report made", header.made_utc), ("Climber", climber), ("Wall", header.wall))
    cells = "".join(
        f"<tr><th>{_e(k)}</th><td{' class=warn' if _marked(k, header) else ''}>{_e(v)}</td></tr>" for k, v in rows
    )
    return f"<table id='header'>{cells}</table>"


def _marked(key: str, header: ReportHeader) -> bool:
    return (key == "Climber" and header.climber_defaulted) or (key == "Wall" and header.wall_approximate)


def warnings_html(cautions: Sequence[Caution]) -> str:
    """The ranked warnings box; nothing when there is no warning."""
    if not cautions:
        return ""
    items = "".join(
        f"<li class='{c.level}'><b>{_e(c.title)}</b> <span class='lvl'>{c.level}</span><br>{_e(c.means)}"
        f"<br><i>How to fix:</i> {_e(c.fix)}</li>"
        for c in cautions
    )
    return f"<section id='warnings'><h2>Warnings (most serious first)</h2><ol>{items}</ol></section>"


def totals_html(totals: dict[str, float]) -> str:
    items = (
        ("optimal", totals["optimal_s"], "least-effort time of all the moves"),
        ("observed", totals["observed_s"], "time the climber took, first to last contact set"),
        (
            "observed ÷ 3",
            totals["observed_over_3_s"],
            "roughly the time spent moving: climbers move about 30 % of the time and stay still 70 % (thesis §4.4.3)",
        ),
    )
    cells = "".join(f"<div>{label}<b>{value:.2f} s</b><small>{_e(why)}</small></div>" for label, value, why in items)
    return f"<h2>Total time</h2><div class='tot' id='totals'>{cells}</div>"


def table_html(rows: Sequence[MoveRow], latency_s: float, hesitation_s: float) -> str:
    """The move table and the legend of its columns and flags."""
    head = "".join(
        f"<th{' class=l' if i in _LEFT else ''}>{_e(name)}{'' if unit is None else f'<br><small>({_e(unit)})</small>'}"
        "</th>"
        for i, (name, unit, _) in enumerate(COLUMNS)
    )
    body = [f"<table id='moves'><thead><tr>{head}</tr></thead><tbody>"]
    for r in rows:
        cells = (
            r.index + 1,
            r.move,
            r.holds,
            f"{r.video_time_s:.2f}",
            f"{r.observed_s:.2f}",
            f"{r.optimal_s:.2f}",
            f"{r.difference_s:+.2f}",
            f"{r.dwell_s:.2f}",
            f"{r.supports} / {r.available_supports}",
            _effort(r.energy_optimal),
            _effort(r.energy_observed),
            ", ".join(r.flags),
        )
        tds = "".join(
            f"<td class='l'>{_e(str(c))}</td>" if i in _LEFT else f"<td>{_e(str(c))}</td>" for i, c in enumerate(cells)
        )
        body.append(f"<tr class='{'flag' if r.flags else ''}'>{tds}</tr>")
    body.append("</tbody></table>")
    return "".join(body) + _legend(latency_s, hesitation_s)


def _effort(energy: float) -> str:
    """∫‖τ‖² dt in 10³ N²·m²·s, without exponents."""
    value = energy / 1e3
    return f"{value:,.0f}" if abs(value) >= 100 else f"{value:.3g}"


def _legend(latency_s: float, hesitation_s: float) -> str:
    columns = "".join(
        f"<dt>{_e(name)}{'' if unit is None else f' ({_e(unit)})'}</dt><dd>{_e(why)}</dd>"
        for name, unit, why in COLUMNS
        if why is not None
    )
    flags = (
        ("latency", f"still before ≥ {latency_s:g} s: a long pause to establish contact."),
        (
            "hesitation?",
            f"the move took ≥ {hesitation_s:g} s longer than the optimum beyond the still time: "
            "possibly a hesitation mid-move (a question, since the optimum can be off too).",
        ),
        ("n contacts of m", "the 'holds kept' of the move: fewer holds held than were available."),
    )
    flag_items = "".join(f"<dt>{_e(k)}</dt><dd>{_e(v)}</dd>" for k, v in flags)
    return (
        f"<details id='legend' open><summary>Legend of the table</summary><dl>{columns}</dl>"
        f"<p><b>Flags</b> (highlighted rows):</p><dl>{flag_items}</dl></details>"
    )


#: What a file of the report is, by the end of its name (first match wins).
_KINDS = (
    ("_forces.csv", "contact forces per limb over time, wall frame (N)"),
    (".mot", "OpenSim motion: joint coordinates over time (m, degrees)"),
    (".trc", "OpenSim markers: joint centres and contact points (m)"),
    (".bvh", "BVH motion capture (Blender, animation tools)"),
    (".osim", "OpenSim model of the climber's body"),
    (".mp4", "overlay video"),
    ("report.json", "machine-readable summary: header, warnings, totals, moves"),
    ("moves.csv", "the move table as CSV"),
    (".json", "JSON"),
    (".csv", "CSV table"),
)


def files_html(folder: Path, files: Sequence[Path]) -> str:
    """A link to each of ``files`` (inside ``folder``), with what it is."""
    items = []
    for path in files:
        rel = path.relative_to(folder).as_posix()
        kind = next((why for end, why in _KINDS if path.name.endswith(end)), "")
        size = path.stat().st_size
        items.append(f"<li><a href='{_e(rel)}'>{_e(rel)}</a> <small>{_e(kind)} · {_size(size)}</small></li>")
    return f"<h2>Files</h2><ul id='files'>{''.join(items)}</ul>"


def _size(n: int) -> str:
    return f"{n / 1e6:.1f} MB" if n >= 1e6 else f"{n / 1e3:.0f} kB"
