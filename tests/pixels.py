"""Where a robot should appear on screen: an independent pinhole model of meshcat's camera.

The browser tests compare what Chromium draws with what this module
predicts from the geometry alone: Pinocchio's placements, the visual
shapes (boxes, cylinders, spheres, and the triangles of meshes), and the
camera the viewer was told to use. three.js cameras look at their target
with z up here (meshcat turns its scene), with a 75 degree vertical field
of view and the page's aspect ratio.
"""

from __future__ import annotations

from io import BytesIO

import coal
import matplotlib.image
import numpy as np
import pinocchio as pin
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure

from redik.viewer.camera import CAMERA_FOV

PIXEL_THRESHOLD = 8
"""A pixel differs when a colour channel moves by more than this (of 255).

Two renders of one scene are identical here (SwiftShader is deterministic; a
test checks it), so any threshold above 0 rejects noise; 8 also rejects
rounding in the blends of see-through objects. It is safely below every
contrast that matters: the viewer's background has its blue channel at
least 0.09 (22 levels) above its red one everywhere, so a white, grey or
black surface (red = green = blue) differs from it by 11 levels or more in
one channel, and coloured surfaces by far more.
"""
EDGE = 2
"""Pixels of slack at every silhouette edge, for antialiasing and rasterisation rules."""


def image(png: bytes) -> np.ndarray:
    """A PNG as an (H, W, 3) array of 0..255 integers."""
    rgb = matplotlib.image.imread(BytesIO(png), format="png")[..., :3]
    return np.rint(255.0 * rgb).astype(np.int16)


def changed(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """(H, W) mask of the pixels that differ between two images."""
    return np.abs(first - second).max(axis=2) > PIXEL_THRESHOLD


class Camera:
    """meshcat's camera as the viewer set it: looking from ``position`` at ``target``."""

    def __init__(self, target: np.ndarray, position: np.ndarray, width: int, height: int) -> None:
        self.position = np.asarray(position, dtype=float)
        forward = np.asarray(target, dtype=float) - self.position
        self.forward = forward / np.linalg.norm(forward)
        right = np.cross(self.forward, [0.0, 0.0, 1.0])
        self.right = right / np.linalg.norm(right)
        self.up = np.cross(self.right, self.forward)
        self.width, self.height = width, height
        self.tan_half = np.tan(np.radians(0.5 * CAMERA_FOV))

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixel coordinates (N, 2), x right and y down, of world points (N, 3)."""
        offset = np.atleast_2d(points) - self.position
        depth = offset @ self.forward
        assert np.all(depth > 0.0), "a point lies behind the camera"
        aspect = self.width / self.height
        x = (offset @ self.right) / depth / (self.tan_half * aspect)
        y = (offset @ self.up) / depth / self.tan_half
        return np.stack([(x + 1.0) * 0.5 * self.width, (1.0 - y) * 0.5 * self.height], axis=1)


def rasterize(polygons: list[np.ndarray], width: int, height: int) -> np.ndarray:
    """(H, W) mask of the pixels inside any of the polygons (each (k, 2) in pixels), no antialiasing."""
    figure = Figure(figsize=(width / 100.0, height / 100.0), dpi=100)
    axes = figure.add_axes((0.0, 0.0, 1.0, 1.0))
    axes.set_xlim(0, width)
    axes.set_ylim(height, 0)
    axes.axis("off")
    axes.add_collection(PolyCollection(polygons, facecolors="black", edgecolors="none", antialiased=False))
    canvas = FigureCanvasAgg(figure)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., 0] < 128


def hull(points: np.ndarray) -> np.ndarray:
    """The convex hull (k, 2) of 2-D points, counter-clockwise (Andrew's monotone chain)."""
    ordered = points[np.lexsort((points[:, 1], points[:, 0]))]

    def chain(sequence: np.ndarray) -> list[np.ndarray]:
        kept: list[np.ndarray] = []
        for point in sequence:
            while len(kept) >= 2 and _turn(kept[-2], kept[-1], point) <= 0:
                kept.pop()
            kept.append(point)
        return kept

    lower, upper = chain(ordered), chain(ordered[::-1])
    return np.array(lower[:-1] + upper[:-1])


def _turn(origin: np.ndarray, first: np.ndarray, second: np.ndarray) -> float:
    """The z component of (first - origin) x (second - origin): > 0 for a left turn."""
    a, b = first - origin, second - origin
    return float(a[0] * b[1] - a[1] * b[0])


def sphere_points(radius: float, count: int = 600) -> np.ndarray:
    """Points (count, 3) spread over a sphere (a Fibonacci lattice)."""
    index = np.arange(count) + 0.5
    polar = np.arccos(1.0 - 2.0 * index / count)
    azimuth = np.pi * (1.0 + 5.0**0.5) * index
    return radius * np.stack(
        [np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), np.cos(polar)], axis=1
    )


def shape_points(geometry: coal.CollisionGeometry) -> np.ndarray:
    """Points (N, 3), in the shape's own frame, whose convex hull is a convex primitive."""
    if isinstance(geometry, coal.Box):
        return (
            np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * geometry.halfSide
        )
    if isinstance(geometry, coal.Cylinder):
        angle = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
        rim = np.stack([geometry.radius * np.cos(angle), geometry.radius * np.sin(angle)], axis=1)
        return np.vstack(
            [np.column_stack([rim, np.full(64, z)]) for z in (-geometry.halfLength, geometry.halfLength)]
        )
    if isinstance(geometry, coal.Sphere):
        return sphere_points(geometry.radius)
    raise TypeError(f"no points for {type(geometry).__name__}")


def silhouettes(
    model: pin.Model, visual: pin.GeometryModel, q: np.ndarray, camera: Camera
) -> dict[str, np.ndarray]:
    """Each visual geometry's (H, W) silhouette at configuration q."""
    data, geometry_data = model.createData(), visual.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, visual, geometry_data)
    masks = {}
    for index, geometry_object in enumerate(visual.geometryObjects):
        placement = geometry_data.oMg[index]
        shape = geometry_object.geometry
        if isinstance(shape, coal.BVHModelBase):
            # Pinocchio's mesh loader has already applied meshScale to the vertices (Talos's
            # right limbs are its left ones mirrored by a scale of (1, -1, 1)).
            vertices = np.asarray(shape.vertices())
            pixels = camera.project(vertices @ placement.rotation.T + placement.translation)
            triangles = np.array([[shape.tri_indices(i)[k] for k in range(3)] for i in range(shape.num_tris)])
            polygons = list(pixels[triangles])
        else:
            points = shape_points(shape) @ placement.rotation.T + placement.translation
            polygons = [hull(camera.project(points))]
        masks[geometry_object.name] = rasterize(polygons, camera.width, camera.height)
    return masks


def convex_silhouette(points: np.ndarray, camera: Camera) -> np.ndarray:
    """The (H, W) silhouette of the convex hull of world points (N, 3)."""
    return rasterize([hull(camera.project(points))], camera.width, camera.height)


def grow(mask: np.ndarray, pixels: int = EDGE) -> np.ndarray:
    """The mask dilated by a square of half-width ``pixels``."""
    grown = mask.copy()
    padded = np.pad(mask, pixels)
    height, width = mask.shape
    for dy in range(2 * pixels + 1):
        for dx in range(2 * pixels + 1):
            grown |= padded[dy : dy + height, dx : dx + width]
    return grown


def shrink(mask: np.ndarray, pixels: int = EDGE) -> np.ndarray:
    """The mask eroded by a square of half-width ``pixels``."""
    return ~grow(~mask, pixels)
