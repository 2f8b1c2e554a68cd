"""The producer-thread iterator: same items in order, errors carried over, no thread left behind."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from pipeline.video import frame_reader, iter_frames, prefetch, probe_video


def _alive_prefetch_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name == "prefetch" and t.is_alive()]


@pytest.mark.parametrize("depth", [1, 2, 5])
def test_yields_every_item_in_order(depth):
    assert list(prefetch(range(50), depth)) == list(range(50))
    assert list(prefetch([], depth)) == []
    assert not _alive_prefetch_threads()


def test_items_are_produced_in_another_thread():
    def names():
        for _ in range(3):
            yield threading.current_thread().name

    assert list(prefetch(names())) == ["prefetch"] * 3


def test_producer_error_is_raised_where_it_happened():
    def failing():
        yield 1
        yield 2
        raise OSError("disk gone at item 3")

    got = []
    with pytest.raises(OSError, match="disk gone at item 3"):
        for item in prefetch(failing(), 4):
            got.append(item)
    assert got == [1, 2]
    assert not _alive_prefetch_threads()


def test_consumer_stopping_early_stops_and_closes_the_producer():
    closed = threading.Event()

    def endless():
        try:
            k = 0
            while True:
                yield k
                k += 1
        finally:
            closed.set()

    items = prefetch(endless(), 2)
    assert [next(items) for _ in range(3)] == [0, 1, 2]
    items.close()
    assert closed.wait(2.0)
    assert not _alive_prefetch_threads()


def test_consumer_error_stops_the_producer():
    with pytest.raises(RuntimeError, match="consumer failed"):
        for item in prefetch(iter(range(10**9)), 3):
            if item == 5:
                raise RuntimeError("consumer failed")
    assert not _alive_prefetch_threads()


@pytest.mark.parametrize("depth", [0, -1, 1.5, "2"])
def test_bad_depth_is_refused(depth):
    with pytest.raises(ValueError, match='"depth" must be an int >= 1'):
        prefetch(range(3), depth)


def test_iter_frames_prefetched_equals_plain_on_vfr_rotated_clip(clip_factory):
    times = [0.0, 0.033, 0.083, 0.1, 0.2, 0.233]
    info = probe_video(clip_factory("vfr_rot.mp4", times, rotation=90))
    plain = list(iter_frames(info, start=1))
    ahead = list(iter_frames(info, start=1, prefetch=2, threads=1))
    expected = list(zip(range(1, 6), info.timestamps_s[1:], strict=True))
    assert [(i, t) for i, t, _ in ahead] == [(i, t) for i, t, _ in plain] == expected
    assert all(np.array_equal(a, b) for (_, _, a), (_, _, b) in zip(plain, ahead, strict=True))
    assert ahead[0][2].shape == (info.height, info.width, 3) and ahead[0][2].flags.c_contiguous
    assert not _alive_prefetch_threads()


def test_bad_prefetch_is_refused(clip_factory):
    info = probe_video(clip_factory("cfr.mp4", [0.0, 0.04]))
    with pytest.raises(ValueError, match='"prefetch" must be an int >= 0'):
        iter_frames(info, prefetch=-1)
    with pytest.raises(ValueError, match='"prefetch" must be an int >= 0'):
        iter_frames(info, prefetch=1.5)


@pytest.mark.parametrize("rotation", [None, 180])
def test_iter_frames_without_copy_has_the_same_pixels(clip_factory, rotation):
    info = probe_video(clip_factory("pad.mp4", [0.0, 0.04, 0.08], size=(100, 48), rotation=rotation))
    copied, views = list(iter_frames(info)), list(iter_frames(info, copy=False, prefetch=1))
    assert all(np.array_equal(a, b) for (_, _, a), (_, _, b) in zip(copied, views, strict=True))
    assert all(image.flags.c_contiguous for _, _, image in copied)
    # 100 px x 3 bytes = 300 B rows, padded by swscale: uncopied frames are strided views
    assert all(image.flags.c_contiguous == (rotation is not None) for _, _, image in views)


def test_iter_frames_only_yields_the_wanted_frames_and_stops_after_the_last(clip_factory):
    info = probe_video(clip_factory("only.mp4", [0.0, 0.04, 0.08, 0.12, 0.16], size=(64, 48)))
    every = list(iter_frames(info))
    some = list(iter_frames(info, only={3, 1}, prefetch=1))
    assert [k for k, _, _ in some] == [1, 3]
    assert all(t == every[k][1] and np.array_equal(image, every[k][2]) for k, t, image in some)
    assert list(iter_frames(info, only=())) == []
    assert [k for k, _, _ in iter_frames(info, start=2, only={1, 2})] == [2]
    assert [k for k, _, _ in frame_reader(info, copy=False)([4, 0])] == [0, 4]
