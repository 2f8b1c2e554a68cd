"""``climbtime render``: a synthetic clip and its ground truth from a scene file (parses, then delegates)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from pipeline.cli._console import console

__all__ = ["render"]


def render(
    scene: Annotated[Path, typer.Argument(help="scene.yaml (see fixtures/scenes/README.md).")],
    out: Annotated[Path, typer.Option("--out", help="Output folder (created if needed).")],
    seed: Annotated[Optional[int], typer.Option(help="Override the scene's seed.")] = None,
) -> None:
    """Render SCENE into OUT: clip.mp4, truth.npz, truth.json (and sweep/ photos if the scene has a sweep)."""
    from pipeline.synth import load_scene, render_scene

    spec = load_scene(scene)
    if seed is not None:
        spec = spec.model_copy(update={"seed": seed})
    result = render_scene(spec, out)
    sweep = f", {len(result.sweep)} sweep photos" if result.sweep else ""
    console.print(f"{result.n_frames} frames{sweep} -> {out}")
