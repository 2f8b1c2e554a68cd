"""Benchmark the synthetic-world renderer at 720p: frames per second, rendering + H.264 encoding.

Usage: .venv/bin/python scripts/bench_render.py [--frames 50]
Prints one JSON object: fps per camera motion (static tripod, panning with handheld shake), end to end
(wall, holds, climber, noise, encode, truth), and the render-only rate of the static camera.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path

import numpy as np

from pipeline.synth import Scene, render_scene
from pipeline.synth._api import build_world
from pipeline.synth._figure import make_figure
from pipeline.synth._render import make_renderer, render_frame

ROOT = Path(__file__).resolve().parents[1]


def _scene(motion: str, frames: int) -> Scene:
    return Scene.model_validate({
        "name": f"bench_{motion}", "seed": 1,
        "holds": {"route": str(ROOT / "fixtures/routes/vertical_44.yaml"), "extra": 20},
        "motion": {"source": "test", "duration_s": frames / 25},
        "camera": {"motion": motion, "position_m": [0.8, 1.4, 4.5],
                   "shake": {"rotation_deg": 0.4 if motion == "pan" else 0.0}},
        "video": {"width": 1280, "height": 720, "fps": 25, "preset": "veryfast"},
    })  # fmt: skip


def _end_to_end(scene: Scene) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        result = render_scene(scene, Path(tmp))
        return result.n_frames / (time.perf_counter() - start)


def _render_only(scene: Scene) -> float:
    world = build_world(scene)
    cam = world.cameras[0]
    r = make_renderer(world.look, make_figure(world.body, scene.appearance), scene.render, cam.K, cam.dist, cam.size)
    start = time.perf_counter()
    for k, q in enumerate(world.motion.q):
        render_frame(r, world.cameras[k], [q], np.random.default_rng(k))
    return len(world.motion.q) / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=50)
    frames = parser.parse_args().frames
    out = {
        "resolution": "1280x720",
        "frames": frames,
        "fps_static_end_to_end": round(_end_to_end(_scene("static", frames)), 2),
        "fps_pan_shake_end_to_end": round(_end_to_end(_scene("pan", frames)), 2),
        "fps_static_render_only": round(_render_only(_scene("static", frames)), 2),
    }
    print(json.dumps(out))


if __name__ == "__main__":
    main()
