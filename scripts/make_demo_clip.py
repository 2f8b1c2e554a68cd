"""Write the bundled demo clip ``fixtures/demo/clip.mp4`` (deterministic).

Until the synthetic-world renderer lands (issue 5) this is a static-camera view of a textured
plywood wall with coloured holds and no climber; it exercises the video stage only.

Usage: .venv/bin/python scripts/make_demo_clip.py [OUT.mp4]
"""

from __future__ import annotations

import sys
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np

WIDTH, HEIGHT, FPS, SECONDS = 640, 360, 25, 3


def wall_image(rng: np.random.Generator) -> np.ndarray:
    grain = cv2.GaussianBlur(rng.normal(0, 1, (HEIGHT, WIDTH)).astype(np.float32), (0, 0), sigmaX=9, sigmaY=1.5)
    base = np.clip(150 + 40 * grain / grain.std(), 0, 255)
    img = np.dstack([base * 0.75, base * 0.9, base]).astype(np.uint8)
    for x in range(0, WIDTH, 160):
        cv2.line(img, (x, 0), (x, HEIGHT), (60, 70, 80), 2)
    for y in range(0, HEIGHT, 160):
        cv2.line(img, (0, y), (WIDTH, y), (60, 70, 80), 2)
    for _ in range(14):
        centre = (int(rng.integers(20, WIDTH - 20)), int(rng.integers(20, HEIGHT - 20)))
        colour = tuple(int(c) for c in rng.integers(0, 255, 3))
        cv2.ellipse(img, centre, (int(rng.integers(6, 14)), int(rng.integers(5, 10))), 0, 0, 360, colour, -1)
    return img


def main(out: Path) -> None:
    image = wall_image(np.random.default_rng(7))
    with av.open(str(out), "w") as container:
        stream = container.add_stream("libx264", rate=Fraction(FPS))
        stream.width, stream.height, stream.pix_fmt = WIDTH, HEIGHT, "yuv420p"
        stream.options = {"crf": "28", "threads": "1"}
        for index in range(FPS * SECONDS):
            frame = av.VideoFrame.from_ndarray(np.roll(image, index // 25, axis=0), format="bgr24")
            container.mux(stream.encode(frame))
        container.mux(stream.encode())


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parents[1] / "fixtures/demo/clip.mp4")
