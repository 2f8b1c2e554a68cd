"""Loading a page in headless Chromium (Debian ``chromium``): its DOM after scripts ran, its
console messages, and a screenshot; and the local files a page links to.

Console messages (``console.log`` / ``console.error`` and uncaught errors) come from Chromium's own
log (``--enable-logging=stderr --v=0``), which writes each as an ``INFO:CONSOLE`` line:
``test_browser.py`` holds the helper to it with a page that logs an error and throws.
"""

from __future__ import annotations

import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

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


def load_page(
    page: Path, work: Path, *, budget_ms: int = 8000, window: tuple[int, int] = (1280, 2400)
) -> tuple[str, list[str], Path]:
    """``(dom, console_messages, screenshot)`` of ``page`` opened from disk; the screenshot is
    ``window`` (width, height) px."""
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
            f"--window-size={window[0]},{window[1]}",
            "--hide-scrollbars",
            url,
        ],
        capture_output=True,
        timeout=120,
    )
    return dom.stdout, console, shot


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.found: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.found += [value for name, value in attrs if name in ("href", "src", "xlink:href") and value]


def links(dom: str) -> list[str]:
    """Every ``href`` and ``src`` of the page, in order."""
    parser = _Links()
    parser.feed(dom)
    return parser.found


def broken_links(dom: str, page: Path) -> list[str]:
    """The links of ``dom`` that are not files next to ``page``: a missing file, or anything that
    would be fetched from elsewhere (``http:``, ``//host``...). In-page anchors (``#id``) pass."""
    broken = []
    for link in links(dom):
        parsed = urlparse(link)
        if link.startswith("#"):
            continue
        if parsed.scheme or parsed.netloc or not (page.parent / unquote(parsed.path)).is_file():
            broken.append(link)
    return broken
