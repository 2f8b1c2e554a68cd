"""Fixtures of the runner tests: a stand-in clip and the log the fake stages write their calls to."""

from __future__ import annotations

from pathlib import Path

import pytest
from fake_stages import CALLS_FILE


@pytest.fixture()
def clip(tmp_path: Path) -> Path:
    path = tmp_path / "clip.bin"
    path.write_bytes(b"not really a video, the fake stages only hash it")
    return path


@pytest.fixture()
def calls(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    path = tmp_path / "calls.txt"
    monkeypatch.setenv(CALLS_FILE, str(path))
    return path
