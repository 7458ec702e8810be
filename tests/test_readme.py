"""The README's code runs and prints what the README says it prints; CI runs the README's test command."""

from __future__ import annotations

import contextlib
import io
import re
import shutil
import subprocess
import sys

import pytest

from tests.conftest import ROOT

README = (ROOT / "README.md").read_text()


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.DOTALL)


# Each Python block, with the ```text block that follows it directly (its printed output), if any.
EXAMPLES = re.findall(r"```python\n(.*?)```\n(?:\n```text\n(.*?)```)?", README, flags=re.DOTALL)


@pytest.mark.parametrize("index", range(len(EXAMPLES)))
def test_readme_python_examples_run_and_print_what_the_readme_shows(index: int) -> None:
    code, shown = EXAMPLES[index]
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, f"README.md[python {index}]", "exec"), {})
    if shown:
        assert printed.getvalue() == shown


def test_every_example_that_prints_shows_its_output() -> None:
    for code, shown in EXAMPLES:
        if "print(" in code and "viewer.url" not in code:
            assert shown, f"a README example prints but shows no output:\n{code[:200]}"


def test_readme_gives_the_two_newcomer_commands_and_ci_runs_the_test_one() -> None:
    commands = [block.strip() for block in _blocks("bash")]
    main_job = [c for c in commands if "redik paper" in c]
    tests = [c for c in commands if "pytest" in c]
    assert len(main_job) == 1 and "pip install" in main_job[0]
    assert len(tests) == 1 and "pip install" in tests[0]
    ci = (ROOT / ".ci" / "run").read_text()
    assert tests[0] in ci.splitlines()


def test_readme_is_a_front_door_and_links_pages_that_exist() -> None:
    # At most ~300 lines: the rest lives on the docs pages, which it links.
    assert len(README.splitlines()) <= 300
    for page in re.findall(r"\]\((docs/[^)#]+)", README):
        assert (ROOT / page).is_file(), f"README links {page}, which does not exist"


def test_a_script_in_an_unbuilt_clone_is_told_where_to_run(tmp_path) -> None:
    # What the Quickstart warns of: after `pip install .`, Python started in the clone's root imports
    # the clone's redik/ (no compiled core; its redik/_native/ holds stubs only) and must say so.
    shutil.copytree(ROOT / "redik", tmp_path / "redik", ignore=shutil.ignore_patterns("*.so", "__pycache__"))
    # An editable install maps `redik` to the clone through a finder of its own; without it,
    # the current folder comes first, as it does for a plain install.
    code = (
        "import sys; sys.meta_path = [f for f in sys.meta_path if 'editable' not in repr(f).lower()]; "
        "sys.modules.pop('redik', None); import redik"
    )
    finished = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120
    )
    assert finished.returncode != 0
    assert "redik's compiled core (redik._native) is not built" in finished.stderr
    assert "run from another folder" in finished.stderr
