"""The overlay video encodes in its own thread while the report writes the rest: a stop request
ends it at the next frame, and a failure elsewhere in the report stops it and is what is raised."""

from __future__ import annotations

import threading
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from pipeline.report import ClipLayers
from pipeline.report._overlay import OverlayStoppedError, write_overlay
from pipeline.video import probe_video

DEMO_CLIP = Path(__file__).parents[2] / "fixtures" / "demo" / "clip.mp4"


def _layers(n: int) -> ClipLayers:
    nan = np.full((n, 4, 2), np.nan)
    return ClipLayers(None, np.full((n, 2, 2), np.nan), nan, nan, tuple("A->B" for _ in range(n)))


def test_a_stop_request_ends_the_encoding_at_the_next_frame(tmp_path):
    info = probe_video(DEMO_CLIP)
    stop = threading.Event()
    stop.set()
    with pytest.raises(OverlayStoppedError, match="stopped before its end"):
        write_overlay(tmp_path / "overlay.mp4", info, _layers(info.frames), None, max_width=320, stop=stop)


def test_without_a_stop_request_every_frame_is_encoded(tmp_path):
    import av

    info = probe_video(DEMO_CLIP)
    path = write_overlay(tmp_path / "o.mp4", info, _layers(info.frames), None, max_width=320, stop=threading.Event())
    with av.open(str(path)) as container:
        assert sum(1 for _ in container.decode(video=0)) == info.frames


def test_a_failure_beside_the_overlay_stops_it_and_is_raised(tmp_path, monkeypatch):
    from pipeline.report import _build

    started = threading.Event()

    def slow_overlay(assets, data, config, stop):
        started.set()
        while not stop.wait(0.01):  # an encoding that only ends when asked to
            pass
        raise OverlayStoppedError("stopped")

    def failing_tables(*args):
        assert started.wait(10)
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(_build, "_overlay", slow_overlay)
    monkeypatch.setattr(_build, "_write_tables", failing_tables)
    monkeypatch.setattr(_build, "move_table", lambda *a, **k: [])
    start = time.perf_counter()
    with pytest.raises(OSError, match="No space left"):
        data = SimpleNamespace(observed=None, optimal_key_times=None, energy_optimal=None, energy_observed=None,
                               hold_names={})  # fmt: skip
        _build.build_report(tmp_path, data, _build.ReportConfig())
    assert time.perf_counter() - start < 5
    assert not [t for t in threading.enumerate() if t.name.startswith("overlay")]
