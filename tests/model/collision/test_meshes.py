"""Triangle meshes as coal gets them: degenerate hulls, triangles without area, non-finite vertices.

coal's qhull crashes the interpreter on a flat point set, so the cases that
build hulls run in a fresh interpreter: a regression fails the test instead of
killing the suite.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import coal
import numpy as np
import pytest

import redik
from redik.model.collision import CollisionPairs, Obstacle

# A unit square plate in the plane z = 0, two triangles.
PLATE = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]
PLATE_TRIANGLES = [[0, 1, 2], [0, 2, 3]]


def _stl(path: Path, vertices: list[list[float]], triangles: list[list[int]]) -> Path:
    """Write an ASCII STL of the triangles; vertex coordinates are written as Python's repr."""
    facets = "".join(
        "facet normal 0 0 1\n outer loop\n"
        + "".join(f"  vertex {' '.join(repr(c) for c in vertices[i])}\n" for i in triangle)
        + " endloop\nendfacet\n"
        for triangle in triangles
    )
    path.write_text(f"solid mesh\n{facets}endsolid mesh\n")
    return path


def _plate(path: Path, thickness: float = 0.0) -> Path:
    """The plate, with the corner (1, 1) lifted by ``thickness``: flat at 0, a thin tetrahedron above."""
    vertices = [list(vertex) for vertex in PLATE]
    vertices[2][2] = thickness
    return _stl(path, vertices, PLATE_TRIANGLES)


