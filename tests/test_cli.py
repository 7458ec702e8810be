"""The command line as a user meets it: one-line errors, checked outputs, clean interrupts.

Every case runs ``python -m redik`` in a subprocess. Timeouts only catch a
hang (a regression fails instead of blocking the suite); nothing here depends
on how fast the machine is.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.conftest import PLANAR_4R, ROOT

HANG = 1800
"""Seconds after which a command is taken to hang: far beyond any of these runs."""


def redik(*arguments: str, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "redik", *arguments],
        capture_output=True, text=True, timeout=HANG, cwd=ROOT, env=env,
    )  # fmt: skip


def assert_one_line_error(finished: subprocess.CompletedProcess[str], *needles: str) -> None:
    """Status 2, one line on stderr that names the command and each needle, no traceback."""
    assert "Traceback" not in finished.stderr, finished.stderr
    assert finished.returncode == 2, finished.stderr
    lines = finished.stderr.splitlines()
    assert len(lines) == 1, finished.stderr
    assert lines[0].startswith(f"redik {finished.args[3]}: error: "), lines[0]
    for needle in needles:
        assert needle in lines[0], f"{needle!r} not in {lines[0]!r}"


@pytest.fixture
def existing_file(tmp_path: Path) -> Path:
    path = tmp_path / "notes.txt"
    path.write_text("keep me\n")
    return path


# -- output paths are checked before any work ------------------------------------------


@pytest.mark.parametrize("command", ["paper", "bench"])
def test_out_in_a_folder_that_cannot_be_made(command: str) -> None:
    # bench and paper show progress on stderr from their first stage: one line means none ran.
    finished = redik(command, "--out", "/proc/redik/out")
    assert_one_line_error(finished, "--out /proc/redik/out", "cannot write")
    assert finished.stdout == ""


@pytest.mark.parametrize("command", ["paper", "bench"])
def test_out_naming_an_existing_file(command: str, existing_file: Path) -> None:
    finished = redik(command, "--out", str(existing_file))
    assert_one_line_error(finished, str(existing_file), "not a folder")
    assert finished.stdout == "" and existing_file.read_text() == "keep me\n"


@pytest.mark.parametrize("command", ["paper", "bench"])
@pytest.mark.parametrize("out", ["", "  "])
def test_an_empty_out_is_refused(command: str, out: str, tmp_path: Path) -> None:
    """It wrote into the working directory."""
    finished = subprocess.run(
        [sys.executable, "-m", "redik", command, "--quick", "--out", out],
        capture_output=True, text=True, timeout=HANG, cwd=tmp_path,
    )  # fmt: skip
    assert_one_line_error(finished, "--out", "empty", "name a folder")
    assert finished.stdout == "" and list(tmp_path.iterdir()) == []


def test_two_named_views_are_refused(tmp_path: Path) -> None:
    """The last flag won: --obstacles --paper drew the paper's view."""
    page = tmp_path / "view.html"
    finished = redik("view", str(PLANAR_4R), "--obstacles", "--paper", "--html", str(page))
    assert finished.returncode == 2, finished.stderr
    assert "argument --paper: not allowed with argument --obstacles" in finished.stderr
    assert finished.stdout == "" and not page.exists()


@pytest.mark.parametrize(
    ("option", "path", "needle"),
    [
        ("--html", "/no/such/dir/x.html", "the folder /no/such/dir does not exist"),
        ("--html", "/proc/redik.html", "cannot write this file"),
        ("--screenshot", "/no/such/dir/x.png", "does not exist"),
    ],
)
def test_view_output_files_are_checked_before_the_scene(option: str, path: str, needle: str) -> None:
    finished = redik("view", str(PLANAR_4R), "--paper", option, path)
    assert_one_line_error(finished, f"{option} {path}", needle)
    assert finished.stdout == ""  # the scene's table is printed once it is computed


def test_view_output_may_not_be_a_folder(tmp_path: Path) -> None:
    finished = redik("view", str(PLANAR_4R), "--paper", "--html", str(tmp_path))
    assert_one_line_error(finished, "this is a folder")


def test_view_output_file_that_exists_is_kept_until_written(existing_file: Path) -> None:
    finished = redik(
        "view", "panda", "--tip", "panda_hand_tcp", "--elbow", "knee", "--html", str(existing_file)
    )
    assert_one_line_error(finished, "knee")
    assert existing_file.read_text() == "keep me\n"


