"""URDF validation: what Pinocchio's parser accepts without a word, checked before it sees the file.

Pinocchio builds a model from almost any XML that names links and joints. A
zero joint axis, a NaN in an origin, limits the wrong way round, a negative
mass, a joint cycle left out of the tree, or a file with no moving joint all
load silently, and then give wrong numbers or crash the interpreter on the
first Jacobian. [`validate`][redik.model.validation.validate] refuses each of them with a
[`URDFError`][redik.errors.URDFError] that names the joint or link and the
attribute, normalises non-unit axes, and returns the text Pinocchio is given.

The checks must read the robot that Pinocchio reads. Python's XML parser
expands the entities of a ``<!DOCTYPE>`` and applies its attribute defaults;
Pinocchio's (urdfdom, on TinyXML) does neither, so the two read two robots: an
entity holding the only moving joint gave ``Robot(nq=0)``, and the first
Jacobian crashed the interpreter. A URDF with a document type is refused.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ElementTree
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np

from ..errors import URDFError

#: Largest number of degrees of freedom redik loads. Pinocchio's Data holds
#: eight (nv, nv, nv) tensors of second-order derivatives, 64 nv^3 bytes: 0.5 GB
#: at nv = 200 and 64 GB for a 1000-joint chain, which then fails to allocate
#: after minutes. redik builds one Data per thread that uses the robot.
MAX_DOF = 200

#: Largest URDF text redik parses, in characters. The largest robot of
#: example-robot-data (tiago_dual) takes 0.2 MB.
MAX_CHARACTERS = 20_000_000

#: Most links redik loads. Pinocchio's parser takes time quadratic in the
#: number of frames: 0.3 s for 2000 links, 30 s for 16 000.
MAX_LINKS = 2000

#: Deepest nesting of elements redik parses. A URDF nests five deep
#: (robot, link, collision, geometry, mesh); the checks, and the writing of
#: the text Pinocchio reads, recurse through the elements.
MAX_DEPTH = 100

#: Most ``<visual>`` (and, apart, ``<collision>``) elements redik loads.
#: Pinocchio builds geometry in time that grows faster than quadratically
#: with their number: 1.6 s for 1000, 2.5 min for 4000.
MAX_GEOMETRIES = 500

JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed", "floating", "planar")
_DOF = {"revolute": 1, "continuous": 1, "prismatic": 1, "fixed": 0, "floating": 6, "planar": 3}
_AXIS_TYPES = {"revolute", "continuous", "prismatic", "planar"}

# Numeric attributes of each URDF element, with the number of values each holds.
_NUMBERS: dict[str, dict[str, int]] = {
    "origin": {"xyz": 3, "rpy": 3},
    "axis": {"xyz": 3},
    "limit": {"lower": 1, "upper": 1, "effort": 1, "velocity": 1},
    "mass": {"value": 1},
    "inertia": {name: 1 for name in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")},
    "mimic": {"multiplier": 1, "offset": 1},
    "dynamics": {"damping": 1, "friction": 1},
    "safety_controller": {"soft_lower_limit": 1, "soft_upper_limit": 1, "k_position": 1, "k_velocity": 1},
    "calibration": {"rising": 1, "falling": 1, "reference_position": 1},
    "box": {"size": 3},
    "cylinder": {"radius": 1, "length": 1},
    "capsule": {"radius": 1, "length": 1},
    "sphere": {"radius": 1},
    "mesh": {"scale": 3},
    "color": {"rgba": 4},
}
_DECIMAL = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_NOT_FINITE = re.compile(r"[+-]?(nan|inf|infinity)", re.IGNORECASE)


@dataclass(frozen=True)
class Mimic:
    """A ``<mimic>`` joint: ``q[joint] = multiplier * q[directing] + offset``."""

    joint: str
    directing: str
    multiplier: float
    offset: float
    lower: float
    """The mimic joint's own lower limit."""
    upper: float
    """The mimic joint's own upper limit."""


@dataclass(frozen=True)
class Description:
    """A URDF that passed [`validate`][redik.model.validation.validate]."""

    text: str
    """The URDF as Pinocchio must read it: non-unit axes normalised."""
    name: str
    """The ``<robot name>``."""
    dof: int
    """Degrees of freedom of the whole model, mimic joints excluded."""
    mimics: tuple[Mimic, ...]
    """The mimic joints, in the order of the file."""


