"""Contact sheets for labelling a clip's contacts by eye: numbered frames, cropped and zoomed.

Usage::

    python scripts/label_sheet.py CLIP OUT.png --frames 100:160:2 [--crop X0,Y0,X1,Y1] [--width 360]
                                  [--cols 6] [--grid 50]

``--frames A:B:S`` takes frames A, A+S, ... < B (0-based, in display order, as every stage counts
them); ``--crop`` a box in displayed pixels (after the clip's rotation); ``--grid`` draws a faint
pixel grid every so many source pixels, labelled, so that a hold's position can be read off. Each
tile shows its frame index and time. Nothing here looks at any detector output: the sheets are
made from the video alone.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from pipeline.video import iter_frames, probe_video


def _tile(image: np.ndarray, crop: tuple[int, int, int, int] | None, width: int, grid: int, label: str) -> np.ndarray:
    x0, y0, x1, y1 = crop or (0, 0, image.shape[1], image.shape[0])
    part = image[y0:y1, x0:x1].copy()
    scale = width / part.shape[1]
    tile = cv2.resize(part, (width, round(part.shape[0] * scale)), interpolation=cv2.INTER_CUBIC)
    if grid > 0:
        for gx in range((x0 // grid + 1) * grid, x1, grid):
            u = round((gx - x0) * scale)
            cv2.line(tile, (u, 0), (u, tile.shape[0]), (90, 90, 90), 1)
            cv2.putText(tile, str(gx), (u + 2, 10), cv2.FONT_HERSHEY_PLAIN, 0.7, (0, 255, 255), 1)
        for gy in range((y0 // grid + 1) * grid, y1, grid):
            v = round((gy - y0) * scale)
            cv2.line(tile, (0, v), (tile.shape[1], v), (90, 90, 90), 1)
            cv2.putText(tile, str(gy), (2, v - 2), cv2.FONT_HERSHEY_PLAIN, 0.7, (0, 255, 255), 1)
    cv2.rectangle(tile, (0, tile.shape[0] - 22), (tile.shape[1], tile.shape[0]), (0, 0, 0), -1)
    cv2.putText(tile, label, (4, tile.shape[0] - 6), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1)
    return tile


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("clip", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--frames", required=True, help="A:B:S")
    ap.add_argument("--crop", default=None, help="X0,Y0,X1,Y1 in displayed pixels")
    ap.add_argument("--width", type=int, default=360, help="width of one tile, px")
    ap.add_argument("--cols", type=int, default=6)
    ap.add_argument("--grid", type=int, default=0, help="pixel grid spacing in source pixels (0: none)")
    args = ap.parse_args()
    a, b, s = (int(v) for v in args.frames.split(":"))
    wanted = set(range(a, b, s))
    crop = tuple(int(v) for v in args.crop.split(",")) if args.crop else None
    info = probe_video(args.clip)
    tiles = [
        _tile(image, crop, args.width, args.grid, f"f{i}  {t:.3f}s")
        for i, t, image in iter_frames(info, only=wanted)
        if i in wanted
    ]
    if not tiles:
        raise SystemExit(f"label_sheet: no frame of {sorted(wanted)[:3]}... in {args.clip} ({info.frames} frames)")
    h, w = tiles[0].shape[:2]
    rows = -(-len(tiles) // args.cols)
    sheet = np.zeros((rows * h, min(args.cols, len(tiles)) * w, 3), np.uint8)
    for k, tile in enumerate(tiles):
        r, c = divmod(k, args.cols)
        sheet[r * h : r * h + tile.shape[0], c * w : c * w + tile.shape[1]] = tile[:h, :w]
    args.out.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(args.out), sheet)
    print(f"{args.out}: {len(tiles)} frames, {sheet.shape[1]}x{sheet.shape[0]} px")


if __name__ == "__main__":
    main()
