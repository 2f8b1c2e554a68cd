"""Write the bundled demo clip ``fixtures/demo/clip.mp4`` (+ its ``wall.yaml``, ``climber.yaml``), deterministic.

The demo clip is the synthetic ``fixtures/scenes/static_vertical.yaml`` scene (static camera, vertical
wall) rendered by ``pipeline.synth``; this is ``scripts/render_fixtures.py static_vertical``.

Usage: .venv/bin/python scripts/make_demo_clip.py
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from render_fixtures import DEMO_SCENE, SCENES, render_one

if __name__ == "__main__":
    argparse.ArgumentParser(description=__doc__.split("\n")[0]).parse_args()
    render_one(SCENES / f"{DEMO_SCENE}.yaml")
