r"""Lower bounds on the distances of pairs of bodies, to spare coal the pairs that are far apart.

Every body gets a *bounding capsule* in its own frame, a segment
$[a_0, a_1]$ and a radius r such that each point of the body lies
within r of the segment ([`bounding_capsule`][]; exact for spheres and
capsules). At a configuration the segments are placed with the bodies. For
a unit direction n, the *gap* of a pair along n is how far the first body's
bounding set lies beyond the second's along n:

$$
g_n = \min_{x \in A'} n \cdot x - \max_{y \in B'} n \cdot y,
$$

for capsules $\min(n \cdot a_0, n \cdot a_1) - r_a - \max(n \cdot b_0,
n \cdot b_1) - r_b$. The bound of the pair is

$$
\ell = \max_n g_n - \epsilon
$$

over a few directions: the one between the segments' nearest points (for
two capsules, $g_n$ there is their distance), and, where a body is a
box, its three face normals with the box itself for its bounding set (for a
plate beside a link, the face normal gives the gap that a capsule around
the plate cannot).

**Claim.** If $\ell \ge \max(w, 0)$, coal's distance d of the pair is
at least w: the pair cannot be among those closer than w.

*Proof.* For the direction that gives $\ell$, every point of the
first body (inside $A'$) lies at least $\ell + \epsilon \ge 0$
beyond every point of the second (inside $B'$) along n, so the bodies
do not overlap and every pair of their points is at least that far apart:
the true distance is at least $\ell + \epsilon \ge w + \epsilon$.
coal's distance is the true one to its tolerance
(`TOLERANCE`, 1e-12 relative), and $\ell$ is
computed with rounding errors of a few 1e-16 of the coordinates;
[`SLACK`][redik.model.collision.bounds.SLACK] = $\epsilon$ = 1e-9 m exceeds both for any scene within
kilometres of the origin. So $d \ge w$. □

So the cull keeps exactly the pairs that the full pass would report closer
than w, with the same coal distances; and for a pair it leaves out,
$\ell$ is a lower bound of d that
[`Collisions.admit`][redik.limits.base.NativeLimit.admit] may use where a lower bound decides. The
directions only make the bound tighter or looser, never wrong.

A body whose shape is unbounded (a half-space, a plane) gets an infinite
radius: its pairs are always measured. The capsules are found here, once per
body; the bounds are computed at every configuration in C++
(``native/collision/bounds.hpp``).
"""

from __future__ import annotations

import coal
import numpy as np
import pinocchio as pin

from ... import _native

SLACK: float = _native.collision.SLACK
"""1e-9 m, taken off every bound: above coal's tolerance and the rounding of the bound (see the module)."""


def bounding_capsule(shape: coal.CollisionGeometry) -> tuple[np.ndarray, float]:
    """A segment (2, 3) in the shape's frame and a radius such that the shape lies within the radius of it.

    Exact for spheres and capsules, tight for cylinders and cones; for boxes,
    convex hulls and meshes, along the principal axis of their vertices
    ([`capsule_around`][]); for other shapes, the sphere around their local
    bounding box. Infinite for unbounded shapes. coal's swept-sphere radius
    of a primitive, which inflates it, is added.
    """
    axis = np.array([0.0, 0.0, 1.0])
    if isinstance(shape, coal.Sphere):
        segment, radius = np.zeros((2, 3)), float(shape.radius)
    elif isinstance(shape, (coal.Capsule, coal.Cylinder, coal.Cone)):
        segment, radius = np.outer([-shape.halfLength, shape.halfLength], axis), float(shape.radius)
    elif isinstance(shape, coal.Box):
        corners = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
        segment, radius = capsule_around(corners * shape.halfSide)
    elif isinstance(shape, coal.BVHModelBase):
        segment, radius = capsule_around(np.asarray(shape.vertices()))
    elif isinstance(shape, coal.ConvexBase):
        segment, radius = capsule_around(np.asarray(shape.points()))
    else:
        shape.computeLocalAABB()
        center = np.asarray(shape.aabb_center, dtype=float)
        radius = float(shape.aabb_radius)
        finite = np.isfinite(radius) and np.isfinite(center).all()
        segment, radius = (np.array([center, center]), radius) if finite else (np.zeros((2, 3)), np.inf)
    swept = float(shape.getSweptSphereRadius()) if isinstance(shape, coal.ShapeBase) else 0.0
    return segment, radius + swept


def capsule_around(points: np.ndarray) -> tuple[np.ndarray, float]:
    """The segment (2, 3) and radius of a capsule that holds every one of ``points`` (N, 3).

    The segment lies on the principal axis of the points, through their
    centroid; the radius is the largest distance of a point from that axis,
    and each end reaches just far enough that every point lies within the
    radius of the segment.
    """
    center = points.mean(axis=0)
    offsets = points - center
    axis = np.linalg.svd(offsets, full_matrices=False)[2][0]
    along = offsets @ axis
    across = np.linalg.norm(offsets - np.outer(along, axis), axis=1)
    radius = float(across.max())
    # A point at ``along`` a, ``across`` e is within the radius of [low, high] if low <= a + room and
    # a - room <= high, room = sqrt(r^2 - e^2); when no segment needs length, one point serves.
    room = np.sqrt(np.maximum(radius**2 - across**2, 0.0))
    high, low = float((along - room).max()), float((along + room).min())
    if low > high:
        low = high = 0.5 * (low + high)
    return center + np.outer([low, high], axis), radius


def bounding_shapes(model: pin.GeometryModel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every object's bounding capsule ([`bounding_capsule`][]) and, for a box, its half sides.

    Returns the segments' two ends (g, 6), the radii (g,) and the half sides
    (g, 3), zero for every object that is not a box (coal's swept-sphere
    radius, which rounds a box, is added to them).
    """
    capsules = [bounding_capsule(item.geometry) for item in model.geometryObjects]
    segments = np.array([segment.ravel() for segment, _ in capsules]).reshape(-1, 6)
    boxes = np.zeros((model.ngeoms, 3))
    for index, item in enumerate(model.geometryObjects):
        if isinstance(item.geometry, coal.Box):
            boxes[index] = np.asarray(item.geometry.halfSide) + item.geometry.getSweptSphereRadius()
    return segments, np.array([radius for _, radius in capsules]), boxes
