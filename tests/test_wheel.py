"""The package as a user installs it (issue 19): the built wheel, in a fresh virtual environment,
runs ``climbtime demo`` from another folder (the demo clip and configs ship as package data)."""

from __future__ import annotations

import subprocess
import sys
import sysconfig
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_built_wheel_runs_the_demo_from_anywhere(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(wheels), str(ROOT)], check=True,
                   capture_output=True, timeout=600)  # fmt: skip
    (wheel,) = wheels.glob("climbtime-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    purelib = "import sysconfig; print(sysconfig.get_path('purelib'))"
    site = Path(subprocess.run([str(venv / "bin" / "python"), "-c", purelib], check=True, capture_output=True,
                               text=True).stdout.strip())  # fmt: skip
    # the declared dependencies come from this environment, added after the new one's own packages
    # (this checkout's editable install is found after them: the assertion below checks it)
    (site / "deps.pth").write_text(f"import site; site.addsitedir({sysconfig.get_path('purelib')!r})\n")
    subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "--no-deps", "--no-index", str(wheel)], check=True,
                   capture_output=True, timeout=300)  # fmt: skip
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    where = subprocess.run([str(venv / "bin" / "python"), "-c", "import pipeline; print(pipeline.__file__)"],
                           cwd=elsewhere, check=True, capture_output=True, text=True).stdout  # fmt: skip
    assert where.startswith(str(site)), where  # the wheel's package, not this checkout
    demo = subprocess.run([str(venv / "bin" / "climbtime"), "-q", "demo", "--out", "D"], cwd=elsewhere,
                          capture_output=True, text=True, timeout=600)  # fmt: skip
    assert demo.returncode == 0, demo.stderr
    assert (elsewhere / "D" / "report" / "index.html").is_file()
