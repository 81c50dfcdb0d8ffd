"""An HTML page read back for the tests of the report: its images, headings and table cells."""

from __future__ import annotations

from html.parser import HTMLParser


class Page(HTMLParser):
    """Collects images, headings and table cells; checks that tags balance."""

    VOID = {"meta", "img", "br", "hr", "link", "input"}

    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.headings: list[str] = []
        self.cells: list[str] = []
        self.stack: list[str] = []
        self._capture: str | None = None
        self._text: list[str] = []

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        if tag not in self.VOID:
            self.stack.append(tag)
        if tag in ("h2", "td"):
            self._capture, self._text = tag, []

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, f"unbalanced </{tag}> after {self.stack[-3:]}"
        self.stack.pop()
        # A cell's text is all of it, also what sits in its spans (a value and its interval).
        if tag == self._capture and self._text:
            (self.headings if tag == "h2" else self.cells).append("".join(self._text))
        if tag == self._capture:
            self._capture = None

    def handle_data(self, data):
        if self._capture is not None:
            self._text.append(data)


def parse_page(text: str) -> Page:
    page = Page()
    page.feed(text)
    assert page.stack == []
    return page


# -- a page laid out by a real browser -----------------------------------------------------------
def chromium() -> str | None:
    """A headless-capable Chromium or Chrome on PATH (``apt-get install chromium``), or None."""
    import shutil

    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path is not None:
            return path
    return None


def laid_out_widths(html: str, directory, width: int = 1200) -> dict[str, int]:
    """Lay ``html`` out in headless Chromium in a window ``width`` px wide; measure it.

    The page is written into ``directory`` (next to its figures) with a script that records
    the document's scroll width, its client width (the window less any scroll bar) and the
    widest table's width; Chromium prints the DOM, and they are read back from it.
    """
    import re
    import subprocess
    from pathlib import Path

    probe = (
        "<script>var d = document.documentElement, t = 0;"
        "document.querySelectorAll('table').forEach(function (x) {"
        " t = Math.max(t, x.getBoundingClientRect().width); });"
        "document.body.setAttribute('data-widths', [d.scrollWidth, d.clientWidth,"
        " Math.ceil(t)].join(','));</script>"
    )
    page = Path(directory) / "probe.html"
    page.write_text(html.replace("</body>", probe + "</body>"), encoding="utf-8")
    browser = chromium()
    assert browser is not None
    res = subprocess.run(
        [browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
         f"--window-size={width},900", "--dump-dom", page.as_uri()],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    found = re.search(r'data-widths="(\d+),(\d+),(\d+)"', res.stdout)
    assert found, res.stderr[-2000:]
    scroll, client, table = map(int, found.groups())
    return {"scroll": scroll, "client": client, "table": table}
