"""Frames of a textured limb moving over a textured wall along a given path, for the tracking tests."""

from __future__ import annotations

import cv2
import numpy as np

FPS, SIZE, PX_PER_M = 25.0, (320, 240), 100.0  # 1 cm per pixel, as a 640 x 360 clip of a 6 m wide wall


def texture(shape: tuple[int, int], seed: int, sigma: float) -> np.ndarray:
    noise = np.random.default_rng(seed).uniform(0, 255, shape).astype(np.float32)
    return cv2.GaussianBlur(noise, (0, 0), sigma)


def limb_frames(centre: np.ndarray) -> list[np.ndarray]:
    """BGR frames of a textured 18 px disc at ``centre`` (N, 2) px over a textured wall."""
    wall, limb = texture(SIZE[::-1], 1, 1.5), texture((64, 64), 2, 1.2) * 0.5 + 100
    disc = np.float32(np.hypot(*np.mgrid[-32:32, -32:32]) < 9)
    frames = []
    for c in centre:
        shift = np.float32([[1, 0, c[0] - 32], [0, 1, c[1] - 32]])  # sub-pixel placement by warping
        moved = cv2.warpAffine(limb, shift, SIZE, flags=cv2.INTER_CUBIC)
        mask = cv2.warpAffine(disc, shift, SIZE, flags=cv2.INTER_LINEAR)
        frames.append(cv2.cvtColor(np.clip(wall * (1 - mask) + moved * mask, 0, 255).astype(np.uint8),
                                   cv2.COLOR_GRAY2BGR))  # fmt: skip
    return frames


def wall_from_image(n: int) -> np.ndarray:
    """image -> wall plane (m), y up: the same for every frame (a static camera)."""
    return np.repeat(np.array([[1 / PX_PER_M, 0, 0], [0, -1 / PX_PER_M, SIZE[1] / PX_PER_M], [0, 0, 1]])[None], n, 0)


def frame_reader(items: list[tuple[int, float, np.ndarray]]):
    """A ``FrameReader`` over ``items`` ``(index, t, image)``: only the frames asked for, in order."""
    return lambda needed: (item for item in items if item[0] in set(needed))
