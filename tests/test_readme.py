"""The README's code runs, and CI runs exactly the README's test command."""

from __future__ import annotations

import re

import pytest
from conftest import ROOT

README = (ROOT / "README.md").read_text()


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.DOTALL)


@pytest.mark.parametrize("index", range(len(_blocks("python"))))
def test_readme_python_examples_run(index: int) -> None:
    exec(compile(_blocks("python")[index], f"README.md[python {index}]", "exec"), {})


def test_readme_gives_the_two_newcomer_commands_and_ci_runs_the_test_one() -> None:
    commands = [block.strip() for block in _blocks("bash")]
    main_job = [c for c in commands if "redik paper" in c]
    tests = [c for c in commands if "pytest" in c]
    assert len(main_job) == 1 and "pip install" in main_job[0]
    assert len(tests) == 1 and "pip install" in tests[0]
    ci = (ROOT / ".ci" / "run").read_text()
    assert tests[0] in ci.splitlines()
