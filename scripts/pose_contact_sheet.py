"""Draw a pose2d result on a few frames of its clip, as one PNG, to check by eye.

Usage::

    python scripts/pose_contact_sheet.py CLIP POSE2D_NPZ OUT.png [--frames 8] [--width 320]

Green dots: landmarks with visibility >= 0.5, red: below (flagged); yellow circles: limb end
points (RF, LF, RH, LH labelled); blue: the region of interest the landmark model looked at.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import numpy as np

from pipeline.pose2d import LIMB_NAMES
from pipeline.video import iter_frames, probe_video

_BONES = ((11, 12), (11, 13), (13, 15), (12, 14), (14, 16), (11, 23), (12, 24), (23, 24), (23, 25), (25, 27),
          (24, 26), (26, 28), (27, 29), (29, 31), (27, 31), (28, 30), (30, 32), (28, 32))  # fmt: skip


def draw(image: np.ndarray, lm: np.ndarray, limbs: np.ndarray, roi: np.ndarray) -> np.ndarray:
    """One annotated copy of a BGR frame."""
    out = image.copy()
    if np.isnan(lm[0, 0]):
        cv2.putText(out, "not detected", (10, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (0, 0, 255), 2)
        return out
    box = cv2.boxPoints(((roi[0], roi[1]), (roi[2], roi[3]), np.degrees(roi[4])))
    cv2.polylines(out, [box.astype(np.int32)], True, (255, 0, 0), 2)
    for a, b in _BONES:
        cv2.line(out, tuple(lm[a, :2].astype(int)), tuple(lm[b, :2].astype(int)), (255, 255, 255), 1)
    for x, y, c in lm:
        cv2.circle(out, (int(x), int(y)), 3, (0, 255, 0) if c >= 0.5 else (0, 0, 255), -1)
    for (x, y, _), name in zip(limbs, LIMB_NAMES, strict=True):
        cv2.circle(out, (int(x), int(y)), 7, (0, 255, 255), 2)
        cv2.putText(out, name, (int(x) + 8, int(y)), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 255, 255), 1)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("clip", type=Path)
    ap.add_argument("npz", type=Path)
    ap.add_argument("out", type=Path)
    ap.add_argument("--frames", type=int, default=8)
    ap.add_argument("--width", type=int, default=320)
    args = ap.parse_args()
    info = probe_video(args.clip)
    data = np.load(args.npz, allow_pickle=False)
    picks = set(np.linspace(0, info.frames - 1, args.frames).round().astype(int).tolist())
    tiles = []
    for i, _, image in iter_frames(info):
        if i in picks:
            tile = draw(image, data["landmarks"][i], data["limbs"][i], data["roi"][i])
            cv2.putText(tile, f"frame {i}", (10, image.shape[0] - 15), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (255, 255, 0), 2)
            tiles.append(cv2.resize(tile, (args.width, round(args.width * image.shape[0] / image.shape[1]))))
    cv2.imwrite(str(args.out), np.hstack(tiles))


if __name__ == "__main__":
    main()
