"""The type stubs of the compiled core are nanobind.stubgen's, from the module as built."""

from __future__ import annotations

from pathlib import Path

from nanobind import stubgen

import redik

SOURCE = Path(__file__).resolve().parents[1] / "redik" / "_native"


def test_the_stubs_in_the_tree_are_what_stubgen_writes_from_the_built_core(tmp_path: Path) -> None:
    """A binding changed without its stubs fails here: run native/stubgen.py and copy its output over."""
    stubgen.main(["--module", "redik._native", "--recursive", "--output-dir", str(tmp_path), "--quiet"])
    written = {path.name: path.read_text() for path in (tmp_path / "_native").glob("*.pyi")}
    kept = {path.name: path.read_text() for path in SOURCE.glob("*.pyi")}
    assert sorted(kept) == sorted(written)
    stale = [name for name in written if kept[name] != written[name]]
    assert not stale, f"redik/_native/{stale} differ from the built core's stubs (python native/stubgen.py)"


def test_the_stubs_name_the_constants_the_core_exports() -> None:
    stub = (SOURCE / "resolve.pyi").read_text()
    for name in ("BEST", "GRADIENT", "PRIORITY"):
        assert f"{name}: int = {getattr(redik._native.resolve, name)}" in stub
