"""Every notebook executes headless with its default (small) settings; no cell depends on speed."""

from __future__ import annotations

from pathlib import Path

import nbformat
import pytest
from conftest import ROOT
from nbclient import NotebookClient

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: Path(p).name)
def test_notebook_executes(path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # Notebooks run small settings unless REDIK_FULL=1; they never wait for a browser.
    monkeypatch.delenv("REDIK_FULL", raising=False)
    monkeypatch.setenv("REDIK_FAST", "1")
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(
        # A deadline for a hung kernel, not a speed requirement: a busy machine may be 10x slower.
        notebook,
        timeout=1800,
        kernel_name="python3",
        resources={"metadata": {"path": str(path.parent)}},
    )
    client.execute()  # raises CellExecutionError, with the cell and traceback, on any error
