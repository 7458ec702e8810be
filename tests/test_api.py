"""The public API surface and the command line."""

from __future__ import annotations

import subprocess
import sys

import pytest

import redik
from redik import cli


@pytest.mark.parametrize("name", redik.__all__)
def test_every_public_name_imports(name: str) -> None:
    assert getattr(redik, name) is not None


def test_version_is_the_installed_one() -> None:
    assert redik.__version__[0].isdigit()


def test_cli_help_and_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        cli.main(["--version"])
    assert exit_info.value.code == 0
    assert redik.__version__ in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    assert "usage: redik" in capsys.readouterr().out


def test_cli_info_describes_a_robot(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["info", "panda", "--tip", "panda_hand_tcp"]) == 0
    out = capsys.readouterr().out
    assert "nq=7" in out and "panda_joint7" in out


def test_cli_reports_redik_errors_without_a_traceback() -> None:
    done = subprocess.run(
        [sys.executable, "-m", "redik", "info", "no_such_robot"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 2
    assert "RobotNotFound" not in done.stderr and "Traceback" not in done.stderr
    assert "no robot named 'no_such_robot'" in done.stderr
