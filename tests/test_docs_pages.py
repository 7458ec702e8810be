"""The code of the documentation pages (docs/*.md) runs and prints what the page says it prints.

The same rules as the README's (tests/test_readme.py): every ```python block runs, and
when a ```text block follows it directly, that is its printed output, compared exactly.
Blocks in other languages (```bash, ```yaml, plain ```) are commands and listings, not run.
A block that imports an optional extra (ROS 2's rclpy, MuJoCo) skips without it and says
which extra it needs, except where CI requires that extra (REDIK_REQUIRE_ROS=1,
REDIK_REQUIRE_MUJOCO=1), where it fails.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import os
import re

import pytest

from tests.conftest import ROOT

PAGES = sorted((ROOT / "docs").glob("*.md"))
# Each Python block, with the ```text block that follows it directly (its printed output), if any.
EXAMPLE = re.compile(r"```python\n(.*?)```\n(?:\n```text\n(.*?)```)?", flags=re.DOTALL)
BLOCKS = [
    (page, index, code, shown)
    for page in PAGES
    for index, (code, shown) in enumerate(EXAMPLE.findall(page.read_text()))
]
# module a block imports -> (the extra that brings it, the variable under which CI requires it)
EXTRAS = {"rclpy": ("ros", "REDIK_REQUIRE_ROS"), "mujoco": ("mujoco", "REDIK_REQUIRE_MUJOCO")}


def _require_extras(code: str) -> None:
    for module, (extra, required) in EXTRAS.items():
        imported = re.search(rf"^\s*(?:import|from)\s+{module}\b", code, flags=re.MULTILINE)
        uses_sim = extra == "mujoco" and re.search(r"\bredik\.sim\b|from redik import sim", code)
        if (imported or uses_sim) and importlib.util.find_spec(module) is None:
            reason = f"{module} is not installed (pip install 'redik[{extra}]')"
            if os.environ.get(required) == "1":
                pytest.fail(f"{reason}; {required}=1 requires this block to run")
            pytest.skip(reason)


@pytest.mark.parametrize(
    ("page", "index", "code", "shown"), BLOCKS, ids=[f"{page.stem}[{index}]" for page, index, _, _ in BLOCKS]
)
def test_a_page_block_runs_and_prints_what_the_page_shows(page, index: int, code: str, shown: str) -> None:
    _require_extras(code)
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, f"{page.name}[python {index}]", "exec"), {})
    if shown:
        assert printed.getvalue() == shown


def test_every_page_block_that_prints_shows_its_output() -> None:
    for page, _, code, shown in BLOCKS:
        if "print(" in code and "viewer.url" not in code:
            assert shown, f"a block of docs/{page.name} prints but shows no output:\n{code[:200]}"


def test_every_page_is_in_the_site_navigation() -> None:
    nav = (ROOT / "mkdocs.yml").read_text()
    for page in PAGES:
        assert f" {page.name}" in nav, f"docs/{page.name} is not in mkdocs.yml's nav"
