"""The report page: one ``index.html`` that opens from disk, with its ``assets/`` folder.

No resource is fetched when the page is viewed: plain HTML and CSS, the plots drawn by the
plotly.js copied into ``assets/`` (:func:`copy_plotly_js`), the overlay as MP4 (H.264). The inline
script draws the plots and marks, for automated checks, that they were drawn, that the video and
every image loaded (``data-plots-ok``, ``data-video-ready``, ``data-images-ok`` on ``<body>``).
"""

from __future__ import annotations

import html
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path

import plotly
import plotly.graph_objects as go

from pipeline.report._cautions import Caution
from pipeline.report._header import ReportHeader
from pipeline.report._moves import MoveRow
from pipeline.report._sections import files_html, header_html, table_html, totals_html, warnings_html

__all__ = ["PLOTLY_JS", "copy_plotly_js", "write_index"]

#: Where the page finds plotly.js, relative to it.
PLOTLY_JS = "assets/plotly.min.js"

_STYLE = """
body{font-family:system-ui,sans-serif;margin:2rem auto;max-width:1200px;color:#222;padding:0 1rem;font-size:16px}
h1{margin-bottom:.2rem}
.sub{color:#555;margin-top:.2rem}
table{border-collapse:collapse;width:100%;font-size:.9rem}
th,td{padding:.3rem .5rem;border-bottom:1px solid #ddd;text-align:right;vertical-align:top}
#moves th{background:#f3f3f3;position:sticky;top:0}
td.l,th.l{text-align:left}
tr.flag td{background:#fff4e0}
#header{width:auto;font-size:1rem;margin:.8rem 0}
#header th{text-align:left;background:none;padding-right:1.5rem;white-space:nowrap}
#header td{text-align:left}
#header td.warn{color:#a33;font-weight:600}
#warnings{border:2px solid #c0392b;border-radius:8px;padding:.2rem 1.2rem;margin:1rem 0;background:#fdf3f2}
#warnings li{margin:.6rem 0}
#warnings li.caution{color:#6b4a00}
#warnings li.note{color:#444}
.lvl{font-size:.75rem;text-transform:uppercase;border:1px solid currentColor;border-radius:4px;padding:0 .3rem}
.tot{display:flex;gap:1.5rem;flex-wrap:wrap}
.tot div{background:#f7f7f7;padding:.6rem 1rem;border-radius:6px;max-width:20rem}
.tot b{display:block;font-size:1.5rem}
.tot small{color:#555}
#legend{margin:.8rem 0;font-size:.9rem}
#legend dl{display:grid;grid-template-columns:max-content 1fr;gap:.2rem 1rem}
#legend dt{font-weight:600}
#legend dd{margin:0}
video{max-width:100%}
.plot{width:100%;min-height:300px}
.grid{display:grid;grid-template-columns:1fr 1fr;gap:1rem}
@media (max-width:900px){.grid{grid-template-columns:1fr}}
#files small{color:#555}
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
const specs = JSON.parse(document.getElementById('plot-specs').textContent);
Promise.all(Object.entries(specs).map(([id, f]) =>
  Plotly.newPlot(id, f.data, f.layout, {responsive: true, displaylogo: false})))
  .then(() => { document.body.dataset.plotsOk = 'yes'; });
"""


def copy_plotly_js(folder: Path) -> Path:
    """Copy the installed plotly's plotly.js next to the page (``PLOTLY_JS``)."""
    source = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    target = folder / PLOTLY_JS
    target.parent.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(source, target)
    return target


def write_index(
    folder: Path,
    *,
    title: str,
    subtitle: str,
    header: ReportHeader | None,
    cautions: Sequence[Caution],
    rows: Sequence[MoveRow],
    totals: dict[str, float],
    figures: Mapping[str, go.Figure],
    paired: Sequence[str] = (),
    video: str | None,
    files: Sequence[Path],
    latency_s: float,
    hesitation_s: float,
    sections: Sequence[tuple[str, Mapping[str, go.Figure]]] = (),
) -> Path:
    """Write ``folder/index.html``; ``video`` is a path relative to ``folder``; ``files`` (inside
    ``folder``) are linked; the ``paired`` figures are drawn side by side, the others full width.
    ``sections``: more sections after the moves, each its HTML and the figures drawn into it (by the id
    of the ``<div>`` it holds for each)."""
    ids = {name: f"plot-{k}" for k, name in enumerate(figures)}
    wide = [name for name in figures if name not in paired]
    drawn = {ids[n]: figures[n] for n in figures} | {i: f for _, figs in sections for i, f in figs.items()}
    specs = "{" + ",".join(f'"{i}":{f.to_json()}' for i, f in drawn.items()) + "}"
    specs = specs.replace("</", "<\\/")  # no "</script>" inside the JSON block
    parts = [
        "<!doctype html><html lang='en'><head><meta charset='utf-8'>",
        "<meta name='viewport' content='width=device-width, initial-scale=1'>",
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style>",
        f"<script src='{PLOTLY_JS}'></script></head><body>",
        f"<h1>{html.escape(title)}</h1>",
        _nav(bool(cautions), video is not None, beta=bool(sections)),
        header_html(header),
        f"<p class='sub'>{html.escape(subtitle)}</p>",
        warnings_html(cautions),
        totals_html(totals),
        _video_html(video),
        "<h2>Moves</h2>",
        table_html(rows, latency_s, hesitation_s),
        *(text for text, _ in sections),
        "<h2 id='plots'>Plots</h2><p class='sub'>Hover for values; drag to zoom, double-click to reset.</p>",
        *(f"<div class='plot' id='{ids[n]}'></div>" for n in wide),
        "<div class='grid'>",
        *(f"<div class='plot' id='{ids[n]}'></div>" for n in paired if n in figures),
        "</div>",
        files_html(folder, files),
        f"<script type='application/json' id='plot-specs'>{specs}</script>",
        f"<script>{_SCRIPT}</script></body></html>",
    ]
    target = folder / "index.html"
    target.write_text("\n".join(p for p in parts if p) + "\n")
    return target


def _nav(warnings: bool, video: bool, beta: bool = False) -> str:
    sections = (
        ("warnings", "Warnings", warnings),
        ("totals", "Total time", True),
        ("overlay", "Overlay", video),
        ("moves", "Moves", True),
        ("beta", "Your beta and the cheapest found", beta),
        ("plots", "Plots", True),
        ("files", "Files (exports, JSON)", True),
    )
    return "<nav>" + " · ".join(f"<a href='#{i}'>{t}</a>" for i, t, shown in sections if shown) + "</nav>"


def _video_html(video: str | None) -> str:
    if video is None:
        return "<p>(overlay video not rendered: see report config <code>overlay_video</code>)</p>"
    return (
        "<h2>Overlay</h2><p class='sub'>Left: the clip with the pose skeleton, the fitted body, the holds, "
        "the contact forces (arrows) and the current move; right: the optimal timing of the same moves replayed "
        "(the body model seen from behind).</p>"
        f"<video id='overlay' controls muted preload='auto' width='100%'>"
        f"<source src='{html.escape(video)}' type='video/mp4'></video>"
    )
