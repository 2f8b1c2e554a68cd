"""Loading a page in headless Chromium (Debian ``chromium``): its DOM after scripts ran, its
console messages, and a screenshot."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
    "--disable-quic",
    "--enable-logging=stderr",
    "--v=0",
    "--autoplay-policy=no-user-gesture-required",
)


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


def load_page(page: Path, work: Path, *, budget_ms: int = 8000) -> tuple[str, list[str], Path]:
    """``(dom, console_messages, screenshot)`` of ``page`` opened from disk."""
    exe = chromium()
    assert exe is not None
    url = page.resolve().as_uri()
    common = [exe, *_FLAGS, f"--virtual-time-budget={budget_ms}"]
    dom = subprocess.run(
        [*common, f"--user-data-dir={work / 'profile-dom'}", "--dump-dom", url],
        capture_output=True,
        text=True,
        timeout=120,
    )
    console = [line for line in dom.stderr.splitlines() if re.search(r":CONSOLE[:(]", line)]
    shot = work / "screenshot.png"
    subprocess.run(
        [
            *common,
            f"--user-data-dir={work / 'profile-shot'}",
            f"--screenshot={shot}",
            "--window-size=1280,2400",
            "--hide-scrollbars",
            url,
        ],
        capture_output=True,
        timeout=120,
    )
    return dom.stdout, console, shot
