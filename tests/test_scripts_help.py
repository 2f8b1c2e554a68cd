"""Every script answers ``--help`` with its usage and does nothing else (some once took
``--help`` for a folder name and rewrote committed fixtures)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = sorted((Path(__file__).resolve().parents[1] / "scripts").glob("*.py"))


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.name for s in SCRIPTS])
def test_help_prints_usage_only(script: Path, tmp_path: Path):
    done = subprocess.run([sys.executable, str(script), "--help"], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120)  # fmt: skip
    assert done.returncode == 0 and done.stdout.startswith("usage:"), done.stdout + done.stderr
    assert not any(tmp_path.iterdir())  # nothing written
