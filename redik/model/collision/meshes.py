"""Triangle meshes as coal needs them: finite vertices, triangles with an area, hulls only of solids.

coal takes any mesh, and three kinds of mesh crash the interpreter or give
wrong distances:

- **A vertex that is NaN or infinite.** qhull crashes on it, the bounding
  capsules of [`bounds`][redik.model.collision.bounds] fail in numpy's SVD, and coal's distances are not
  numbers. Such a mesh is refused, naming the vertex.
- **A triangle without area** (its corners on one line). coal's distance to
  one is wrong: it reports contact wherever the other body is (a sphere 0.5 m
  from Romeo's hand, whose collision mesh holds 14 such triangles among 32 442,
  came out at -0.01 m). These triangles are dropped. In a closed mesh their
  edges are edges of their neighbours, so nothing is lost; a segment that only
  such a triangle draws is. A mesh left with no triangle, every vertex on one
  line or at one point, bounds no surface and is refused.
- **A hull of vertices in a plane.** coal's qhull crashes the interpreter
  (a segmentation fault) on them: on flat plates, and on plates thinner than
  about 5e-8 of their extent (measured on random plates, rods and strips).
  Below `FLAT` of its extent, a mesh asked for a hull keeps its own
  triangles instead: a flat body has no inside for a hull to fill, and the
  distance to its triangles is exact (unsigned across the plate, as for any mesh).
"""

from __future__ import annotations

import coal
import numpy as np

from ...errors import InvalidInput

FLAT = 1e-6
"""A mesh thinner than this, relative to its extent, gets no hull: 20 times the thickest qhull crashed on."""

SLIVER = 1e-12
"""A triangle whose height is at most this times its longest edge has no area for coal, and is dropped."""


def checked_mesh(mesh: coal.BVHModelBase, name: str) -> coal.BVHModelBase:
    """``mesh``, or a copy without its triangles of no area, once its vertices are checked finite.

    Args:
        mesh: a coal triangle mesh.
        name: how errors call it (``"mesh file 'shelf.stl'"``).

    Raises:
        InvalidInput: a vertex is not finite, or no triangle has an area.
    """
    vertices = finite_vertices(np.asarray(mesh.vertices()), name)
    triangles = np.array(
        [[triangle[0], triangle[1], triangle[2]] for triangle in map(mesh.tri_indices, range(mesh.num_tris))],
        dtype=np.int64,
    ).reshape(-1, 3)
    corners = vertices[triangles]
    edges = corners - np.roll(corners, 1, axis=1)
    longest = np.linalg.norm(edges, axis=2).max(axis=1, initial=0.0)
    doubled_area = np.linalg.norm(np.cross(edges[:, 0], edges[:, 1]), axis=1)
    kept = doubled_area > SLIVER * longest**2
    if not kept.any():
        raise InvalidInput(
            f"{name}: none of its {len(triangles)} triangles has an area (its vertices lie on a line, "
            "or at one point), so it bounds no surface that coal can measure; for a segment, use a "
            "capsule (redik.Obstacle.capsule)"
        )
    if kept.all():
        return mesh
    copy = type(mesh)()
    copy.beginModel(int(kept.sum()), len(vertices))
    copy.addVertices(vertices)
    copy.addTriangles(triangles[kept])
    copy.endModel()
    return copy


def convex_hull(mesh: coal.BVHModelBase, name: str) -> coal.ConvexBase | coal.BVHModelBase:
    """The convex hull of a triangle mesh (built once, kept by the mesh), or the mesh itself if it is flat.

    Args:
        mesh: a coal triangle mesh.
        name: how errors call it.

    Raises:
        InvalidInput: as `checked_mesh`.
    """
    if mesh.convex is not None:
        return mesh.convex
    vertices = finite_vertices(np.asarray(mesh.vertices()), name)
    offsets = vertices - vertices.mean(axis=0)
    axes = np.linalg.svd(offsets, full_matrices=False)[2]
    widths = np.ptp(offsets @ axes.T, axis=0)
    # Fewer than three vertices leave fewer than three axes: no extent across them.
    if widths.size < 3 or widths[2] <= FLAT * widths[0]:
        return checked_mesh(mesh, name)
    mesh.buildConvexHull(False, "Qt")
    return mesh.convex


def finite_vertices(vertices: np.ndarray, name: str) -> np.ndarray:
    """``vertices`` (n, 3), once checked to be finite.

    Raises:
        InvalidInput: one is NaN or infinite; the message gives the first.
    """
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        index = int(np.argmax(bad))
        raise InvalidInput(
            f"{name}: vertex {index} {vertices[index].tolist()} is not finite: "
            "coal's hulls and distances need finite vertices"
        )
    return vertices
