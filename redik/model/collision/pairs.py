"""The robot's collision geometry, and which of its links can collide with each other.

A robot's collision geometry is the ``<collision>`` elements of its URDF,
loaded by [`redik.load`][redik.load] into ``robot.collision_model`` (a Pinocchio
``GeometryModel``). Each geometry object hangs from a link (a body frame)
and moves with a joint; a link may carry several objects (the Panda's
fingers are four boxes each).

The self-collision pairs are every pair of links minus the *adjacent* ones
(on the same joint, so rigidly attached, or on two joints one of which is the
parent of the other, with a joint between them) minus the pairs that the
robot's SRDF disables (``<disable_collisions link1= link2=>``: pairs that
never or always touch), or a user's list of link pairs.

An SRDF given with ``srdf=`` must name links of the robot: a name it lacks
(a typo, or the SRDF of another robot) is refused, where Pinocchio would
ignore it and leave the pair it meant to disable. The SRDF that
example-robot-data ships is shared by the variants of a robot (``talos_arm``
reads ``talos.srdf``), so its entries for links the robot lacks are skipped.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import os
from collections.abc import Sequence
from pathlib import Path

import coal
import pinocchio as pin

from ...errors import InvalidInput, URDFError, closest
from ..robot import Robot
from ..validation import parse
from .meshes import checked_mesh, convex_hull

LinkPairs = Sequence[tuple[str, str]]


def robot_geometry(
    robot: Robot, geometry: pin.GeometryModel | None = None, *, convex: bool = True
) -> pin.GeometryModel:
    """A new GeometryModel with a copy of each of the robot's collision objects, without pairs.

    Args:
        robot: the robot.
        geometry: its collision geometry (default: ``robot.collision_model``).
        convex: replace every mesh by its convex hull (coal's qhull): GJK
            then gives smooth, signed distances (with a penetration depth
            inside) and runs faster. A hull contains its mesh, so distances
            to it are never larger than to the mesh; collision meshes are
            usually convex already (the Panda's and the UR5's are). A flat
            mesh has no hull and keeps its triangles (see `meshes`).

    Raises:
        InvalidInput: an object hangs from a joint or frame the robot does
            not have, or a mesh has a vertex that is not finite or no
            triangle with an area.
    """
    source = robot.collision_model if geometry is None else geometry
    if not isinstance(source, pin.GeometryModel):
        raise InvalidInput(f"geometry must be a pinocchio.GeometryModel, got {type(source).__name__}")
    model = robot.model
    copy = pin.GeometryModel()
    for index, item in enumerate(source.geometryObjects):
        if not (0 <= item.parentJoint < model.njoints and 0 <= item.parentFrame < model.nframes):
            raise InvalidInput(
                f"collision object {index} ({item.name!r}) hangs from joint {item.parentJoint} and "
                f"frame {item.parentFrame}, which {robot.name!r} does not have"
            )
        shape = item.geometry
        if isinstance(shape, coal.BVHModelBase):
            label = f"collision object {item.name!r} of link {link_name(robot, item)!r} ({item.meshPath})"
            shape = convex_hull(shape, label) if convex else checked_mesh(shape, label)
        copy.addGeometryObject(
            pin.GeometryObject(item.name, item.parentJoint, item.parentFrame, item.placement, shape)
        )
    return copy


def link_name(robot: Robot, item: pin.GeometryObject) -> str:
    """The name of the link a geometry object hangs from: its parent frame, else its joint."""
    frame = robot.model.frames[item.parentFrame]
    return str(frame.name if frame.parentJoint == item.parentJoint else robot.model.names[item.parentJoint])


def srdf_path(robot: Robot) -> Path | None:
    """The SRDF that example-robot-data ships for the robot, or ``srdf/<name>.srdf`` beside its ``urdf/``.

    ``None`` when there is none, or the robot was not loaded from a URDF.
    """
    if robot.urdf_path is None:
        return None
    urdf = Path(robot.urdf_path)
    candidates = [urdf.parent.parent / "srdf" / f"{urdf.stem}.srdf"]
    from example_robot_data.robots_loader import ROBOTS

    loader = ROBOTS.get(robot.name)
    if loader is not None and loader.srdf_filename and loader.urdf_filename == urdf.name:
        # The loader's layout: <package>/<urdf_subpath>/<urdf> and <package>/<srdf_subpath>/<srdf>.
        package = urdf.parents[len(Path(loader.urdf_subpath).parts)]
        candidates.insert(0, package / loader.srdf_subpath / loader.srdf_filename)
    return next((path for path in candidates if path.is_file()), None)


def adjacent(robot: Robot, joint_a: int, joint_b: int) -> bool:
    """Whether two joints move the same body, or one is the parent of the other."""
    parents = robot.model.parents
    return joint_a == joint_b or parents[joint_a] == joint_b or parents[joint_b] == joint_a


def self_pairs(
    robot: Robot,
    geometry: pin.GeometryModel,
    self_collisions: bool | LinkPairs,
    srdf: str | os.PathLike[str] | None = None,
) -> list[tuple[int, int]]:
    """The pairs of geometry objects (index, index), first < second, that may collide with each other.

    Args:
        robot: the robot the geometry belongs to.
        geometry: its collision objects (from [`robot_geometry`][]); it is
            left without collision pairs.
        self_collisions: ``True`` for the pairs of the module documentation,
            ``False`` for none, or a list of link pairs ``[("link_a",
            "link_b"), ...]``: every object of one against every object of the other.
        srdf: the SRDF whose disabled pairs are dropped when
            ``self_collisions`` is ``True`` (default: [`srdf_path`][redik.model.collision.pairs.srdf_path]).
    """
    if self_collisions is False:
        return []
    if geometry.ngeoms == 0:
        raise InvalidInput(
            f"{robot.name!r} has no collision geometry (no <collision> element in its URDF, or "
            "meshes that could not be loaded), so it has no self-collision pair: pass "
            "self_collisions=False, or a GeometryModel as geometry="
        )
    if self_collisions is True:
        return _default_pairs(robot, geometry, srdf)
    return _listed_pairs(robot, geometry, self_collisions)


def _default_pairs(
    robot: Robot, geometry: pin.GeometryModel, srdf: str | os.PathLike[str] | None
) -> list[tuple[int, int]]:
    joints = [item.parentJoint for item in geometry.geometryObjects]
    for first, second in itertools.combinations(range(geometry.ngeoms), 2):
        if not adjacent(robot, joints[first], joints[second]):
            geometry.addCollisionPair(pin.CollisionPair(first, second))
    path = srdf_path(robot) if srdf is None else Path(srdf)
    if path is not None:
        where = os.fspath(path)
        if not path.is_file():
            raise URDFError(where, "no such SRDF file")
        if srdf is not None:
            _check_srdf_links(robot, path)
        try:
            with contextlib.redirect_stderr(io.StringIO()):
                pin.removeCollisionPairs(robot.model, geometry, where)
        except Exception as exc:  # Boost.Python: malformed XML, unknown links.
            raise URDFError(where, f"Pinocchio cannot read its disabled collision pairs ({exc})") from exc
    pairs = sorted((int(pair.first), int(pair.second)) for pair in geometry.collisionPairs)
    geometry.removeAllCollisionPairs()
    return pairs


def _check_srdf_links(robot: Robot, path: Path) -> None:
    """Refuse an SRDF whose ``<disable_collisions>`` names a link the robot does not have."""
    where = os.fspath(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise URDFError(where, f"cannot be read ({exc})") from exc
    links = {frame.name for frame in robot.model.frames if frame.type == pin.FrameType.BODY}
    for position, element in enumerate(parse(text, where).iter("disable_collisions")):
        for attribute in ("link1", "link2"):
            link = element.get(attribute)
            if link not in links:
                raise URDFError(
                    where,
                    f"<disable_collisions> number {position + 1} has {attribute}={link!r}, but "
                    f"{robot.name!r} has no such link (closest: {', '.join(closest(str(link), links))}); "
                    "fix the name, or remove the entry",
                )


def _listed_pairs(robot: Robot, geometry: pin.GeometryModel, links: LinkPairs) -> list[tuple[int, int]]:
    objects: dict[str, list[int]] = {}
    for index, item in enumerate(geometry.geometryObjects):
        objects.setdefault(link_name(robot, item), []).append(index)
    if isinstance(links, (str, bytes)) or not isinstance(links, Sequence):
        raise InvalidInput(
            "self_collisions must be True, False or a list of link pairs [(link_a, link_b), ...], "
            f"got {links!r}"
        )
    pairs: set[tuple[int, int]] = set()
    for position, pair in enumerate(links):
        if isinstance(pair, str) or not isinstance(pair, Sequence) or len(pair) != 2:
            raise InvalidInput(f"self_collisions[{position}] must be a pair of link names, got {pair!r}")
        for link in pair:
            if link not in objects:
                where = "has no collision geometry" if link in robot.frame_names else "is not a link"
                raise InvalidInput(
                    f"self_collisions[{position}]: {link!r} {where} of {robot.name!r}; closest links "
                    f"with collision geometry: {', '.join(closest(str(link), objects))}"
                )
        first, second = objects[pair[0]], objects[pair[1]]
        if geometry.geometryObjects[first[0]].parentJoint == geometry.geometryObjects[second[0]].parentJoint:
            raise InvalidInput(
                f"self_collisions[{position}]: {pair[0]!r} and {pair[1]!r} move with the same joint, "
                "so their distance never changes"
            )
        pairs.update((min(a, b), max(a, b)) for a in first for b in second)
    return sorted(pairs)
