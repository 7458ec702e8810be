"""The import graph draws the data flow: no import goes back up, and no module imports itself in a cycle.

The layers, bottom to top (see the README's layout):
errors and input checks -> model | resolve | lie -> tasks | limits | trajectory -> solvers ->
ellipsoid | plotting -> the ``redik`` facade -> viewer | sim -> experiments | benchmarks | ros -> cli.
A module may import its own package and any lower layer; two packages of one layer never
import each other (the model and the pure linear algebra of ``resolve`` know nothing of each
other; ``lie``, the SE(3) helpers of tasks, trajectories and solvers, is not the model either).
Imports under ``if TYPE_CHECKING:`` are annotations only and are not edges.

The compiled core (``native/``) has the same rooms, read from its ``#include`` lines: core (Eigen
glue) -> model | resolve -> collision -> tasks | limits | trajectory -> solvers -> module.cpp, and
each Python package uses only its own room of ``redik._native`` and the rooms below it.
"""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest

import redik

PACKAGE = Path(redik.__file__).resolve().parent
NATIVE = Path(__file__).resolve().parents[1] / "native"

LAYERS: dict[str, int] = {
    "redik.errors": 0,
    "redik._checks": 1,
    "redik._paths": 1,
    "redik._native": 1,
    "redik.model": 2,
    "redik.resolve": 2,
    "redik.lie": 2,
    "redik.tasks": 3,
    "redik.limits": 3,
    "redik.trajectory": 3,
    "redik.solvers": 4,
    "redik.ellipsoid": 5,
    "redik.plotting": 5,
    "redik": 6,
    "redik.viewer": 7,
    "redik.sim": 7,
    "redik.experiments": 8,
    "redik.benchmarks": 8,
    "redik.ros": 8,
    "redik.cli": 9,
    "redik.__main__": 10,
}

# The facade's lazy attribute: ``redik.Viewer`` imports the viewer on first use, never at import time.
LAZY_EXPORTS = {("redik", "redik.viewer")}


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


# A compiled module (redik._native) is there through its stub.
MODULES = {module_name(path): path for path in sorted([*PACKAGE.rglob("*.py"), *PACKAGE.rglob("*.pyi")])}


def owner(module: str) -> str:
    """The entry of LAYERS that a module belongs to: its longest prefix there."""
    candidates = [name for name in LAYERS if module == name or module.startswith(name + ".")]
    assert candidates, f"{module} belongs to no layer: add it to LAYERS"
    return max(candidates, key=len)


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _resolve(importer: str, is_package: bool, node: ast.ImportFrom) -> list[str]:
    if node.level == 0:
        base = node.module or ""
    else:
        parts = importer.split(".")
        anchor = parts if is_package else parts[:-1]
        anchor = anchor[: len(anchor) - (node.level - 1)]
        base = ".".join(anchor + ([node.module] if node.module else []))
    if not base.startswith("redik"):
        return []
    # ``from pkg import name`` imports the submodule pkg.name when there is one.
    targets = [f"{base}.{alias.name}" for alias in node.names if f"{base}.{alias.name}" in MODULES]
    return targets or [base]


def imports(module: str) -> set[str]:
    """The redik modules that ``module`` imports at run time, anywhere in its body."""
    path = MODULES[module]
    tree = ast.parse(path.read_text(), filename=str(path))
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names if alias.name.split(".")[0] == "redik")
        elif isinstance(node, ast.ImportFrom):
            found.update(_resolve(module, path.name == "__init__.py", node))
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    found.discard(module)
    return found


GRAPH = {module: imports(module) for module in MODULES}


def test_every_module_has_a_layer_and_the_layers_exist() -> None:
    for module in MODULES:
        owner(module)
    assert {"redik.model.robot", "redik.resolve.methods", "redik.solvers.stack"} <= set(MODULES)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_import_goes_up_or_across(module: str) -> None:
    home = owner(module)
    for target in sorted(GRAPH[module]):
        there = owner(target)
        if there == home or (home, there) in LAZY_EXPORTS:
            continue
        assert LAYERS[there] < LAYERS[home], (
            f"{module} (layer {LAYERS[home]}, {home}) imports {target} (layer {LAYERS[there]}, {there})"
        )