def validate(text: str, where: str, root_dof: int = 0) -> Description:
    """Check URDF text before Pinocchio parses it.

    Args:
        text: the URDF XML.
        where: how errors name the URDF (its path, or ``"<URDF text>"``).
        root_dof: degrees of freedom of a root joint that the loader adds
            above the URDF's root link (6 for a free-flyer).

    Raises:
        URDFError: the text is not a URDF redik can use; the message names the
            offending joint or link and attribute.
    """
    if len(text) > MAX_CHARACTERS:
        raise URDFError(
            where,
            f"{len(text):,} characters, more than the {MAX_CHARACTERS:,} redik parses "
            "(the largest robot of example-robot-data takes 0.2 MB)",
        )
    # Text from a YAML block or a launch file often starts with a line break, before the <?xml ...?>.
    text = text.lstrip()
    root = parse(text, where)
    if root.tag != "robot":
        raise URDFError(where, f"the root element is <{root.tag}>, a URDF needs <robot>")
    links = _named(root, "link", where)
    joints = _named(root, "joint", where)
    if not links:
        raise URDFError(where, "it defines no link")
    for label, element in _owners(root, links, joints):
        _check_numbers(element, label, where)
    parent_of = _tree(links, joints, where)
    types = {name: _joint_type(joint, name, where) for name, joint in joints.items()}
    moved = _connected(links, parent_of, types, root_dof > 0, where)
    changed = False
    for name, joint in joints.items():
        if types[name] in _AXIS_TYPES:
            changed |= _normalise_axis(joint, name, where)
        if types[name] in {"revolute", "prismatic"}:
            _range(joint, name, where)
        if types[name] != "fixed":
            _rates(joint, name, where)
    # Only the links that some joint moves enter gravity and inertia, g(q) and M(q).
    for name in moved:
        _check_inertial(links[name], name, where)
    mimics = _mimics(joints, types, where)
    mimicking = {mimic.joint for mimic in mimics}
    dof = root_dof + sum(_DOF[kind] for name, kind in types.items() if name not in mimicking)
    if dof == 0:
        raise URDFError(where, "it has no moving joint: a robot needs at least one joint that is not fixed")
    if dof > MAX_DOF:
        raise URDFError(
            where,
            f"{dof} degrees of freedom, more than the {MAX_DOF} redik loads: Pinocchio's Data "
            f"holds (nv, nv, nv) tensors, 64 nv^3 bytes ({64 * dof**3 / 1e9:.3g} GB here)",
        )
    _check_counts(links, where)
    if changed:
        text = ElementTree.tostring(root, encoding="unicode")
    return Description(text, root.get("name", ""), dof, mimics)


def parse(text: str, where: str) -> ElementTree.Element:
    """The root element of XML text that Pinocchio's parsers read alike: without a document type.

    Raises:
        URDFError: the text is not well-formed, declares a ``<!DOCTYPE>`` or
            nests deeper than `MAX_DEPTH`.
    """
    parser = ElementTree.XMLParser(target=_Builder(where))
    try:
        parser.feed(text)
        root: ElementTree.Element = parser.close()
    except ElementTree.ParseError as exc:
        raise URDFError(where, f"not well-formed XML ({exc})") from exc
    return root


class _Builder(ElementTree.TreeBuilder):
    """The element tree of a URDF, refusing a document type and nesting deeper than `MAX_DEPTH`."""

    def __init__(self, where: str) -> None:
        super().__init__()
        self._where = where
        self._depth = 0

    def start(self, tag: str, attrs: dict[str, str]) -> ElementTree.Element:
        """Open an element."""
        self._depth += 1
        if self._depth > MAX_DEPTH:
            raise URDFError(
                self._where, f"<{tag}> is nested deeper than {MAX_DEPTH} elements (a URDF nests five deep)"
            )
        return super().start(tag, attrs)

    def end(self, tag: str) -> ElementTree.Element:
        """Close an element."""
        self._depth -= 1
        return super().end(tag)

    def doctype(self, name: str, pubid: str | None, system: str | None) -> None:
        """Refuse the document type, before its declarations are read."""
        raise URDFError(
            self._where,
            f"it declares a document type, <!DOCTYPE {name}>: Pinocchio's URDF parser expands none of "
            "its entities and applies none of its attribute defaults, so it would read another robot "
            "than redik's checks; expand them (xacro, or xmllint --noent) and remove the <!DOCTYPE>",
        )


def _named(root: ElementTree.Element, tag: str, where: str) -> dict[str, ElementTree.Element]:
    """The top-level elements ``<tag name=...>`` by name, refusing missing and repeated names."""
    elements: dict[str, ElementTree.Element] = {}
    for position, element in enumerate(root.findall(tag)):
        name = element.get("name")
        if not name:
            raise URDFError(where, f"<{tag}> number {position + 1} has no name attribute")
        if name in elements:
            raise URDFError(where, f"two {tag}s are called {name!r}")
        elements[name] = element
    return elements


