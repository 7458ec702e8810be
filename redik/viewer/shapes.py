"""Shapes the viewer draws beside the robot: arrows, ellipsoids, labels, stand-in geometry.

Pure geometry in, meshcat objects (or Pinocchio geometry models) out; the
[`Viewer`][redik.viewer.Viewer] decides where they go.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import coal
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin

Y_AXIS = np.array([0.0, 1.0, 0.0])
Z_AXIS = np.array([0.0, 0.0, 1.0])


def hex_color(rgb: np.ndarray) -> int:
    """An RGB triple in [0, 1] as the 0xRRGGBB integer three.js expects."""
    red, green, blue = (round(255 * float(np.clip(c, 0.0, 1.0))) for c in rgb[:3])
    return (red << 16) | (green << 8) | blue


def material(rgb: np.ndarray, opacity: float = 1.0, *, overlay: bool = False) -> mg.GenericMaterial:
    """A Phong material; an ``overlay`` one ignores depth, so nothing in front can hide it.

    An overlay is drawn with the see-through objects, which three.js draws
    after the opaque ones, so that its draw order puts it over both.
    """
    extra = {"depthTest": False, "depthWrite": False, "transparent": True} if overlay else {}
    return mg.MeshPhongMaterial(color=hex_color(rgb), opacity=float(opacity), **extra)


class Overlay(mg.Mesh):
    """A mesh drawn after the scene, in ``order``: with an overlay material it shows through the robot."""

    def __init__(self, geometry: mg.Geometry, paint: mg.GenericMaterial, order: int) -> None:
        super().__init__(geometry, paint)
        self.order = order

    def lower(self) -> dict[str, Any]:
        """meshcat's mesh JSON with three.js's ``renderOrder``."""
        data: dict[str, Any] = super().lower()
        data["object"]["renderOrder"] = self.order
        return data


def homogeneous(rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """The (4, 4) matrix of a rotation (3, 3) and a translation (3,)."""
    matrix = np.eye(4)
    matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


def rotation_between(source: np.ndarray, direction: np.ndarray) -> np.ndarray:
    """The smallest rotation (3, 3) that turns unit vector ``source`` onto ``direction``."""
    quaternion = pin.Quaternion.FromTwoVectors(source, direction / np.linalg.norm(direction))
    return np.array(quaternion.toRotationMatrix())


@dataclass(frozen=True)
class Part:
    """One mesh of a compound shape, placed in the shape's own frame."""

    name: str
    geometry: mg.Geometry
    material: mg.GenericMaterial
    placement: np.ndarray = field(default_factory=lambda: np.eye(4))
    """(4, 4) pose of the mesh in the shape's frame."""
    order: int | None = None
    """Draw order of an `Overlay` (with an overlay material); None for an ordinary mesh."""

    def mesh(self) -> mg.Mesh:
        """The meshcat object to draw."""
        if self.order is None:
            return mg.Mesh(self.geometry, self.material)
        return Overlay(self.geometry, self.material, self.order)


def arrow(length: float, radius: float, rgb: np.ndarray) -> list[Part]:
    """An arrow along +y from the origin: a shaft and a cone head, ``length`` long in all."""
    head = min(0.35 * length, 6.0 * radius)
    shaft = length - head
    paint = material(rgb)
    parts = [Part("head", mg.Cylinder(head, radiusTop=0.0, radiusBottom=2.2 * radius), paint,
                  homogeneous(np.eye(3), (shaft + 0.5 * head) * Y_AXIS))]  # fmt: skip
    if shaft > 0.0:
        parts.append(
            Part("shaft", mg.Cylinder(shaft, radius), paint, homogeneous(np.eye(3), 0.5 * shaft * Y_AXIS))
        )
    return parts


def rod(
    start: np.ndarray, stop: np.ndarray, radius: float, paint: mg.GenericMaterial, name: str,
    order: int | None = None,
) -> Part:  # fmt: skip
    """A cylinder from ``start`` to ``stop`` (3,), for axes and segments."""
    span = stop - start
    return Part(
        name,
        mg.Cylinder(float(np.linalg.norm(span)), radius),
        paint,
        homogeneous(rotation_between(Y_AXIS, span), 0.5 * (start + stop)),
        order,
    )


