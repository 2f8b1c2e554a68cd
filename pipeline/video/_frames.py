"""Decoding frames in display order and orientation, with their real timestamps."""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import av
import cv2
import numpy as np

from pipeline.video._prefetch import prefetch as _prefetch
from pipeline.video._probe import VideoInfo

__all__ = ["FrameReader", "codec_threads", "frame_reader", "iter_frames", "read_frame"]

#: A clip's frames ``(index, t_s, image)`` in order, at least the indices asked for.
FrameReader = Callable[[Collection[int]], Iterable[tuple[int, float, np.ndarray]]]


#: Codec threads of a decode that asks for none in particular (0: FFmpeg's choice, about one per
#: core); a process given a share of the cores (a batch worker) lowers it with :func:`codec_threads`.
_default_codec_threads = 0


@contextmanager
def codec_threads(threads: int) -> Iterator[None]:
    """Decode with at most ``threads`` FFmpeg codec threads (in this process) where a caller asks for
    FFmpeg's choice; the frames are the same whatever the count."""
    global _default_codec_threads
    previous, _default_codec_threads = _default_codec_threads, max(1, int(threads))
    try:
        yield
    finally:
        _default_codec_threads = previous


def _decoded(info: VideoInfo, start: int, stop: int | None, threads: int) -> Iterator[tuple[int, av.VideoFrame]]:
    """``(index, frame)`` for ``start <= index < stop``, decoded with ``threads`` codec threads (0: FFmpeg's
    choice, or the :func:`codec_threads` budget)."""
    stop = info.frames if stop is None else min(stop, info.frames)
    with av.open(info.source_path) as container:
        stream = container.streams.video[0]
        stream.thread_type = "AUTO"
        stream.codec_context.thread_count = threads or _default_codec_threads
        for index, frame in enumerate(container.decode(stream)):
            if index >= stop:
                break
            if index >= start:
                yield index, frame


def _ahead(items: Iterator, prefetch: int) -> Iterator:
    if not isinstance(prefetch, int) or prefetch < 0:
        raise ValueError(f'Parameter "prefetch" must be an int >= 0, got {prefetch!r}')
    return _prefetch(items, prefetch) if prefetch else items


#: cv2.rotate codes of np.rot90(image, k) (counter-clockwise quarter turns) for k = 0..3.
_TURNS = (None, cv2.ROTATE_90_COUNTERCLOCKWISE, cv2.ROTATE_180, cv2.ROTATE_90_CLOCKWISE)


def _upright(
    info: VideoInfo, items: Iterator[tuple[int, av.VideoFrame]], copy: bool, only: frozenset[int] | None = None
) -> Iterator[tuple[int, float, np.ndarray]]:
    turn = _TURNS[info.rotation_deg // 90 % 4]
    for index, frame in items:
        if only is not None and index not in only:
            continue
        image = frame.to_ndarray(format="bgr24")
        if turn is not None:  # the same pixels as np.rot90, ~10x faster than numpy's strided copy
            yield index, info.timestamps_s[index], cv2.rotate(image, turn)
        else:
            yield index, info.timestamps_s[index], np.ascontiguousarray(image) if copy else image


def iter_frames(
    info: VideoInfo,
    *,
    start: int = 0,
    stop: int | None = None,
    prefetch: int = 0,
    threads: int = 0,
    copy: bool = True,
    only: Collection[int] | None = None,
) -> Iterator[tuple[int, float, np.ndarray]]:
    """Yield ``(index, t_s, image)`` for frames ``start <= index < stop`` (and in ``only``, if given).

    ``image`` is (H, W, 3) uint8 BGR (OpenCV order), already rotated upright per
    ``info.rotation_deg``, C-contiguous; ``t_s`` is ``info.timestamps_s[index]``.

    Parameters
    ----------
    prefetch : int
        > 0: decode, convert and rotate in a producer thread, up to that many frames ahead of
        the consumer (see :func:`~pipeline.video.prefetch`); the frames are the same.
    threads : int
        FFmpeg's codec thread count (0: its own choice, about one per core).
    copy : bool
        False: a frame that needs no rotation comes as swscale's own array, rows padded (a
        strided view, same pixels), instead of a contiguous copy: enough for OpenCV, which
        takes strided rows, and ~2 ms less per 1080p frame.
    only : collection of int
        The frames wanted: the others are decoded (a video decodes in order) but not converted to
        BGR or yielded, and decoding stops after the last one (conversion and copy are more than
        half of the cost of a 1080p frame).
    """
    if only is not None:
        only = frozenset(int(k) for k in only)
        stop = min(info.frames if stop is None else stop, max(only, default=-1) + 1)
    return _ahead(_upright(info, _decoded(info, start, stop, threads), copy, only), prefetch)


def frame_reader(info: VideoInfo, **options: int | bool) -> FrameReader:
    """A :data:`FrameReader` of ``info``'s clip: ``iter_frames(info, only=needed, **options)``."""
    return lambda needed: iter_frames(info, only=needed, **options)


def read_frame(info: VideoInfo, index: int) -> np.ndarray:
    """One frame by index (decodes from the start: use :func:`iter_frames` for many)."""
    if not 0 <= index < info.frames:
        raise IndexError(f"frame {index} is outside the clip's 0..{info.frames - 1}")
    for _, _, image in iter_frames(info, start=index, stop=index + 1):
        return image
    raise IndexError(f"frame {index} could not be decoded from {Path(info.source_path).name}")