def _in_a_fresh_interpreter(code: str, *arguments: object) -> dict[str, object]:
    """Run ``code`` with ``arguments`` as sys.argv[1:]; the JSON it prints last (a crash fails the test)."""
    finished = subprocess.run(
        [sys.executable, "-c", code, *map(str, arguments)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    died = f"the interpreter died ({finished.returncode}): {finished.stderr[-3000:]}"
    assert finished.returncode == 0, died
    return json.loads(finished.stdout.strip().splitlines()[-1])


# Sphere centres and the distances of a 0.1 m sphere there to the unit plate.
_PROBES = [([0.5, 0.5, 0.5], 0.4), ([3.0, 0.5, 0.0], 1.9), ([0.5, -2.0, 0.0], 1.9), ([0.5, 0.5, 0.0], -0.1)]

_OBSTACLE_DISTANCES = """
import json, sys
import coal, numpy as np
import redik
try:
    obstacle = redik.Obstacle.mesh(sys.argv[1], convex=sys.argv[2] == "True")
except redik.RedikError as error:
    print(json.dumps({"error": type(error).__name__, "message": str(error)}))
    raise SystemExit
distances = []
for centre in json.loads(sys.argv[3]):
    result = coal.DistanceResult()
    placed = coal.Transform3s(np.eye(3), np.array(centre, dtype=float))
    sphere = coal.Sphere(0.1)
    coal.distance(obstacle.geometry, coal.Transform3s(), sphere, placed, coal.DistanceRequest(), result)
    distances.append(result.min_distance)
print(json.dumps({"shape": type(obstacle.geometry).__name__, "distances": distances}))
"""


def _obstacle(path: Path, convex: bool) -> dict[str, object]:
    centres = json.dumps([centre for centre, _ in _PROBES])
    return _in_a_fresh_interpreter(_OBSTACLE_DISTANCES, path, convex, centres)


@pytest.mark.parametrize("thickness", [0.0, 1e-8])
def test_a_flat_mesh_asked_for_a_hull_keeps_its_triangles(tmp_path: Path, thickness: float) -> None:
    """qhull crashed on both (it does up to about 5e-8 of the extent); the plate's own triangles are exact."""
    outcome = _obstacle(_plate(tmp_path / "flat.stl", thickness), convex=True)
    assert outcome.get("shape") == "BVHModelOBBRSS", outcome
    expected = [distance for _, distance in _PROBES]
    np.testing.assert_allclose(outcome["distances"], expected, atol=1e-7)


def test_a_thin_mesh_that_is_not_flat_gets_its_hull(tmp_path: Path) -> None:
    outcome = _obstacle(_plate(tmp_path / "thin.stl", 1e-4), convex=True)
    assert outcome.get("shape") == "ConvexBase", outcome


_FLAT_ARM = """<robot name="flat_arm">
  <link name="base"/>
  <link name="arm">
    <collision><origin xyz="0.5 0 0"/><geometry><mesh filename="{mesh}"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""

_URDF_DISTANCES = """
import json, sys
import redik
from redik.model.collision import CollisionPairs
robot = redik.load(sys.argv[1])
sphere = redik.Obstacle.sphere([1.0, 0.5, 0.3], 0.1)
try:
    limit = redik.Collisions(robot, sphere, self_collisions=False)
    task = redik.ClearanceTask(robot, sphere, self_collisions=False)
    distance = CollisionPairs(robot, sphere, self_collisions=False).signed_distances(robot.kinematics([0.0]))
except redik.RedikError as error:
    print(json.dumps({"error": type(error).__name__, "message": str(error)}))
    raise SystemExit
print(json.dumps({"distance": distance.tolist()}))
"""


def test_a_urdf_with_a_flat_collision_mesh_works_under_collisions_and_clearance(tmp_path: Path) -> None:
    """Collisions and ClearanceTask build hulls by default: this crashed in coal's qhull."""
    urdf = tmp_path / "flat_arm.urdf"
    urdf.write_text(_FLAT_ARM.format(mesh=_plate(tmp_path / "flat.stl")))
    outcome = _in_a_fresh_interpreter(_URDF_DISTANCES, urdf)
    # The plate spans x in [0.5, 1.5], y in [0, 1] at z = 0; the sphere's centre is 0.3 above it.
    np.testing.assert_allclose(outcome.get("distance"), [0.2], atol=1e-7, err_msg=str(outcome))


@pytest.mark.parametrize("convex", [True, False])
def test_a_mesh_on_a_line_is_refused_by_name(tmp_path: Path, convex: bool) -> None:
    """Four collinear vertices: no hull, and coal's distance to its triangles was -0.1 everywhere."""
    line = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [3.0, 0.0, 0.0]]
    outcome = _obstacle(_stl(tmp_path / "line.stl", line, [[0, 1, 2], [1, 2, 3]]), convex)
    assert outcome.get("error") == "InvalidInput", outcome
    assert "line.stl" in str(outcome["message"]) and "on a line" in str(outcome["message"])


@pytest.mark.parametrize("convex", [True, False])
@pytest.mark.parametrize("value", ["nan", "inf"])
def test_a_non_finite_vertex_is_refused_by_name(tmp_path: Path, convex: bool, value: str) -> None:
    """A NaN crashed qhull, and reached numpy's SVD (LinAlgError) or coal's distances without a hull."""
    path = _plate(tmp_path / "bad.stl", 0.5)
    path.write_text(path.read_text().replace("vertex 1.0 0.0 0.0", f"vertex {value} 0.0 0.0", 1))
    outcome = _obstacle(path, convex)
    assert outcome.get("error") == "InvalidInput", outcome
    assert "bad.stl" in str(outcome["message"]) and "not finite" in str(outcome["message"])


def test_a_triangle_without_area_is_dropped(tmp_path: Path) -> None:
    """coal's distance to a zero-area triangle is wrong: the sphere at (3, 0.5, 0) was at -0.1, not 1.9."""
    vertices = [*PLATE, [2.0, 0.0, 0.0]]
    path = _stl(tmp_path / "sliver.stl", vertices, [*PLATE_TRIANGLES, [0, 1, 4]])
    obstacle = Obstacle.mesh(path)
    assert obstacle.geometry.num_tris == 2
    for centre, expected in _PROBES:
        result = coal.DistanceResult()
        placed = coal.Transform3s(np.eye(3), np.array(centre))
        sphere = coal.Sphere(0.1)
        coal.distance(obstacle.geometry, coal.Transform3s(), sphere, placed, coal.DistanceRequest(), result)
        assert result.min_distance == pytest.approx(expected, abs=1e-9), centre


def test_a_users_coal_mesh_is_checked_like_a_file(tmp_path: Path) -> None:
    mesh = coal.BVHModelOBBRSS()
    mesh.beginModel(0, 0)
    mesh.addVertices(np.array([*PLATE, [np.nan, 0.0, 0.0]]))
    mesh.addTriangles(np.array([*PLATE_TRIANGLES, [0, 1, 4]]))
    mesh.endModel()
    with pytest.raises(redik.InvalidInput, match=r"shelf.*vertex 4 .* not finite"):
        Obstacle(mesh, np.eye(4), name="shelf")


def test_a_urdf_mesh_with_a_nan_vertex_is_refused_with_its_link(tmp_path: Path) -> None:
    mesh = _plate(tmp_path / "plate.stl", 0.5)
    mesh.write_text(mesh.read_text().replace("vertex 1.0 0.0 0.0", "vertex nan 0.0 0.0", 1))
    urdf = tmp_path / "flat_arm.urdf"
    urdf.write_text(_FLAT_ARM.format(mesh=mesh))
    outcome = _in_a_fresh_interpreter(_URDF_DISTANCES, urdf)
    assert outcome.get("error") == "InvalidInput", outcome
    for needle in ("link 'arm'", "plate.stl", "not finite"):
        assert needle in str(outcome["message"]), outcome


def test_the_pairs_of_a_flat_mesh_without_hulls_are_the_same(tmp_path: Path) -> None:
    """convex=False reads the plate's triangles, as the hull's fallback does."""
    urdf = tmp_path / "flat_arm.urdf"
    urdf.write_text(_FLAT_ARM.format(mesh=_plate(tmp_path / "flat.stl")))
    robot = redik.load(urdf)
    sphere = Obstacle.sphere([1.0, 0.5, 0.3], 0.1)
    pairs = CollisionPairs(robot, sphere, self_collisions=False, convex=False)
    np.testing.assert_allclose(pairs.signed_distances(robot.kinematics([0.0])), [0.2], atol=1e-9)