def test_screenshot_looks_for_chromium_before_the_scene(tmp_path: Path) -> None:
    env = {**os.environ, "REDIK_CHROMIUM": str(tmp_path / "no-chromium")}
    finished = redik("view", str(PLANAR_4R), "--paper", "--screenshot", str(tmp_path / "x.png"), env=env)
    assert_one_line_error(finished, "--screenshot needs Chromium")
    assert finished.stdout == "" and not (tmp_path / "x.png").exists()


def test_urdf_text_where_a_path_is_expected() -> None:
    text = PLANAR_4R.read_text()
    finished = redik("info", text)
    assert "Traceback" not in finished.stderr
    if finished.returncode == 0:  # redik.load took the text for what it is
        assert "planar_4r" in finished.stdout
    else:
        assert_one_line_error(finished)
        assert len(finished.stderr) < 600  # the text is abridged, not echoed back


# -- interrupts end the worker pool ---------------------------------------------------


def _processes() -> dict[int, tuple[int, str, str]]:
    """Every process: pid -> (parent pid, state, command line)."""
    found = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
            command = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue  # ended while we looked
        fields = stat.rsplit(")", 1)[1].split()
        found[int(entry.name)] = (int(fields[1]), fields[0], command)
    return found


def workers_of(parent: int) -> set[int]:
    """The multiprocessing workers (spawned) of a process."""
    return {
        pid
        for pid, (ppid, state, command) in _processes().items()
        if ppid == parent and state != "Z" and "spawn_main" in command
    }


def running(pids: set[int]) -> set[int]:
    """Those of ``pids`` that still run (a zombie has ended)."""
    table = _processes()
    return {pid for pid in pids if pid in table and table[pid][1] != "Z"}


def wait_until(condition: Callable[[], bool], what: str, polls: int = 6000) -> None:
    """Poll ``condition`` every 0.2 s, up to ``polls`` times (a generous deadline, not a speed test)."""
    for _ in range(polls):
        if condition():
            return
        time.sleep(0.2)
    pytest.fail(f"gave up waiting until {what}")


def _as_from_a_terminal() -> None:
    # A command started in the background of a script (`pytest &`) inherits SIGINT ignored, and
    # Python then installs no Ctrl-C handler: give the child the disposition a terminal gives it.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def start_with_workers(arguments: list[str], workers: int) -> tuple[subprocess.Popen[str], set[int]]:
    """Start a command as from a terminal and wait until its worker pool runs ``workers`` processes."""
    process = subprocess.Popen(
        arguments, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
        preexec_fn=_as_from_a_terminal,
    )  # fmt: skip
    try:
        wait_until(
            lambda: len(workers_of(process.pid)) >= workers or process.poll() is not None, "workers run"
        )
    except BaseException:
        process.kill()
        raise
    assert process.poll() is None, process.communicate()[1]
    return process, workers_of(process.pid)


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc for the worker processes")
@pytest.mark.parametrize("sent", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_interrupting_redik_paper_ends_its_workers(sent: signal.Signals, tmp_path: Path) -> None:
    # The full study: its workspace stage keeps the workers busy for minutes, so the signal
    # arrives while they run, on any machine.
    command = [
        sys.executable,
        "-m",
        "redik",
        "paper",
        "--out",
        str(tmp_path),
        "--workers",
        "2",
        "--no-progress",
    ]
    process, workers = start_with_workers(command, 2)
    process.send_signal(sent)
    _, stderr = process.communicate(timeout=HANG)
    assert process.returncode == 130, stderr
    assert stderr.splitlines()[-1] == "redik paper: interrupted"
    assert "Traceback" not in stderr
    wait_until(lambda: not running(workers), "the workers have ended")


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the parent-death signal is Linux's")
def test_workers_end_when_the_study_is_killed() -> None:
    # SIGKILL leaves no handler to run: the workers must notice on their own.
    study = "from redik.experiments import workspace; workspace.run_study(workspace.FULL, progress=False)"
    process, workers = start_with_workers([sys.executable, "-c", study], 1)
    process.kill()
    process.communicate(timeout=HANG)
    wait_until(lambda: not running(workers), "the workers have ended")
