"""The report of the demo and of a real clip, run end to end, in headless Chromium: no console
error, every link resolves to a file of the report, the plots are drawn, and the warnings box says
what is off (the real clip runs without --wall, so its wall is approximate). Each test saves a
screenshot of the page into its tmp_path and prints the path."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from browser import broken_links, chromium, load_page

from pipeline.api import run_clip

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "pipeline" / "demo"
GYM = ROOT.parent / "shared" / "data" / "clips" / "gym_bouldering.mp4"


@pytest.fixture(scope="module")
def demo_report(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("demo")
    run = run_clip(DEMO / "clip.mp4", out, wall=DEMO / "wall.yaml", climber=DEMO / "climber.yaml",
                   config=DEMO / "run.yaml")  # fmt: skip
    return run.report


@pytest.fixture(scope="module")
def gym_report(tmp_path_factory) -> Path:
    if not GYM.is_file():
        pytest.skip(f"{GYM} is absent (../shared/data is not here)")
    return run_clip(GYM, tmp_path_factory.mktemp("gym")).report  # no --wall, no --climber


def _open(page: Path, tmp_path: Path) -> str:
    if chromium() is None:
        pytest.skip("Debian chromium is not installed (scripts/setup.sh installs it)")
    dom, console, shot = load_page(page, tmp_path, window=(1280, 6400))
    print(f"screenshot of {page}: {shot}")
    assert console == [], console
    assert broken_links(dom, page) == []
    assert 'data-plots-ok="yes"' in dom and 'data-video-ready="yes"' in dom
    assert shot.is_file() and shot.stat().st_size > 50_000
    return dom


def _warnings(page: Path) -> list[str]:
    return [w["title"] for w in json.loads((page.parent / "report.json").read_text())["warnings"]]


def test_demo_report_in_headless_chromium(demo_report, tmp_path):
    dom = _open(demo_report, tmp_path)
    assert "ClimbTime report: clip.mp4" in dom and "65 kg, 1.75 m (given)" in dom
    assert "8 measured reference points and 2 ArUco markers" in dom
    titles = _warnings(demo_report)
    assert "Approximate wall" not in titles and "Default climber" not in titles
    assert "Implausible contact forces" not in titles  # the demo's forces stay under 1.4 body weights
    for link in ("exports/optimal.mot", "exports/observed.trc", "exports/optimal.bvh", "report.json", "moves.csv"):
        assert f'href="{link}"' in dom, link


def test_real_clip_report_warns_of_the_approximate_wall(gym_report, tmp_path):
    dom = _open(gym_report, tmp_path)
    assert "ClimbTime report: gym_bouldering.mp4" in dom and "DEFAULT values" in dom
    titles = _warnings(gym_report)
    assert titles[0] == "Approximate wall", titles  # the most serious comes first
    assert "Default climber" in titles and "Implausible contact forces" in titles
    box = dom[dom.index('id="warnings"') :]
    assert "Approximate wall" in box[: box.index("</section>")]
    assert "APPROXIMATE: no references" in dom  # the header's wall line