def _check_counts(links: dict[str, ElementTree.Element], where: str) -> None:
    """Refuse a model too large for Pinocchio to build in seconds."""
    if len(links) > MAX_LINKS:
        raise URDFError(
            where,
            f"{len(links)} links, more than the {MAX_LINKS} redik loads: Pinocchio's parser "
            "takes time quadratic in the number of links (30 s for 16 000)",
        )
    for kind in ("visual", "collision"):
        count = sum(len(link.findall(kind)) for link in links.values())
        if count > MAX_GEOMETRIES:
            raise URDFError(
                where,
                f"{count} <{kind}> elements, more than the {MAX_GEOMETRIES} redik loads: Pinocchio "
                "builds geometry in time that grows faster than quadratically (2.5 min for 4000)",
            )


def _owners(
    root: ElementTree.Element,
    links: dict[str, ElementTree.Element],
    joints: dict[str, ElementTree.Element],
) -> Iterator[tuple[str, ElementTree.Element]]:
    """Every element whose numbers Pinocchio reads, with how an error names it."""
    for name, link in links.items():
        yield f"link {name!r}", link
    for name, joint in joints.items():
        yield f"joint {name!r}", joint
    for material in root.findall("material"):
        yield f"material {material.get('name', '')!r}", material


def _check_numbers(element: ElementTree.Element, label: str, where: str, path: str = "") -> None:
    """Every numeric attribute below ``element`` holds the right count of finite decimal numbers."""
    for child in element:
        if not isinstance(child.tag, str):  # comments and processing instructions
            continue
        inner = f"{path}<{child.tag}>"
        for attribute, count in _NUMBERS.get(child.tag, {}).items():
            value = child.get(attribute)
            if value is not None:
                _floats(value, count, f"{label} {inner} {attribute}", where)
        _check_numbers(child, label, where, inner)


def _floats(value: str, count: int, what: str, where: str) -> list[float]:
    tokens = value.split()
    if len(tokens) != count:
        expected = "one number" if count == 1 else f"{count} numbers"
        raise URDFError(where, f"{what}={value!r} must hold {expected}")
    for token in tokens:
        if _NOT_FINITE.fullmatch(token):
            raise URDFError(where, f"{what}={value!r} is not finite")
        if not _DECIMAL.fullmatch(token):
            raise URDFError(where, f"{what}={value!r}: {token!r} is not a number")
    numbers = [float(token) for token in tokens]
    if not all(math.isfinite(number) for number in numbers):  # 1e999 overflows to inf
        raise URDFError(where, f"{what}={value!r} is not finite")
    return numbers


def _tree(
    links: dict[str, ElementTree.Element], joints: dict[str, ElementTree.Element], where: str
) -> dict[str, tuple[str, str]]:
    """Each child link's parent link and joint, after checking that every joint joins two defined links."""
    parent_of: dict[str, tuple[str, str]] = {}
    for name, joint in joints.items():
        ends = {}
        for role in ("parent", "child"):
            element = joint.find(role)
            link = None if element is None else element.get("link")
            if link is None:
                raise URDFError(where, f"joint {name!r} has no <{role} link=...>")
            if link not in links:
                raise URDFError(where, f"joint {name!r} has {role} link {link!r}, which is not defined")
            ends[role] = link
        if ends["child"] in parent_of:
            raise URDFError(
                where, f"link {ends['child']!r} is the child of two joints: the links do not form a tree"
            )
        if ends["child"] == ends["parent"]:
            raise URDFError(where, f"joint {name!r} joins link {ends['child']!r} to itself")
        parent_of[ends["child"]] = (ends["parent"], name)
    return parent_of


def _connected(
    links: dict[str, ElementTree.Element],
    parent_of: dict[str, tuple[str, str]],
    types: dict[str, str],
    root_moves: bool,
    where: str,
) -> list[str]:
    """Check for one root with every link reachable from it; return the links that some joint moves.

    A joint cycle is not reachable from the root, and Pinocchio drops it
    without a word; its moving joints then crash the first Jacobian.
    """
    roots = [link for link in links if link not in parent_of]
    if len(roots) != 1:
        raise URDFError(where, f"the links must form one tree with one root, found roots {roots}")
    children: dict[str, list[str]] = {}
    for child, (parent, _) in parent_of.items():
        children.setdefault(parent, []).append(child)
    moving = {roots[0]: root_moves}
    frontier = list(roots)
    while frontier:
        parent = frontier.pop()
        for child in children.get(parent, []):
            moving[child] = moving[parent] or types[parent_of[child][1]] != "fixed"
            frontier.append(child)
    reached = set(moving)
    if len(reached) != len(links):
        stray = sorted(set(links) - reached)
        cut_off = sorted(parent_of[link][1] for link in stray)
        raise URDFError(
            where,
            f"joints {cut_off} are not connected to the root link {roots[0]!r}: links {stray} form a cycle",
        )
    return [link for link, moves in moving.items() if moves]


