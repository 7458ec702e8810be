"""Find the reST markup that a built MkDocs site shows raw: ``python docs/check_site.py SITE_DIR``.

mkdocstrings renders docstrings as Markdown, so a Sphinx role (``:func:`x```), a directive
(``.. math::``) or a literal block's ``::`` reaches the page as text, and ``mkdocs build --strict``
does not see it. Neither does it see a cross-reference that was left as text, such as
``[x][redik.x]`` inside code. This scans the visible text of every HTML page of the built site,
code included (a role in backticks renders as code), prints each finding with its page and line
and exits 1 if there is any.
"""

from __future__ import annotations

import re
import sys
from html.parser import HTMLParser
from pathlib import Path
from typing import NamedTuple

ROLES = "func|class|mod|meth|attr|data|exc|obj|math|ref|term|doc|any|eq|cite|py:[a-z]+"
# Anywhere in the text, code included.
PATTERNS = {
    # A colon-separated name such as C++'s pinocchio::data::x is not a role.
    "role": re.compile(rf"(?<![\w:]):(?:{ROLES}):(?!:)"),
    "directive": re.compile(r"(?<!\.)\.\.\s+[a-z][a-z-]*::"),
    "cross-reference": re.compile(r"\]\[[A-Za-z_][\w.]*\]"),
    "display math": re.compile(r"\$\$"),
}
# In prose only: code may end a line with C++'s "::".
PROSE_PATTERNS = {"literal block": re.compile(r"\w::\s*$")}


class Finding(NamedTuple):
    """One piece of raw markup: the HTML line it is on, what it is, and that line's text."""

    line: int
    kind: str
    text: str


class _Text(HTMLParser):
    """The visible text of a page, line by line of its HTML, and the part of it that is prose."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.text: dict[int, list[str]] = {}
        self.prose: dict[int, list[str]] = {}
        self._hidden = 0
        self._code = 0

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        if tag in ("script", "style"):
            self._hidden += 1
        elif tag in ("code", "pre"):
            self._code += 1

    def handle_endtag(self, tag: str) -> None:
        if tag in ("script", "style"):
            self._hidden = max(0, self._hidden - 1)
        elif tag in ("code", "pre"):
            self._code = max(0, self._code - 1)

    def handle_data(self, data: str) -> None:
        if self._hidden:
            return
        line = self.getpos()[0]
        for offset, piece in enumerate(data.split("\n")):
            self.text.setdefault(line + offset, []).append(piece)
            self.prose.setdefault(line + offset, []).append(" " if self._code else piece)


def find_raw_markup(html: str) -> list[Finding]:
    """Every line of the page's visible text that shows a raw role, directive or reference."""
    parser = _Text()
    parser.feed(html)
    parser.close()
    findings = []
    for line, pieces in sorted(parser.text.items()):
        text = "".join(pieces)
        prose = "".join(parser.prose[line])
        kinds = [kind for kind, pattern in PATTERNS.items() if pattern.search(text)]
        if "directive" not in kinds:  # whose "::" ends a line too
            kinds += [kind for kind, pattern in PROSE_PATTERNS.items() if pattern.search(prose)]
        findings += [Finding(line, kind, text.strip()) for kind in kinds]
    return findings


def check_site(site: Path) -> dict[Path, list[Finding]]:
    """The findings of every HTML page under the built site folder ``site``, by page."""
    pages = {}
    for page in sorted(site.rglob("*.html")):
        findings = find_raw_markup(page.read_text(encoding="utf-8"))
        if findings:
            pages[page.relative_to(site)] = findings
    return pages


def main(argv: list[str]) -> int:
    """Print each finding as ``page:line: kind: text``; 1 if there is any, 2 on a bad call."""
    if len(argv) != 1 or not Path(argv[0]).is_dir():
        print("usage: python docs/check_site.py SITE_DIR", file=sys.stderr)
        return 2
    site = Path(argv[0])
    pages = check_site(site)
    if not any(site.rglob("*.html")):
        print(f"{site}: no HTML page", file=sys.stderr)
        return 2
    for page, findings in pages.items():
        for finding in findings:
            print(f"{page}:{finding.line}: {finding.kind}: {finding.text[:160]}")
    count = sum(len({finding.line for finding in findings}) for findings in pages.values())
    print(f"{count} line(s) of raw markup in {len(pages)} page(s)")
    return 1 if pages else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
