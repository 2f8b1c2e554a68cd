"""Probing a clip with PyAV: frame count, real per-frame timestamps, rate, size, rotation, codec."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import av
import numpy as np

from pipeline.errors import InputError

__all__ = ["VideoInfo", "probe_video"]

# A clip whose frame intervals vary by more than this fraction of their median is flagged as
# variable frame rate (phones do this; the stages then use timestamps, never index / fps).
_VFR_TOLERANCE = 0.01


@dataclass(frozen=True)
class VideoInfo:
    """What the ``video`` stage knows about a clip.

    ``timestamps_s`` (N,) are presentation times in seconds from the first frame, in display
    order. ``width``/``height`` are the *displayed* size, after applying ``rotation_deg``
    (counter-clockwise rotation to apply to decoded frames, a multiple of 90).
    """

    source_path: str
    container: str
    codec: str
    coded_width: int
    coded_height: int
    width: int
    height: int
    rotation_deg: int
    fps_nominal: float
    fps_measured: float
    variable_frame_rate: bool
    frames: int
    duration_s: float
    timestamps_s: tuple[float, ...]

    def to_json(self) -> dict:
        data = asdict(self)
        data["timestamps_s"] = list(self.timestamps_s)
        return data


def probe_video(path: Path, *, apply_rotation: bool = True) -> VideoInfo:
    """Read a clip's container and packets (no decoding but the first frame) into a VideoInfo.

    Raises
    ------
    InputError
        If the file is missing, empty, unreadable, has no video stream or no frames.
    """
    path = Path(path)
    _check_file(path)
    try:
        with av.open(str(path)) as container:
            return _probe_open(container, path, apply_rotation)
    except av.error.FFmpegError as exc:
        raise InputError(f"{path}: not a readable video ({exc}); check the file or re-export it") from exc


def _check_file(path: Path) -> None:
    if not path.is_file():
        raise InputError(f"{path}: video file not found; check the path")
    if path.stat().st_size == 0:
        raise InputError(f"{path}: the file is empty; copy the clip again")


def _probe_open(container: av.container.InputContainer, path: Path, apply_rotation: bool) -> VideoInfo:
    if not container.streams.video:
        raise InputError(f"{path}: the file has no video stream; give a video clip")
    stream = container.streams.video[0]
    # Packets flagged discard (e.g. trimmed by an edit list) decode to no displayed frame.
    pts = np.array(sorted(p.pts for p in container.demux(stream) if p.pts is not None and not p.is_discard), float)
    if pts.size == 0:
        raise InputError(f"{path}: the video stream holds no frames; the clip is empty or truncated")
    _check_is_a_clip(path, container, stream, pts.size)
    container.seek(0)
    rotation = _rotation(container, stream) if apply_rotation else 0
    t = (pts - pts[0]) * float(stream.time_base)
    return _info(path, container, stream, t, rotation)


#: FFmpeg demuxers that turn files that are not videos into frames: text (tty), still images.
_NOT_VIDEO_FORMATS = ("tty", "image2", "png_pipe", "jpeg_pipe", "bmp_pipe", "webp_pipe", "gif", "tiff_pipe",
                      "ppm_pipe", "pgm_pipe", "svg_pipe", "bin", "ansi")  # fmt: skip
#: Codecs of still images and text renderings, not of a filmed clip.
_NOT_VIDEO_CODECS = ("ansi", "bintext", "xbin", "idf", "png", "bmp", "tiff", "gif", "webp", "ppm", "pgm", "svg")
#: A clip needs this many frames (a move is at least two) and this many pixels on each side.
MIN_FRAMES, MIN_SIDE_PX = 2, 32


def _check_is_a_clip(path: Path, container, stream, n_frames: int) -> None:
    """A filmed clip, not a text file or an image FFmpeg can also decode."""
    fmt, codec = container.format.name, stream.codec_context.name
    if set(fmt.split(",")) & set(_NOT_VIDEO_FORMATS) or codec in _NOT_VIDEO_CODECS:
        raise InputError(f"{path}: not a video clip (FFmpeg reads it as {fmt!r} / {codec!r}: a text file or an "
                         "image); give the climbing clip (mp4, mov, mkv, ...)")  # fmt: skip
    if n_frames < MIN_FRAMES:
        raise InputError(f"{path}: the clip has {n_frames} frame(s); a climb needs a video of at least "
                         f"{MIN_FRAMES} frames (a still photo is not enough)")  # fmt: skip
    w, h = stream.codec_context.width, stream.codec_context.height
    if min(w, h) < MIN_SIDE_PX:
        raise InputError(f"{path}: the video is {w}x{h} px; at least {MIN_SIDE_PX} px on each side are needed "
                         "to see the climber")  # fmt: skip


def _rotation(container: av.container.InputContainer, stream: av.video.stream.VideoStream) -> int:
    frame = next(container.decode(stream), None)
    angle = float(getattr(frame, "rotation", 0) or 0) if frame is not None else 0.0
    return round(angle / 90.0) % 4 * 90


def _info(path: Path, container, stream, t: np.ndarray, rotation: int) -> VideoInfo:
    w, h = stream.codec_context.width, stream.codec_context.height
    dt = np.diff(t)
    span = float(t[-1]) if t.size > 1 else 0.0
    nominal = float(stream.average_rate or stream.guessed_rate or 0.0)
    measured = (t.size - 1) / span if span > 0 else nominal
    vfr = bool(dt.size > 1 and np.max(np.abs(dt - np.median(dt))) > _VFR_TOLERANCE * np.median(dt))
    swap = rotation in (90, 270)
    return VideoInfo(
        source_path=str(path.resolve()),
        container=container.format.name,
        codec=stream.codec_context.name,
        coded_width=w,
        coded_height=h,
        width=h if swap else w,
        height=w if swap else h,
        rotation_deg=rotation,
        fps_nominal=nominal,
        fps_measured=float(measured),
        variable_frame_rate=vfr,
        frames=int(t.size),
        duration_s=span + (float(np.median(dt)) if dt.size else 0.0),
        timestamps_s=tuple(float(x) for x in t),
    )
