"""Write the type stubs of redik._native with nanobind.stubgen, from the module just built.

    python native/stubgen.py BUILT_MODULE OUTPUT_DIR

The build (CMakeLists.txt) runs this after linking the module and installs OUTPUT_DIR/_native/*.pyi
beside it, so that the stubs are the bindings' own signatures and docstrings. A copy is kept in
the source tree (redik/_native/) for type checkers reading the sources; tests/test_stubs.py fails
when that copy differs from what the build wrote.

The module is loaded as redik._native under an empty redik package, so that the names in the
stubs are the ones users import, without importing the rest of redik (the build environment has
only the build requirements).
"""

import importlib.util
import sys
import types
from pathlib import Path


def load_as_redik_native(built: Path) -> None:
    """Import the compiled module at *built* under the name redik._native."""
    import pinocchio  # noqa: F401  (loads the coal and Boost libraries the module links, as at run time)

    package = types.ModuleType("redik")
    package.__path__ = [str(built.parent)]
    sys.modules["redik"] = package
    spec = importlib.util.spec_from_file_location("redik._native", built)
    if spec is None or spec.loader is None:
        raise SystemExit(f"stubgen: {built} is not an extension module")
    module = importlib.util.module_from_spec(spec)
    sys.modules["redik._native"] = module
    spec.loader.exec_module(module)


def main() -> None:
    """Parse the command line and write the stubs."""
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    built, output = Path(sys.argv[1]).resolve(), Path(sys.argv[2]).resolve()
    load_as_redik_native(built)
    from nanobind.stubgen import main as stubgen

    stubgen(["--module", "redik._native", "--recursive", "--output-dir", str(output), "--quiet"])


if __name__ == "__main__":
    main()
