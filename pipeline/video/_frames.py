"""Decoding frames in display order and orientation, with their real timestamps."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import av
import numpy as np

from pipeline.video._probe import VideoInfo

__all__ = ["iter_frames", "read_frame"]


def iter_frames(info: VideoInfo, *, start: int = 0, stop: int | None = None) -> Iterator[tuple[int, float, np.ndarray]]:
    """Yield ``(index, t_s, image)`` for frames ``start <= index < stop``.

    ``image`` is (H, W, 3) uint8 BGR (OpenCV order), already rotated upright per
    ``info.rotation_deg``; ``t_s`` is ``info.timestamps_s[index]``.
    """
    stop = info.frames if stop is None else min(stop, info.frames)
    turns = info.rotation_deg // 90
    with av.open(info.source_path) as container:
        stream = container.streams.video[0]
        stream.thread_type = "AUTO"
        for index, frame in enumerate(container.decode(stream)):
            if index >= stop:
                break
            if index >= start:
                image = frame.to_ndarray(format="bgr24")
                yield index, info.timestamps_s[index], np.ascontiguousarray(np.rot90(image, turns))


def read_frame(info: VideoInfo, index: int) -> np.ndarray:
    """One frame by index (decodes from the start: use :func:`iter_frames` for many)."""
    if not 0 <= index < info.frames:
        raise IndexError(f"frame {index} is outside the clip's 0..{info.frames - 1}")
    for _, _, image in iter_frames(info, start=index, stop=index + 1):
        return image
    raise IndexError(f"frame {index} could not be decoded from {Path(info.source_path).name}")
