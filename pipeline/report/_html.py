"""The report page: one ``index.html`` that opens from disk, with its ``assets/`` folder.

No external resource and no framework: plain HTML and CSS, plots as PNG, the overlay as MP4
(H.264). A few lines of inline script only mark, for automated checks, that the video and every
image loaded (``data-video-ready``, ``data-images-ok`` on ``<body>``).
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path

from pipeline.report._moves import MoveRow

__all__ = ["write_index"]

_STYLE = """
body{font-family:system-ui,sans-serif;margin:2rem auto;max-width:1100px;color:#222;padding:0 1rem}
h1{margin-bottom:.2rem}
.sub{color:#666;margin-top:0}
table{border-collapse:collapse;width:100%;font-size:.85rem}
th,td{padding:.25rem .5rem;border-bottom:1px solid #ddd;text-align:right}
th{background:#f3f3f3;position:sticky;top:0}
td.l,th.l{text-align:left}
tr.flag td{background:#fff4e0}
.tot{display:flex;gap:2rem;flex-wrap:wrap}
.tot div{background:#f7f7f7;padding:.6rem 1rem;border-radius:6px}
.tot b{display:block;font-size:1.4rem}
img,video{max-width:100%}
.grid{display:grid;grid-template-columns:1fr 1fr;gap:1rem}
.note{color:#a33}
"""

_SCRIPT = """
const imgs = [...document.images];
let ok = 0;
const done = () => { if (ok === imgs.length) document.body.dataset.imagesOk = 'yes'; };
imgs.forEach(i => {
  if (i.complete && i.naturalWidth) ok++;
  else i.addEventListener('load', () => { ok++; done(); });
});
done();
const v = document.querySelector('video');
if (v) {
  v.addEventListener('loadeddata', () => { document.body.dataset.videoReady = 'yes'; });
  if (v.readyState >= 2) document.body.dataset.videoReady = 'yes';
}
"""

_COLUMNS = (
    "#",
    "move",
    "limbs",
    "video t (s)",
    "observed (s)",
    "optimal (s)",
    "Δ (s)",
    "dwell (s)",
    "contacts",
    "∫τ² optimal",
    "∫τ² observed",
    "flags",
)


def write_index(
    folder: Path,
    *,
    title: str,
    subtitle: str,
    rows: Sequence[MoveRow],
    totals: dict[str, float],
    figures: dict[str, str],
    video: str | None,
    notes: Sequence[str] = (),
) -> Path:
    """Write ``folder/index.html``; ``figures`` and ``video`` are paths relative to ``folder``."""
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{html.escape(title)}</h1><p class='sub'>{html.escape(subtitle)}</p>",
        *(f"<p class='note'>{html.escape(n)}</p>" for n in notes),
        _totals_html(totals),
        _video_html(video),
        "<h2>Moves</h2>",
        _table_html(rows),
        "<h2>Plots</h2><div class='grid'>",
        *(_figure_html(caption, src) for caption, src in figures.items()),
        "</div>",
        f"<script>{_SCRIPT}</script></body></html>",
    ]
    target = folder / "index.html"
    target.write_text("\n".join(parts) + "\n")
    return target


def _figure_html(caption: str, src: str) -> str:
    c, s = html.escape(caption), html.escape(src)
    return f"<figure><img src='{s}' alt='{c}'><figcaption>{c}</figcaption></figure>"


def _totals_html(totals: dict[str, float]) -> str:
    items = (
        ("optimal", totals["optimal_s"]),
        ("observed", totals["observed_s"]),
        ("observed / 3", totals["observed_over_3_s"]),
    )
    cells = "".join(f"<div>{label}<b>{value:.2f} s</b></div>" for label, value in items)
    return f"<h2>Total time</h2><div class='tot' id='totals'>{cells}</div>"


def _video_html(video: str | None) -> str:
    if video is None:
        return "<p>(overlay video not rendered: see report config <code>overlay_video</code>)</p>"
    return (
        f"<h2>Overlay</h2><video id='overlay' controls muted preload='auto' width='100%'>"
        f"<source src='{html.escape(video)}' type='video/mp4'></video>"
    )


def _table_html(rows: Sequence[MoveRow]) -> str:
    left = ("move", "limbs", "flags")
    head = "".join(f"<th class='l'>{c}</th>" if c in left else f"<th>{c}</th>" for c in _COLUMNS)
    body = [f"<table id='moves'><thead><tr>{head}</tr></thead><tbody>"]
    for r in rows:
        cells = (
            r.index + 1,
            r.move,
            r.limbs,
            f"{r.video_time_s:.2f}",
            f"{r.observed_s:.2f}",
            f"{r.optimal_s:.2f}",
            f"{r.difference_s:+.2f}",
            f"{r.dwell_s:.2f}",
            f"{r.supports}/{r.available_supports}",
            f"{r.energy_optimal:.3g}",
            f"{r.energy_observed:.3g}",
            ", ".join(r.flags),
        )
        tds = "".join(
            f"<td class='l'>{html.escape(str(c))}</td>" if i in (1, 2, 11) else f"<td>{c}</td>"
            for i, c in enumerate(cells)
        )
        body.append(f"<tr class='{'flag' if r.flags else ''}'>{tds}</tr>")
    return "".join(body) + "</tbody></table>"
