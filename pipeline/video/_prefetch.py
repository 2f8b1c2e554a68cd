"""Running an iterator ahead in a producer thread, so decoding overlaps the consumer's work.

PyAV (FFmpeg) and onnxruntime release the GIL while they work, so a decoder thread feeding a
small bounded queue lets the next frame decode while the pose models run on the current one.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Iterable, Iterator
from typing import TypeVar

__all__ = ["prefetch"]

T = TypeVar("T")

_DONE = object()  # end-of-stream marker put by the producer
_POLL_S = 0.1  # how often a blocked producer checks whether the consumer has gone


class _Failure:
    """An exception raised in the producer, carried to the consumer."""

    def __init__(self, exc: BaseException) -> None:
        self.exc = exc


def _produce(items: Iterable[T], out: queue.Queue, stop: threading.Event) -> None:
    try:
        for item in items:
            while not stop.is_set():
                try:
                    out.put(item, timeout=_POLL_S)
                    break
                except queue.Full:
                    continue
            if stop.is_set():
                return
        out.put(_DONE)
    except BaseException as exc:  # every producer error is re-raised in the consumer
        out.put(_Failure(exc))
    finally:
        close = getattr(items, "close", None)
        if close is not None:
            close()


def prefetch(items: Iterable[T], depth: int = 2) -> Iterator[T]:
    """Yield the items of ``items`` in order, produced up to ``depth`` ahead by a worker thread.

    ``items`` is iterated (and, if it is a generator, closed) in the worker thread only. An
    exception raised there is re-raised here, at the position of the item that failed. When the
    consumer stops early (``break``, ``close()``, an exception) the worker stops at its next item
    and is joined, so no thread outlives the iteration.

    Parameters
    ----------
    items : any iterable; the worker thread owns it.
    depth : int
        Queue size (>= 1): how many items may wait, decoded, for the consumer.

    Examples
    --------
    >>> list(prefetch(range(5), depth=2))
    [0, 1, 2, 3, 4]
    """
    if not isinstance(depth, int) or depth < 1:
        raise ValueError(f'Parameter "depth" must be an int >= 1, got {depth!r}')
    return _prefetched(items, depth)


def _prefetched(items: Iterable[T], depth: int) -> Iterator[T]:
    """The generator behind :func:`prefetch`; the worker starts at the first ``next``."""
    out: queue.Queue = queue.Queue(maxsize=depth)
    stop = threading.Event()
    worker = threading.Thread(target=_produce, args=(items, out, stop), name="prefetch", daemon=True)
    worker.start()
    try:
        while (item := out.get()) is not _DONE:
            if isinstance(item, _Failure):
                raise item.exc
            yield item
    finally:
        stop.set()
        while worker.is_alive():  # unblock a producer waiting on a full queue, then wait for it
            _drain(out)
            worker.join(timeout=_POLL_S)


def _drain(out: queue.Queue) -> None:
    try:
        while True:
            out.get_nowait()
    except queue.Empty:
        return
