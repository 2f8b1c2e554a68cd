"""``climbtime beta RUN`` on the demo's run: the beta stage runs, the report is built again with the
section "Your beta and the cheapest found", which lists both betas and marks the moves where they
differ; the run's other stages stay cached."""

from __future__ import annotations

import json
import re
from pathlib import Path

from typer.testing import CliRunner

from pipeline.api import run_clip
from pipeline.cli import app
from pipeline.report._beta import BetaView

DEMO = Path(__file__).resolve().parents[2] / "pipeline" / "demo"


def test_the_demo_report_gets_the_beta_section(tmp_path):
    out = tmp_path / "run"
    run_clip(DEMO / "clip.mp4", out, wall=DEMO / "wall.yaml", climber=DEMO / "climber.yaml", config=DEMO / "run.yaml")
    plain = out / "report" / "index.html"
    assert "id='beta'" not in plain.read_text()  # a plain run has no beta section
    plain_key = (out / "report").resolve().name

    result = CliRunner().invoke(app, ["beta", str(out)])
    assert result.exit_code == 0, result.output
    assert "computed  beta" in result.output and "computed  report" in result.output
    assert "cached    timing" in result.output  # nothing upstream is recomputed
    assert (out / "report").resolve().name != plain_key

    page = (out / "report" / "index.html").read_text()
    assert "<h2 id='beta'>Your beta and the cheapest found</h2>" in page and "href='#beta'" in page
    assert "'plot-beta'" in page and '"plot-beta":' in page  # the hold map is drawn into the section
    view = BetaView(json.loads((out / "report" / "beta" / "beta.json").read_text()), "")
    assert view.summary == json.loads((out / "beta" / "beta.json").read_text())
    table = page[page.index("<table id='beta-moves'>") :]
    table = table[: table.index("</table>")]
    rows = re.findall(r"<tr class='(\w*)'>(.*?)</tr>", table)
    given, found = view.summary["given"], view.summary["found"]
    assert len(rows) == max(len(given["sets"]), len(found["sets"])) - 1
    assert [cls == "flag" for cls, _ in rows] == view.differs()  # marked exactly where the moves differ
    cells = [re.findall(r"<td[^>]*>(.*?)</td>", row) for _, row in rows]
    assert all(c[1] for c in cells[: len(given["sets"]) - 1])  # your beta: every move listed
    assert all(c[4] for c in cells[: len(found["sets"]) - 1])  # the cheapest found: every move listed
    assert found["optimal_cost"] <= view.summary["candidates"][-1]["optimal_cost"]
    assert 'href="beta/beta.json"' in page or "href='beta/beta.json'" in page

    again = CliRunner().invoke(app, ["beta", str(out)])
    assert again.exit_code == 0 and "cached    beta" in again.output and "cached    report" in again.output
