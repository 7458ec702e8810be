"""The URDF of a redik robot, rewritten for MuJoCo's URDF compiler.

MuJoCo compiles URDF directly, but it sees the whole file, while a
``redik.Robot`` may be cut to a chain (``tip=``, ``base=``) with
every other joint locked. ``prepare`` makes the two agree:

- a joint that the robot locked becomes a ``fixed`` joint, placed where
  the robot holds it (the placement of its child link relative to its
  parent link, read from the robot's Pinocchio model), so that MuJoCo has
  exactly the robot's degrees of freedom;
- the visual and collision elements are dropped: redik's viewer draws the
  visuals, and ``redik.sim.MujocoArm`` gives MuJoCo the robot's own
  collision geometry, the shapes and meshes that Pinocchio loaded and that
  ``redik.Collisions`` measures;
- MuJoCo is told to keep every link a body of its own (``fusestatic="false"``),
  so that every link can be found by name, and to take each link's inertia
  from its ``<inertial>`` alone, as Pinocchio does.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass
from pathlib import Path

import pinocchio as pin

from ..errors import InvalidInput, URDFError
from ..model import Robot

# The children of a moving joint that a fixed joint does not have.
_MOTION_ELEMENTS = ("axis", "limit", "dynamics", "mimic", "calibration", "safety_controller")


@dataclass(frozen=True)
class Joint:
    """A joint of the URDF that moves in the robot, under its two names."""

    urdf: str
    """Its name in the URDF, which MuJoCo keeps."""
    redik: str
    """Its name in the robot's model (Pinocchio renames a joint that shares a link's name)."""


@dataclass(frozen=True)
class Prepared:
    """A URDF that MuJoCo compiles into the robot's degrees of freedom."""

    text: str
    """The URDF text, for ``mujoco.MjSpec.from_string``."""
    joints: tuple[Joint, ...]
    """The joints that move, in URDF order."""
    locked: tuple[str, ...]
    """The URDF joints that the robot locks, fixed here."""


def source_text(robot: Robot) -> tuple[str, str]:
    """The robot's URDF text, and how errors name it.

    Raises:
        InvalidInput: the robot was built from a Pinocchio model, with no URDF to compile.
    """
    if robot.urdf_path is not None:
        path = Path(robot.urdf_path)
        return path.read_text(encoding="utf-8"), os.fspath(path)
    if robot.source is not None and robot.source.kind == "text":
        return robot.source.value, "<URDF text>"
    raise InvalidInput(
        f"{robot!r} has no URDF (it was built from a Pinocchio model): load it with redik.load "
        "from a URDF file, URDF text or an example-robot-data name"
    )


def prepare(robot: Robot) -> Prepared:
    """The robot's URDF with its locked joints fixed and no geometry, for MuJoCo's URDF compiler.

    Raises:
        InvalidInput: the robot has no URDF, or stands on a free-flyer.
        URDFError: the file is not a URDF or not the robot's, or a joint that
            moves is of a type redik.sim cannot drive (floating, planar).
    """
    if any(joint.shortname() == "JointModelFreeFlyer" for joint in robot.model.joints):
        raise InvalidInput(
            f"{robot!r} stands on a free-flyer: redik.sim simulates fixed-base arms; "
            "load it without floating_base=True, or cut it to a chain with tip= and base="
        )
    text, where = source_text(robot)
    try:
        root = ElementTree.fromstring(text)
    except ElementTree.ParseError as exc:
        raise URDFError(where, f"is not XML: {exc}") from exc
    if root.tag != "robot":
        raise URDFError(where, f"its root element is <{root.tag}>, not a URDF's <robot>")
    joints, locked = _lock(robot, root, where)
    for link in root.iter("link"):
        for geometry in [*link.findall("visual"), *link.findall("collision")]:
            link.remove(geometry)
    compiler = ElementTree.SubElement(ElementTree.SubElement(root, "mujoco"), "compiler")
    compiler.attrib.update(fusestatic="false", inertiafromgeom="false")
    return Prepared(ElementTree.tostring(root, encoding="unicode"), joints, locked)


def _lock(robot: Robot, root: ElementTree.Element, where: str) -> tuple[tuple[Joint, ...], tuple[str, ...]]:
    """Fix, in place, the URDF joints that the robot locks; return the moving ones and the locked names.

    A joint moves in the robot when its child link hangs from another
    Pinocchio joint than its parent link does.
    """
    model = robot.model
    moving, locked = [], []
    for element in root.findall("joint"):
        kind = element.get("type", "")
        if kind == "fixed":
            continue
        name = element.get("name", "")
        parent, child = (_link_frame(robot, element, side, where) for side in ("parent", "child"))
        joint = model.frames[child].parentJoint
        if joint != model.frames[parent].parentJoint:
            if kind not in ("revolute", "continuous", "prismatic"):
                raise URDFError(
                    where,
                    f"joint {name!r} is {kind}: redik.sim drives revolute, continuous and prismatic "
                    "joints only; cut the robot to a chain without it (tip=, base=)",
                )
            moving.append(Joint(name, model.names[joint]))
            continue
        placement = model.frames[parent].placement.inverse() * model.frames[child].placement
        element.set("type", "fixed")
        for tag in _MOTION_ELEMENTS:
            for child_element in element.findall(tag):
                element.remove(child_element)
        origin = element.find("origin")
        if origin is None:
            origin = ElementTree.SubElement(element, "origin")
        origin.set("xyz", " ".join(repr(float(x)) for x in placement.translation))
        origin.set("rpy", " ".join(repr(float(x)) for x in pin.rpy.matrixToRpy(placement.rotation)))
        locked.append(name)
    return tuple(moving), tuple(locked)


def _link_frame(robot: Robot, joint: ElementTree.Element, side: str, where: str) -> int:
    element = joint.find(side)
    link = "" if element is None else element.get("link", "")
    if not robot.model.existFrame(link, pin.FrameType.BODY):
        raise URDFError(
            where,
            f"the {side} link {link!r} of joint {joint.get('name')!r} is not in {robot!r}: "
            "the robot was loaded from another URDF",
        )
    return int(robot.model.getFrameId(link, pin.FrameType.BODY))
