"""A frame with a labelled pixel grid, for reading reference-point coordinates off by eye."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from pipeline.errors import InputError
from pipeline.video import probe_video, read_frame

__all__ = ["grid_frame", "pixel_grid_overlay"]


def pixel_grid_overlay(
    image: np.ndarray, *, step_px: int = 10, label_every: int = 5, zoom: float = 2.0,
    crop: tuple[int, int, int, int] | None = None,
) -> np.ndarray:  # fmt: skip
    """The image (H, W, 3) uint8 BGR, optionally cropped to ``crop`` = (x0, y0, x1, y1) px, zoomed by ``zoom``,
    with grid lines every ``step_px`` *source* pixels and every ``label_every``-th line labelled by its
    source pixel coordinate (x along the top, y along the left), so positions can be typed into wall.yaml.

    Raises
    ------
    ValueError
        If ``step_px``, ``label_every`` or ``zoom`` is not positive, or ``crop`` is empty or outside the image.
    """
    if step_px <= 0 or label_every <= 0 or zoom <= 0:
        raise ValueError(f"step_px, label_every and zoom must be positive, got {step_px}, {label_every}, {zoom}")
    x0, y0, x1, y1 = crop or (0, 0, image.shape[1], image.shape[0])
    if not (0 <= x0 < x1 <= image.shape[1] and 0 <= y0 < y1 <= image.shape[0]):
        raise ValueError(f'Parameter "crop" {crop} must lie inside the {image.shape[1]}x{image.shape[0]} image')
    out = cv2.resize(image[y0:y1, x0:x1], None, fx=zoom, fy=zoom, interpolation=cv2.INTER_CUBIC)
    for value in range(-(-x0 // step_px) * step_px, x1, step_px):
        _line(out, value, (value - x0 + 0.5) * zoom - 0.5, value % (step_px * label_every) == 0, vertical=True)
    for value in range(-(-y0 // step_px) * step_px, y1, step_px):
        _line(out, value, (value - y0 + 0.5) * zoom - 0.5, value % (step_px * label_every) == 0, vertical=False)
    return out


def _line(out: np.ndarray, value: int, at: float, major: bool, *, vertical: bool) -> None:
    """One grid line through the centre of source pixel ``value`` (at output coordinate ``at``)."""
    h, w = out.shape[:2]
    colour = (0, 255, 255) if major else (200, 200, 200)
    p = round(at)
    ends = ((p, 0), (p, h - 1)) if vertical else ((0, p), (w - 1, p))
    overlay = out.copy()
    cv2.line(overlay, *ends, colour, 1)
    cv2.addWeighted(overlay, 0.8 if major else 0.35, out, 0.2 if major else 0.65, 0, dst=out)
    if major:
        org = (p + 2, 12) if vertical else (2, p - 3)
        cv2.putText(out, str(value), org, cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(out, str(value), org, cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 255, 255), 1, cv2.LINE_AA)


def grid_frame(
    video: Path, at_s: float, *, step_px: int = 10, zoom: float = 2.0, crop: tuple[int, int, int, int] | None = None,
) -> tuple[np.ndarray, int, float]:  # fmt: skip
    """The upright frame of ``video`` nearest ``at_s`` seconds with a pixel-grid overlay.

    Returns the image (h, w, 3) uint8 BGR, the frame index and its time (s), for ``pixels:`` keys
    of wall.yaml (the index, or the time as ``"<t>s"``).

    Raises
    ------
    InputError
        If the video cannot be read, or ``at_s`` is outside the clip.
    """
    info = probe_video(Path(video))
    times = np.asarray(info.timestamps_s)
    if not -1e-6 <= at_s <= times[-1] + 1e-3:
        raise InputError(f"{video}: --at {at_s} s is outside the clip (0 to {times[-1]:.3f} s)")
    index = int(np.argmin(np.abs(times - at_s)))
    return (
        pixel_grid_overlay(read_frame(info, index), step_px=step_px, zoom=zoom, crop=crop),
        index,
        float(times[index]),
    )
