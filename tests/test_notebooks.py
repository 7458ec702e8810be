"""Every notebook executes headless with its default (small) settings and keeps its outputs small.

No cell depends on speed.
"""

from __future__ import annotations

import json
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from tests.conftest import ROOT, require_mujoco

# Processes, browsers or kernels started per test: `pytest -m "not slow"` leaves them out.
pytestmark = pytest.mark.slow

NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
OUTPUT_BUDGET = 2_000_000
"""Bytes of outputs an executed notebook may hold: figures and text, no inlined viewer page (18 MB)."""
PAGES = {
    "02_panda_null_space.ipynb": ["panda_self_motion.html"],
    "03_obstacles.ipynb": ["panda_obstacles.html"],
    "05_whole_body.ipynb": ["talos_whole_body.html"],
    "06_mujoco.ipynb": ["panda_mujoco.html"],
}
"""The viewer pages each notebook writes next to itself and links."""
NEEDS_MUJOCO = {"06_mujoco.ipynb"}
"""The notebooks of the ``[mujoco]`` extra: skipped without it, unless REDIK_REQUIRE_MUJOCO=1."""


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: Path(p).name)
def test_notebook_executes(path: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    # Notebooks run small settings unless REDIK_FULL=1; they never wait for a browser. They run
    # in tmp_path, so that the pages they write stay out of the source tree.
    if path.name in NEEDS_MUJOCO:
        require_mujoco()
    monkeypatch.delenv("REDIK_FULL", raising=False)
    notebook = nbformat.read(path, as_version=4)
    client = NotebookClient(
        # A deadline for a hung kernel, not a speed requirement: a busy machine may be 10x slower.
        notebook,
        timeout=1800,
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()  # raises CellExecutionError, with the cell and traceback, on any error
    outputs = [json.dumps(cell.get("outputs", [])) for cell in notebook.cells]
    assert sum(map(len, outputs)) < OUTPUT_BUDGET, f"{path.name} would save {sum(map(len, outputs))} bytes"
    written = sorted(page.name for page in tmp_path.glob("*.html"))
    assert written == PAGES.get(path.name, [])
    for name in written:
        assert (tmp_path / name).stat().st_size > 1_000_000  # the scene with its meshes ...
        assert any(name in text for text in outputs), f"{name} is not linked"  # ... linked, not inlined


def test_notebooks_are_saved_without_outputs() -> None:
    for path in NOTEBOOKS:
        notebook = nbformat.read(path, as_version=4)
        assert not any(cell.get("outputs") for cell in notebook.cells if cell.cell_type == "code"), path.name