def principal_frame(axes: np.ndarray) -> np.ndarray:
    """A proper rotation (3, 3) whose first k columns are the k orthonormal ``axes`` (3, k), up to sign.

    The remaining columns complete them to a right-handed basis, so that an
    ellipsoid of rank k < 3 can be drawn flat in the span of its axes.
    """
    basis, _ = np.linalg.qr(np.hstack([axes, np.eye(3)]))
    basis = basis[:, :3]
    if np.linalg.det(basis) < 0.0:
        basis[:, 2] *= -1.0
    return basis


def ellipsoid_radii(lengths: np.ndarray, thickness: float) -> np.ndarray:
    """Semi-axes (3,): the given lengths, then ``thickness`` along the directions without motion."""
    radii = np.full(3, thickness)
    radii[: lengths.size] = np.maximum(lengths, thickness)
    return radii


class TextSprite(mg.Object):
    """A text label that always faces the camera (a three.js ``Sprite``).

    meshcat draws ``_text`` textures on a 256x256 canvas, shrinking the font
    until the text fits its width; the sprite is ``size`` metres square.
    """

    _type = "Sprite"

    def __init__(self, text: str, size: float, font_size: int = 56) -> None:
        super().__init__(mg.Sphere(1.0), mg.MeshBasicMaterial())
        self.text = text
        self.size = size
        self.font_size = font_size

    def lower(self) -> dict[str, Any]:
        """The three.js JSON of the sprite, its material and its text texture."""
        texture = mg.GenericTexture(
            {"type": "_text", "text": self.text, "font_size": self.font_size, "font_face": "sans-serif"}
        )
        paint = {
            "uuid": self.material.uuid,
            "type": "SpriteMaterial",
            "map": texture.uuid,
            "transparent": True,
            # Labels stay readable in front of the robot that they name.
            "depthTest": False,
        }
        return {
            "metadata": {"version": 4.5, "type": "Object"},
            "geometries": [],
            "materials": [paint],
            "textures": [texture.lower({})],
            "object": {
                "uuid": self.uuid,
                "type": "Sprite",
                "material": self.material.uuid,
                "matrix": list(np.diag([self.size, self.size, self.size, 1.0]).flatten()),
                "renderOrder": 10,
            },
        }


def skeleton(model: pin.Model, radius: float) -> pin.GeometryModel:
    """Stand-in geometry for a robot without visual meshes: a ball per joint, a rod per link.

    Rods join each joint to its children and to the fixed frames (tool
    points) hung on it, in the parent joint's frame, so Pinocchio places them
    like any other visual geometry.
    """
    geometry = pin.GeometryModel()
    joint_color = np.array([0.15, 0.15, 0.18, 1.0])
    link_color = np.array([0.55, 0.58, 0.65, 1.0])

    def add(name: str, joint: int, placement: pin.SE3, shape: coal.ShapeBase, color: np.ndarray) -> None:
        geometry_object = pin.GeometryObject(name, joint, placement, shape)
        geometry_object.meshColor = color
        geometry_object.overrideMaterial = True
        geometry.addGeometryObject(geometry_object)

    for joint in range(1, model.njoints):
        add(f"joint_{model.names[joint]}", joint, pin.SE3.Identity(), coal.Sphere(1.6 * radius), joint_color)
    links = [
        (int(model.parents[j]), model.jointPlacements[j].translation, model.names[j])
        for j in range(1, model.njoints)
    ]
    links += [
        (int(frame.parentJoint), frame.placement.translation, frame.name)
        for frame in model.frames
        if frame.type == pin.FrameType.FIXED_JOINT
    ]
    for parent, offset, name in links:
        length = float(np.linalg.norm(offset))
        if length < 1e-9:
            continue
        placement = pin.SE3(rotation_between(Z_AXIS, offset), 0.5 * np.asarray(offset))
        add(f"link_{name}", parent, placement, coal.Cylinder(radius, length), link_color)
    return geometry


def tinted(visual: pin.GeometryModel, rgba: np.ndarray) -> pin.GeometryModel:
    """A copy of a visual model drawn in one colour and opacity (a ghost).

    Mesh files are dropped so that meshcat draws the triangles Pinocchio
    loaded, in our colour: this meshcat cannot recolour Collada materials.
    """
    ghost = visual.copy()
    for geometry_object in ghost.geometryObjects:
        geometry_object.meshColor = np.asarray(rgba, dtype=float)
        geometry_object.overrideMaterial = True
        if isinstance(geometry_object.geometry, coal.BVHModelBase):
            geometry_object.meshPath = ""
    return ghost