def test_the_import_graph_has_no_cycle() -> None:
    done: set[str] = set()
    path: list[str] = []

    def walk(module: str) -> None:
        if module in path:
            cycle = [*path[path.index(module) :], module]
            pytest.fail("import cycle: " + " -> ".join(cycle))
        if module in done:
            return
        path.append(module)
        for target in sorted(GRAPH[module]):
            if target in MODULES:
                walk(target)
        path.pop()
        done.add(module)

    for module in sorted(MODULES):
        walk(module)


def test_the_linear_algebra_knows_nothing_of_pinocchio() -> None:
    for module, path in MODULES.items():
        if owner(module) == "redik.resolve":
            tree = ast.parse(path.read_text())
            names = set()
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    names.update(alias.name.split(".")[0] for alias in node.names)
                elif isinstance(node, ast.ImportFrom):
                    names.add((node.module or "").split(".")[0])
            assert "pinocchio" not in names, f"{module} imports pinocchio"


def test_the_checker_sees_an_upward_edge() -> None:
    """The graph is real: the known downward edges are there, so an upward one would be too."""
    assert "redik.model.kinematics" in GRAPH["redik.tasks.base"]
    assert "redik.resolve.kernel" in GRAPH["redik.solvers.stack"]
    assert any(target.startswith("redik.solvers") for target in GRAPH["redik"])
    assert "redik.lie" in GRAPH["redik.tasks.pose"] and "redik.lie" in GRAPH["redik.trajectory"]
    # The SE(3) helpers stand below everything that uses them: only the errors and the core.
    assert GRAPH["redik.lie"] == {"redik.errors", "redik._native.model"}


@pytest.mark.slow
def test_import_redik_never_imports_the_optional_simulator() -> None:
    """``redik.sim`` sits above the facade: ``import redik`` works, and stays light, without MuJoCo."""
    code = "import sys, redik; print(sorted(m for m in ('mujoco', 'redik.sim') if m in sys.modules))"
    finished = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert finished.returncode == 0, finished.stderr
    assert finished.stdout.strip() == "[]"


# The rooms of the compiled core, bottom to top; module.cpp only assembles them.
NATIVE_LAYERS: dict[str, int] = {
    "core": 0,
    "model": 1,
    "resolve": 1,
    "collision": 2,
    "tasks": 3,
    "limits": 3,
    "trajectory": 3,
    "solvers": 4,
    "module.cpp": 5,
}
# Each Python package's own room of redik._native (redik.model holds the collision model; redik.lie
# is the door to the SE(3) functions of native/model).
COUNTERPARTS = {
    "redik.model": "collision",
    "redik.lie": "model",
    "redik.resolve": "resolve",
    "redik.tasks": "tasks",
    "redik.limits": "limits",
    "redik.trajectory": "trajectory",
    "redik.solvers": "solvers",
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def native_room(path: Path) -> str:
    relative = path.relative_to(NATIVE)
    return relative.parts[0] if len(relative.parts) > 1 else relative.name


NATIVE_FILES = sorted(path for path in NATIVE.rglob("*") if path.suffix in {".cpp", ".hpp"})


def native_includes(path: Path) -> set[str]:
    """The rooms whose headers a file of native/ includes."""
    rooms = set()
    for header in INCLUDE.findall(path.read_text()):
        target = (path.parent / header).resolve()
        assert target.is_file(), f"{path.relative_to(NATIVE)} includes {header}: no such file in native/"
        rooms.add(native_room(target))
    return rooms


def test_every_file_of_the_compiled_core_is_in_a_room() -> None:
    assert {native_room(path) for path in NATIVE_FILES} == set(NATIVE_LAYERS)


@pytest.mark.parametrize("path", NATIVE_FILES, ids=lambda path: str(path.relative_to(NATIVE)))
def test_no_include_goes_up_or_across(path: Path) -> None:
    home = native_room(path)
    for room in sorted(native_includes(path)):
        assert room == home or NATIVE_LAYERS[room] < NATIVE_LAYERS[home], (
            f"native/{path.relative_to(NATIVE)} ({home}, room {NATIVE_LAYERS[home]}) includes a header of "
            f"{room} (room {NATIVE_LAYERS[room]})"
        )


def test_each_room_of_the_compiled_core_binds_itself_and_stays_small() -> None:
    """A bind file per room (module.cpp only assembles them), and no file above ~300 lines."""
    for room in NATIVE_LAYERS:
        if room not in {"core", "module.cpp"}:
            assert (NATIVE / room / "bind.cpp").is_file(), f"native/{room} has no bind.cpp"
    assert "nb::class_" not in (NATIVE / "module.cpp").read_text()
    for path in NATIVE_FILES:
        lines = path.read_text().count("\n")
        assert lines <= 300, f"native/{path.relative_to(NATIVE)} has {lines} lines"


def native_rooms_used(module: str) -> set[str]:
    """The rooms of redik._native a Python module reaches, as ``_native.room`` or ``from .._native.room``."""
    tree = ast.parse(MODULES[module].read_text())
    rooms = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute) and getattr(node.value, "id", None) == "_native":
            rooms.add(node.attr)
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "_native":
            rooms.update(node.module.split(".")[1:2])
    return rooms & set(NATIVE_LAYERS)


