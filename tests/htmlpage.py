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

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs)["src"])
        if tag not in self.VOID:
            self.stack.append(tag)
        if tag in ("h2", "td"):
            self._capture = tag

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, f"unbalanced </{tag}> after {self.stack[-3:]}"
        self.stack.pop()
        self._capture = None

    def handle_data(self, data):
        if self._capture == "h2":
            self.headings.append(data)
        elif self._capture == "td":
            self.cells.append(data)


def parse_page(text: str) -> Page:
    page = Page()
    page.feed(text)
    assert page.stack == []
    return page
