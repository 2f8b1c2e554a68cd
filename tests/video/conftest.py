"""Clips written with PyAV by the tests themselves: constant and variable frame rate, rotated."""

from __future__ import annotations

from fractions import Fraction
from pathlib import Path

import av
import numpy as np
import pytest


def write_clip(path: Path, times_s: list[float], *, size=(64, 48), rotation: int | None = None) -> Path:
    """Write an H.264 clip whose frame k is shown at ``times_s[k]`` (ms time base)."""
    width, height = size
    with av.open(str(path), "w") as container:
        stream = container.add_stream("libx264", rate=Fraction(30))
        stream.width, stream.height, stream.pix_fmt = width, height, "yuv420p"
        stream.codec_context.time_base = Fraction(1, 1000)
        if rotation is not None:
            stream.set_display_rotation(rotation)
        for k, t in enumerate(times_s):
            image = np.zeros((height, width, 3), np.uint8)
            image[:8, :8] = 255  # a white corner marks the top-left of the coded frame
            image[..., 1] = k % 256
            frame = av.VideoFrame.from_ndarray(image, format="rgb24")
            frame.pts, frame.time_base = round(t * 1000), Fraction(1, 1000)
            container.mux(stream.encode(frame))
        container.mux(stream.encode())
    return path


@pytest.fixture()
def clip_factory(tmp_path: Path):
    def make(name: str, times_s: list[float], **kwargs) -> Path:
        return write_clip(tmp_path / name, times_s, **kwargs)

    return make
