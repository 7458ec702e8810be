"""The code of the documentation pages (docs/*.md) runs as written."""

from __future__ import annotations

import re

import pytest

from tests.conftest import ROOT

PAGES = sorted((ROOT / "docs").glob("*.md"))
BLOCKS = [
    (page, index, code)
    for page in PAGES
    for index, code in enumerate(re.findall(r"```python\n(.*?)```", page.read_text(), flags=re.DOTALL))
]


@pytest.mark.parametrize(
    ("page", "index", "code"), BLOCKS, ids=[f"{page.stem}[{index}]" for page, index, _ in BLOCKS]
)
def test_a_page_block_runs(page, index: int, code: str) -> None:
    exec(compile(code, f"{page.name}[python {index}]", "exec"), {})
