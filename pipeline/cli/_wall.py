"""``climbtime wall ...``: helpers for giving the wall stage its references. Parse and delegate only."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from pipeline.cli._console import console
from pipeline.errors import InputError

__all__ = ["frame", "sfm", "wall_app"]

wall_app = typer.Typer(help="Wall helpers: read reference points off a frame.", no_args_is_help=True)


@wall_app.command("frame")
def frame(
    video: Annotated[Path, typer.Argument(help="The climbing clip.")],
    at: Annotated[float, typer.Option("--at", help="Time in the clip, seconds (the nearest frame is taken).")],
    out: Annotated[Path, typer.Option("--out", help="PNG to write.")] = Path("wall_frame.png"),
    step: Annotated[int, typer.Option(help="Grid spacing, source pixels.")] = 10,
    zoom: Annotated[float, typer.Option(help="Upscaling of the image.")] = 2.0,
    crop: Annotated[Optional[str], typer.Option(help="x0,y0,x1,y1 region in source pixels.")] = None,
) -> None:
    """Write the frame at --at with a labelled pixel grid, to read reference points off for wall.yaml."""
    from pipeline.wall import grid_frame

    box = _parse_crop(crop)
    image, index, t_s = grid_frame(video, at, step_px=step, zoom=zoom, crop=box)
    import cv2

    if not cv2.imwrite(str(out), image):
        raise InputError(f"{out}: could not write the PNG; check the folder exists and is writable")
    console.print(
        f"frame {index} (t = {t_s:.3f} s) -> {out}; in wall.yaml use pixels: {{{index}: [x, y]}}", markup=False
    )


def _parse_crop(crop: str | None) -> tuple[int, int, int, int] | None:
    if crop is None:
        return None
    parts = crop.split(",")
    if len(parts) != 4 or not all(p.strip().lstrip("-").isdigit() for p in parts):
        raise InputError(f"--crop {crop!r}: expected four integers x0,y0,x1,y1")
    x0, y0, x1, y1 = (int(p) for p in parts)
    return x0, y0, x1, y1


@wall_app.command("sfm")
def sfm(
    source: Annotated[Path, typer.Argument(help="A folder of wall photos, or a video of the wall.")],
    out: Annotated[Path, typer.Option("--out", help="Output folder (wall.json, points.ply, cameras.npz).")],
    wall: Annotated[Optional[Path], typer.Option(help="wall.yaml whose `sfm` section is used.")] = None,
    clip: Annotated[Optional[Path], typer.Option(help="Climbing clip to register to the model (mapping.npz).")] = None,
) -> None:
    """Reconstruct a non-planar wall (pycolmap + open3d, the SfM extra: pip install 'climbtime\\[sfm]'): faces,
    holds with normals, PLY point cloud."""
    from pipeline.config import load_yaml
    from pipeline.wall import WallConfig, run_sfm

    config = load_yaml(wall, WallConfig).sfm if wall else WallConfig().sfm
    meta = run_sfm(source, out, config, clip=clip)
    console.print(
        f"{len(meta['planes'])} face(s), {len(meta['holds'])} hold(s), {meta['points']['count']} points -> {out}"
    )
    if meta["note"]:
        console.print(f"[yellow]{meta['note']}[/]")
