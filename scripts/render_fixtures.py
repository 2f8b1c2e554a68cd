"""Re-create the committed synthetic fixtures: every ``fixtures/scenes/*.yaml`` -> ``fixtures/scenes/<name>/``.

Each folder gets ``clip.mp4``, ``truth.npz``, ``truth.json`` (and ``sweep/`` when the scene has a
photo sweep); ``static_vertical`` is also copied to the demo (``fixtures/demo/clip.mp4``) and the
demo's ``wall.yaml`` is regenerated from its truth (panel corners with their pixel positions).
Deterministic: running it twice gives byte-identical files on the same machine.

Usage: .venv/bin/python scripts/render_fixtures.py [NAME ...]
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np
import yaml

from pipeline.synth import load_scene, render_scene

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "fixtures" / "scenes"
DEMO = ROOT / "fixtures" / "demo"
DEMO_SCENE = "static_vertical"


def render_one(path: Path) -> None:
    out = SCENES / path.stem
    if out.exists():
        shutil.rmtree(out)
    result = render_scene(load_scene(path), out)
    size_mb = result.clip.stat().st_size / 1e6
    print(f"{path.stem}: {result.n_frames} frames, clip {size_mb:.2f} MB, {len(result.sweep)} sweep photos")
    if size_mb > 2.0:
        raise SystemExit(f"{result.clip} is {size_mb:.2f} MB: fixtures must stay <= 2 MB (lower crf/size/length)")
    if path.stem == DEMO_SCENE:
        write_demo_files(path, out, DEMO)


def write_demo_files(scene_path: Path, rendered: Path, demo: Path) -> None:
    """Copy the clip to the demo and write its wall.yaml (panel corners + markers) and climber.yaml."""
    scene = load_scene(scene_path)
    truth = np.load(rendered / "truth.npz", allow_pickle=False)
    shutil.copyfile(rendered / "clip.mp4", demo / "clip.mp4")
    w, h = scene.video.width, scene.video.height
    points = []
    # time keys ("0.0s" = frame 0): integer frame keys do not survive the run folder's JSON round trip
    for k, (uv, px) in enumerate(zip(truth["panel_corners_uv"], truth["panel_corners_px"][0], strict=True)):
        if np.isfinite(px).all() and 3 <= px[0] <= w - 4 and 3 <= px[1] <= h - 4:
            points.append({"name": f"panel corner {k}", "wall_uv_m": [round(float(c), 4) for c in uv],
                           "pixels": {"0.0s": [round(float(c), 2) for c in px]}})  # fmt: skip
    wall = {"type": "planar", "plane": {"tilt_deg": scene.wall.tilt_deg}, "references": {"points": points}}
    if scene.wall.markers:
        wall["references"]["markers"] = scene.wall.markers.model_dump(mode="json")
    header = (
        f"# The demo wall: fixtures/scenes/{DEMO_SCENE}.yaml rendered by scripts/render_fixtures.py.\n"
        "# Reference points: plywood panel corners (wall-plane u, v in m; pixels exact from the truth).\n"
    )
    (demo / "wall.yaml").write_text(header + yaml.safe_dump(wall, sort_keys=False))
    climber = scene.climber.model_dump(mode="json", exclude_none=True)
    (demo / "climber.yaml").write_text(yaml.safe_dump(climber, sort_keys=False))


def main(names: list[str]) -> None:
    paths = sorted(SCENES.glob("*.yaml"))
    if names:
        paths = [p for p in paths if p.stem in names]
    for path in paths:
        render_one(path)


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("names", nargs="*", help="scene names (default: every scene)")
    main(p.parse_args().names)
