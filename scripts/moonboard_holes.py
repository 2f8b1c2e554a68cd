"""Sub-pixel positions of the MoonBoard clip's small grid holes (the held-out truth of tests/wall/test_moonboard.py).

How ``fixtures/walls/moonboard_bluebird_holes.csv`` was made: the camera is static (phase correlation
between frames < 0.1 px), so the median of every 6th frame is a climber-free image of the board. Seeds:
the hand-typed reference points of ``fixtures/walls/moonboard_bluebird.yaml`` (read off
``climbtime wall frame`` style pixel-grid crops). Then, repeatedly: fit a homography to the holes found
so far, predict every hole of the 11 x 18 lattice, and snap each prediction to the darkest black-hat
blob within 3 px (sub-pixel centroid), keeping those within 2.5 px. Only rows 6-18 are kept (below,
the board's painted text makes dark blobs that are not holes). The result was checked by eye on an
overlay. Usage: .venv/bin/python scripts/moonboard_holes.py CLIP OUT.csv
"""

from __future__ import annotations

import argparse
from pathlib import Path

import av
import cv2
import numpy as np

from pipeline.config import load_yaml
from pipeline.wall import WallConfig, apply_homography, fit_homography, hole_uv
from pipeline.wall._references import point_references

WALL_YAML = Path(__file__).resolve().parents[1] / "fixtures" / "walls" / "moonboard_bluebird.yaml"


def median_background(clip: Path, every: int = 6) -> np.ndarray:
    with av.open(str(clip)) as container:
        frames = [f.to_ndarray(format="bgr24") for i, f in enumerate(container.decode(video=0)) if i % every == 0]
    return np.median(np.stack(frames), axis=0).astype(np.uint8)


def snap(blackhat: np.ndarray, p: np.ndarray, r: int = 3) -> np.ndarray | None:
    x, y = round(float(p[0])), round(float(p[1]))
    h, w = blackhat.shape
    if not (r + 2 <= x < w - r - 2 and r + 2 <= y < h - r - 2):
        return None
    win = blackhat[y - r : y + r + 1, x - r : x + r + 1]
    iy, ix = np.unravel_index(np.argmax(win), win.shape)
    if win.max() < 15 or not (1 <= ix < 2 * r and 1 <= iy < 2 * r):
        return None
    cx, cy = x - r + ix, y - r + iy
    patch = blackhat[cy - 2 : cy + 3, cx - 2 : cx + 3]
    patch = np.clip(patch - patch.min(), 0, None)
    yy, xx = np.mgrid[-2:3, -2:3]
    return np.array([cx + (patch * xx).sum() / patch.sum(), cy + (patch * yy).sum() / patch.sum()])


def main(clip: Path, out: Path) -> None:
    config = load_yaml(WALL_YAML, WallConfig)
    gray = cv2.cvtColor(median_background(clip), cv2.COLOR_BGR2GRAY).astype(np.float32)
    blackhat = cv2.morphologyEx(gray, cv2.MORPH_BLACKHAT, cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (7, 7)))
    names = [f"{c}{r}" for c in config.grid.columns for r in range(6, config.grid.rows + 1)]
    offset = np.asarray(config.references.points[0].offset_uv_m)
    uv = {n: hole_uv(config.grid, n) + offset for n in names}
    px, wall = point_references(config, [0.0])[0]
    for _ in range(6):
        image_H_wall = np.linalg.inv(fit_homography(px, wall, ransac_px=1.5).H)
        found = {n: snap(blackhat, apply_homography(image_H_wall, uv[n][None])[0]) for n in names}
        found = {n: q for n, q in found.items() if q is not None
                 and np.linalg.norm(q - apply_homography(image_H_wall, uv[n][None])[0]) < 2.5}  # fmt: skip
        px, wall = np.array(list(found.values())), np.array([uv[n] for n in found])
    lines = ["hole,x_px,y_px"] + [f"{n},{q[0]:.2f},{q[1]:.2f}" for n, q in sorted(found.items())]
    out.write_text("\n".join(lines) + "\n")
    print(f"{len(found)} holes -> {out}")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("clip", type=Path)
    p.add_argument("out", type=Path)
    a = p.parse_args()
    main(a.clip, a.out)