def _joint_type(joint: ElementTree.Element, name: str, where: str) -> str:
    kind = joint.get("type")
    if kind not in JOINT_TYPES:
        raise URDFError(
            where, f"joint {name!r} has type {kind!r}; the allowed values are {', '.join(JOINT_TYPES)}"
        )
    return kind


def _normalise_axis(joint: ElementTree.Element, name: str, where: str) -> bool:
    """Refuse a zero axis, rewrite a non-unit one to unit length; whether the text changed."""
    axis = joint.find("axis")
    if axis is None or axis.get("xyz") is None:
        return False  # URDF's default axis, (1, 0, 0)
    xyz = axis.get("xyz", "")
    values = _floats(xyz, 3, f"joint {name!r} <axis> xyz", where)
    norm = math.hypot(*values)
    if norm == 0.0:
        raise URDFError(where, f"joint {name!r} <axis> xyz={xyz!r} is zero: a joint axis needs a direction")
    if norm == 1.0:
        return False
    axis.set("xyz", " ".join(repr(value / norm) for value in values))
    return True


def _range(joint: ElementTree.Element, name: str, where: str) -> tuple[float, float]:
    """The ``<limit>`` lower and upper positions of a revolute or prismatic joint, lower <= upper."""
    limit = joint.find("limit")
    if limit is None:
        raise URDFError(where, f"joint {name!r} of type {joint.get('type')!r} needs a <limit> element")
    lower = float(limit.get("lower", "0"))
    upper = float(limit.get("upper", "0"))
    if lower > upper:
        raise URDFError(where, f"joint {name!r} <limit> has lower={lower:g} > upper={upper:g}")
    return lower, upper


def _rates(joint: ElementTree.Element, name: str, where: str) -> None:
    """The ``<limit>`` speed and effort of a moving joint are at least 0 (Pinocchio names no joint)."""
    limit = joint.find("limit")
    for attribute in ("velocity", "effort"):
        value = None if limit is None else limit.get(attribute)
        if value is not None and float(value) < 0.0:
            raise URDFError(
                where,
                f"joint {name!r} <limit> {attribute}={value!r} is negative: it bounds the joint's "
                f"{'speed' if attribute == 'velocity' else 'effort'} from both sides, and is at least 0",
            )


def _check_inertial(link: ElementTree.Element, name: str, where: str) -> None:
    """A mass >= 0 and an inertia matrix that is positive semi-definite."""
    inertial = link.find("inertial")
    if inertial is None:
        return
    mass = inertial.find("mass")
    if mass is not None and float(mass.get("value", "0")) < 0.0:
        raise URDFError(where, f"link {name!r} <inertial><mass> value={mass.get('value')!r} is negative")
    inertia = inertial.find("inertia")
    if inertia is None:
        return
    xx, xy, xz, yy, yz, zz = (
        float(inertia.get(key, "0")) for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
    )
    matrix = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
    lowest = float(np.linalg.eigvalsh(matrix)[0])
    if lowest < -1e-12 * max(float(np.abs(matrix).max()), 1.0):
        raise URDFError(
            where,
            f"link {name!r} <inertial><inertia> is not positive semi-definite "
            f"(its smallest eigenvalue is {lowest:.3g})",
        )


def _mimics(joints: dict[str, ElementTree.Element], types: dict[str, str], where: str) -> tuple[Mimic, ...]:
    mimics = []
    for name, joint in joints.items():
        element = joint.find("mimic")
        if element is None:
            continue
        if types[name] == "fixed":  # a fixed joint follows nothing, whatever it says
            continue
        directing = element.get("joint")
        if directing not in joints or directing == name:
            raise URDFError(where, f"joint {name!r} <mimic> joint={directing!r} names no other joint")
        if joints[directing].find("mimic") is not None:
            raise URDFError(
                where, f"joint {name!r} mimics {directing!r}, itself a mimic joint: mimic its directing joint"
            )
        if types[name] != types[directing] or types[name] not in {"revolute", "prismatic"}:
            raise URDFError(
                where,
                f"joint {name!r} ({types[name]}) mimics {directing!r} ({types[directing]}): "
                "redik loads mimic joints between two revolute or two prismatic joints only",
            )
        lower, upper = _range(joint, name, where)
        mimics.append(
            Mimic(
                joint=name,
                directing=directing,
                multiplier=float(element.get("multiplier", "1")),
                offset=float(element.get("offset", "0")),
                lower=lower,
                upper=upper,
            )
        )
    return tuple(mimics)