@pytest.mark.parametrize("module", sorted(m for m in MODULES if owner(m) in COUNTERPARTS))
def test_each_package_uses_its_own_room_of_the_core_and_those_below(module: str) -> None:
    own = COUNTERPARTS[owner(module)]
    for room in sorted(native_rooms_used(module)):
        assert room == own or NATIVE_LAYERS[room] < NATIVE_LAYERS[own], (
            f"{module} uses redik._native.{room}, a room above or beside its own ({own})"
        )


def test_the_include_checker_sees_the_rooms_below() -> None:
    """The checkers are real: known downward edges are seen, so an upward one would be too."""
    assert "model" in native_includes(NATIVE / "tasks" / "task.hpp")
    assert "collision" in native_includes(NATIVE / "limits" / "collisions.hpp")
    assert "resolve" in native_rooms_used("redik.resolve.kernel")
    assert "tasks" in native_rooms_used("redik.tasks.position")


# A declaration of the compiled core: a name, then a parameter list (one level of nested parentheses), then
# `const`, a body, a `;` or a constructor's initialisers.
DECLARATION = re.compile(
    r"\b([A-Za-z_][\w:]*)\s*\(((?:[^()]|\([^()]*\))*)\)\s*(?:const\s*)?(?:noexcept\s*)?[{;:]"
)
NOT_FUNCTIONS = {"if", "for", "while", "switch", "return", "require", "sizeof", "catch", "static_assert"}


def native_signatures(text: str) -> list[tuple[str, int]]:
    """The functions declared or defined in C++ source, each with its number of parameters."""
    # Comments and strings say nothing of signatures.
    text = re.sub(r"//[^\n]*|\"(?:\\.|[^\"\\])*\"", "", text)
    found = []
    for match in DECLARATION.finditer(text):
        name, parameters = match.groups()
        first = parameters.split(",")[0]
        # A parameter list declares a type and a name; a call passes values (no space between two words).
        if name in NOT_FUNCTIONS or not re.search(r"\w[\s&*]+\w", first):
            continue
        depth, count = 0, 1
        for char in parameters:
            depth += char in "<([{"
            depth -= char in ">)]}"
            count += char == "," and depth == 0
        found.append((name, count))
    return found


def test_no_signature_of_the_compiled_core_takes_more_than_six_parameters() -> None:
    for path in NATIVE_FILES:
        for name, count in native_signatures(path.read_text()):
            assert count <= 6, f"native/{path.relative_to(NATIVE)}: {name} takes {count} parameters"


def test_the_signature_checker_counts_parameters() -> None:
    source = "void resolve(const Resolution& s, const Box* box,\n    Rows& rows) const;\nx = call(a, b);"
    assert native_signatures(source) == [("resolve", 3)]
