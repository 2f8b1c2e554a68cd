"""Byte-reproducible writers: NPZ (fixed zip timestamps, no pickles), JSON, H.264 MP4 (one thread)."""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Iterable, Mapping
from fractions import Fraction
from pathlib import Path

import av
import numpy as np

__all__ = ["write_json", "write_mp4", "write_npz"]

_EPOCH = (1980, 1, 1, 0, 0, 0)


def write_npz(path: Path, arrays: Mapping[str, np.ndarray]) -> None:
    """Write ``arrays`` as an uncompressed-header, deflated NPZ whose bytes depend only on the data.

    ``np.savez`` stamps the current time into the zip; this writes a fixed date instead. Readable
    with ``np.load(path, allow_pickle=False)``; object arrays are refused.
    """
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        for name, value in arrays.items():
            array = np.asarray(value)
            if array.dtype == object:
                raise TypeError(f"write_npz: array {name!r} has dtype object; use numbers or fixed-width strings")
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.ascontiguousarray(array), allow_pickle=False)
            info = zipfile.ZipInfo(f"{name}.npy", date_time=_EPOCH)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            zf.writestr(info, buf.getvalue())


def write_json(path: Path, value: object) -> None:
    """Pretty JSON (2-space indent, UTF-8, trailing newline)."""
    Path(path).write_text(json.dumps(value, indent=2, ensure_ascii=False) + "\n")


def write_mp4(path: Path, frames: Iterable[np.ndarray], *, fps: int, crf: int, preset: str) -> int:
    """Encode BGR frames (h, w, 3) uint8 to H.264 (yuv420p); returns the count.

    Bit-exact: one x264 thread and no macroblock tree (x264's mbtree code reads uninitialised heap
    memory, so the same frames gave different files depending on the process's allocation history).
    """
    count = 0
    with av.open(str(path), "w", format="mp4") as container:
        stream = None
        for image in frames:
            if stream is None:
                stream = container.add_stream("libx264", rate=Fraction(fps))
                stream.width, stream.height, stream.pix_fmt = image.shape[1], image.shape[0], "yuv420p"
                stream.codec_context.thread_count = 1
                stream.options = {"crf": str(crf), "preset": preset, "threads": "1", "x264-params": "mbtree=0"}
            container.mux(stream.encode(av.VideoFrame.from_ndarray(image, format="bgr24")))
            count += 1
        if stream is not None:
            container.mux(stream.encode())
    return count
