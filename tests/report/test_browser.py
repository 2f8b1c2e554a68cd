"""The headless-Chromium helper itself: it must see console errors and uncaught exceptions, and
find links that do not resolve, or the page checks built on it could not fail."""

from __future__ import annotations

import pytest
from browser import broken_links, chromium, links, load_page

PAGE = """<!doctype html><html><head><meta charset='utf-8'><script src='here.js'></script></head><body>
<a href='#top'>top</a> <a href='here.js'>script</a> <a href='missing.csv'>missing</a>
<img src='https://example.org/x.png' alt=''>
<script>console.error('boom from the page'); throw new Error('uncaught on purpose');</script>
</body></html>
"""


def test_links_and_broken_links(tmp_path):
    (tmp_path / "here.js").write_text("window.ok = 1;\n")
    page = tmp_path / "page.html"
    page.write_text(PAGE)
    assert links(PAGE) == ["here.js", "#top", "here.js", "missing.csv", "https://example.org/x.png"]
    assert broken_links(PAGE, page) == ["missing.csv", "https://example.org/x.png"]


def test_console_errors_and_uncaught_exceptions_are_read(tmp_path):
    if chromium() is None:
        pytest.skip("Debian chromium is not installed (scripts/setup.sh installs it)")
    (tmp_path / "here.js").write_text("window.ok = 1;\n")
    page = tmp_path / "page.html"
    page.write_text(PAGE.replace("<img src='https://example.org/x.png' alt=''>", ""))
    _, console, _ = load_page(page, tmp_path, budget_ms=1000)
    text = "\n".join(console)
    assert "boom from the page" in text and "uncaught on purpose" in text, console
