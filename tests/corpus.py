"""A generated corpus of URDF files, each with the outcome redik must give it.

``python tests/corpus.py`` writes every case to ``tests/data/corpus/``;
``tests/test_fuzz.py`` checks that the files are what this module writes, then
loads each one. The builders here also serve the property-based tests.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, replace
from pathlib import Path

FOLDER = Path(__file__).resolve().parent / "data" / "corpus"


@dataclass(frozen=True)
class Link:
    """A link with an inertial and a box visual; ``None`` leaves an element out."""

    name: str
    mass: str | None = "1"
    inertia: tuple[str, str, str, str, str, str] | None = ("0.01", "0", "0", "0.02", "0", "0.02")
    com: str = "0.2 0 0"
    box: str | None = "0.4 0.05 0.05"

    def xml(self) -> str:
        inertial = ""
        if self.mass is not None or self.inertia is not None:
            mass = "" if self.mass is None else f'<mass value="{self.mass}"/>'
            inertia = ""
            if self.inertia is not None:
                names = ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")
                pairs = zip(names, self.inertia, strict=True)
                inertia = "<inertia " + " ".join(f'{n}="{v}"' for n, v in pairs) + "/>"
            inertial = f'<inertial><origin xyz="{self.com}"/>{mass}{inertia}</inertial>'
        visual = "" if self.box is None else f'<visual><geometry><box size="{self.box}"/></geometry></visual>'
        return f'<link name="{self.name}">{inertial}{visual}</link>'


@dataclass(frozen=True)
class Joint:
    """A joint; ``limit=None`` leaves ``<limit>`` out, ``mimic`` is (joint, multiplier, offset)."""

    name: str
    parent: str
    child: str
    type: str = "revolute"
    xyz: str = "0.5 0 0"
    rpy: str = "0 0 0"
    axis: str | None = "0 0 1"
    limit: tuple[str, str] | None = ("-2", "2")
    mimic: tuple[str, str, str] | None = None

    def xml(self) -> str:
        axis = "" if self.axis is None or self.type == "fixed" else f'<axis xyz="{self.axis}"/>'
        limit = ""
        if self.limit is not None and self.type in {"revolute", "prismatic"}:
            limit = f'<limit lower="{self.limit[0]}" upper="{self.limit[1]}" effort="10" velocity="2"/>'
        mimic = ""
        if self.mimic is not None:
            mimic = f'<mimic joint="{self.mimic[0]}" multiplier="{self.mimic[1]}" offset="{self.mimic[2]}"/>'
        origin = f'<origin xyz="{self.xyz}" rpy="{self.rpy}"/>'
        return (
            f'<joint name="{self.name}" type="{self.type}"><parent link="{self.parent}"/>'
            f'<child link="{self.child}"/>{origin}{axis}{limit}{mimic}</joint>'
        )


@dataclass(frozen=True)
class Urdf:
    """A URDF: links, joints and any extra top-level XML."""

    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    extra: str = ""
    name: str = "fuzz"

    def xml(self) -> str:
        parts = [link.xml() for link in self.links] + [joint.xml() for joint in self.joints]
        return (
            f'<?xml version="1.0"?>\n<robot name="{self.name}">\n'
            + "\n".join(parts)
            + f"{self.extra}\n</robot>\n"
        )

    def extended(self, links: tuple[Link, ...] = (), joints: tuple[Joint, ...] = ()) -> Urdf:
        """This robot with more links and joints."""
        return replace(self, links=(*self.links, *links), joints=(*self.joints, *joints))

    def joint(self, name: str, **changes: object) -> Urdf:
        """This robot with joint ``name`` changed."""
        joints = tuple(replace(j, **changes) if j.name == name else j for j in self.joints)  # type: ignore[arg-type]
        return replace(self, joints=joints)

    def link(self, name: str, **changes: object) -> Urdf:
        """This robot with link ``name`` changed."""
        links = tuple(replace(k, **changes) if k.name == name else k for k in self.links)  # type: ignore[arg-type]
        return replace(self, links=links)


def serial(joints: int = 3) -> Urdf:
    """A chain base -> l1 -> ... -> l{joints} -> tip of revolute joints j1..j{joints}, tip frame ``tip``."""
    links = [Link("base", mass=None, inertia=None, box=None)]
    links += [Link(f"l{i}") for i in range(1, joints + 1)]
    links.append(Link("tip", mass=None, inertia=None, box=None))
    chain = [
        Joint(f"j{i}", "base" if i == 1 else f"l{i - 1}", f"l{i}", xyz="0 0 0.1" if i == 1 else "0.5 0 0")
        for i in range(1, joints + 1)
    ]
    chain.append(Joint("tip_joint", f"l{joints}", "tip", type="fixed", xyz="0.4 0 0"))
    return Urdf(tuple(links), tuple(chain))


@dataclass(frozen=True)
class Case:
    """A corpus file and what loading it must give."""

    robot: Urdf
    error: str | None
    """The exact class name of the error, or ``None`` when it must load."""
    needles: tuple[str, ...] = ()
    """What the message must contain: the offending element and attribute."""
    crashes: bool = False
    """Pinocchio crashed on it before redik checked it: run it in a subprocess."""


def _cycle(robot: Urdf) -> Urdf:
    """``robot`` plus two links whose moving joints join them to each other only: no root reaches them."""
    return robot.extended((Link("c"), Link("d")), (Joint("jc", "d", "c"), Joint("jd", "c", "d")))


def _fixed_only() -> Urdf:
    return Urdf((Link("a"), Link("b")), (Joint("j", "a", "b", type="fixed"),))


def _mimic(multiplier: str = "0.5", offset: str = "0.1") -> Urdf:
    """j3 follows j2: q3 = multiplier q2 + offset."""
    return serial(3).joint("j3", axis="0 1 0", mimic=("j2", multiplier, offset))


def _mimic_first() -> Urdf:
    """Two fingers on l1; the first one in the file mimics the second, later in the tree."""
    joints = (
        Joint(
            "finger1",
            "l1",
            "f1",
            type="prismatic",
            axis="0 1 0",
            limit=("0", "0.04"),
            mimic=("finger2", "1", "0"),
        ),
        Joint("finger2", "l1", "f2", type="prismatic", axis="0 -1 0", limit=("0", "0.04")),
    )
    return serial(1).extended((Link("f1"), Link("f2")), joints)


CASES: dict[str, Case] = {
    # Numbers: NaN, infinity, overflow and garbage, each named by element and attribute.
    "nan_origin": Case(
        serial().joint("j2", xyz="0 nan 0"), "URDFError", ("joint 'j2'", "<origin>", "xyz", "not finite")
    ),
    "inf_rpy": Case(serial().joint("j1", rpy="0 0 -inf"), "URDFError", ("joint 'j1'", "rpy", "not finite")),
    "overflow_origin": Case(
        serial().joint("j3", xyz="1e999 0 0"), "URDFError", ("joint 'j3'", "xyz", "not finite")
    ),
    "nan_axis": Case(
        serial().joint("j1", axis="0 0 NaN"), "URDFError", ("joint 'j1'", "<axis>", "not finite")
    ),
    "inf_limit": Case(
        serial().joint("j2", limit=("-1", "inf")), "URDFError", ("joint 'j2'", "<limit>", "upper")
    ),
    "nan_mass": Case(
        serial().link("l2", mass="nan"), "URDFError", ("link 'l2'", "<mass>", "value", "not finite")
    ),
    "nan_inertia": Case(
        serial().link("l1", inertia=("0.01", "nan", "0", "0.02", "0", "0.02")),
        "URDFError",
        ("link 'l1'", "ixy"),
    ),
    "nan_com": Case(
        serial().link("l3", com="nan 0 0"), "URDFError", ("link 'l3'", "<inertial><origin>", "xyz")
    ),
    "nan_visual": Case(serial().link("l1", box="0.1 nan 0.1"), "URDFError", ("link 'l1'", "<box>", "size")),
    "nan_color": Case(
        replace(serial(), extra='<material name="paint"><color rgba="1 0 nan 1"/></material>'),
        "URDFError",
        ("material 'paint'", "rgba"),
    ),
    "word_in_origin": Case(
        serial().joint("j1", xyz="0 a 0"), "URDFError", ("joint 'j1'", "'a' is not a number")
    ),
    "short_origin": Case(serial().joint("j2", xyz="0 0"), "URDFError", ("joint 'j2'", "xyz", "3 numbers")),
    # Axes: a zero axis is refused, a non-unit one normalised.
    "zero_axis": Case(serial().joint("j2", axis="0 0 0"), "URDFError", ("joint 'j2'", "<axis>", "zero")),
    "tiny_axis": Case(serial().joint("j2", axis="0 0 1e-200"), None),
    "long_axis": Case(serial().joint("j1", axis="0 0 2").joint("j2", axis="1 1 0"), None),
    # Limits, masses, inertias.
    "lower_above_upper": Case(
        serial().joint("j2", limit=("1", "-1")), "URDFError", ("joint 'j2'", "lower=1 > upper=-1")
    ),
    "missing_limit": Case(serial().joint("j3", limit=None), "URDFError", ("joint 'j3'", "<limit>")),
    "point_range": Case(serial().joint("j2", limit=("0.3", "0.3")), None),
    "negative_mass": Case(serial().link("l2", mass="-1"), "URDFError", ("link 'l2'", "<mass>", "negative")),
    "inertia_not_psd": Case(
        serial().link("l1", inertia=("1", "2", "0", "1", "0", "1")),
        "URDFError",
        ("link 'l1'", "positive semi-definite"),
    ),
    "unmoved_bad_inertia": Case(
        serial().link("base", mass="0.1", inertia=("1", "2", "0", "1", "0", "1")), None
    ),
    "inertial_without_mass": Case(
        serial().link("l2", mass=None),
        "URDFError",
        ("Pinocchio's URDF parser reports", "mass element", "[l2]"),
    ),
    # Trees: the cases that crashed the interpreter on the first Jacobian.
    "no_moving_joint": Case(_fixed_only(), "URDFError", ("no moving joint",), crashes=True),
    "moving_joints_off_the_root": Case(
        _cycle(_fixed_only()),
        "URDFError",
        ("['jc', 'jd']", "not connected to the root link 'a'"),
        crashes=True,
    ),
    "cycle_beside_a_chain": Case(
        _cycle(serial(2)), "URDFError", ("['jc', 'jd']", "not connected to the root link 'base'")
    ),
    "joint_on_one_link": Case(
        serial(2).extended((Link("c"),), (Joint("jc", "c", "c"),)),
        "URDFError",
        ("joint 'jc'", "link 'c' to itself"),
    ),
    "bad_joint_type": Case(
        serial().joint("j1", type="telescopic"), "URDFError", ("joint 'j1'", "allowed values")
    ),
    # Mimic joints: loaded as Pinocchio mimic joints, or refused by name.
    "mimic": Case(_mimic(multiplier="2"), None),
    "mimic_of_unknown_joint": Case(
        serial().joint("j3", mimic=("ghost", "1", "0")), "URDFError", ("joint 'j3'", "'ghost'")
    ),
    "mimic_of_a_mimic": Case(
        _mimic().joint("j1", mimic=("j3", "1", "0")), "URDFError", ("joint 'j1'", "'j3'", "itself a mimic")
    ),
    "mimic_across_types": Case(
        serial().joint("j2", type="prismatic").joint("j3", mimic=("j2", "1", "0")),
        "URDFError",
        ("joint 'j3'", "(revolute)", "'j2' (prismatic)"),
    ),
    "mimic_before_its_joint": Case(_mimic_first(), "URDFError", ("'finger1'", "'finger2'", "comes after it")),
    "mimic_out_of_its_range": Case(
        _mimic(multiplier="1", offset="5"), "URDFError", ("joint 'j3'", "'j2'", "within its limits")
    ),
    "mimic_on_a_fixed_joint": Case(serial().joint("tip_joint", mimic=("j1", "1", "0")), None),
}


def write() -> None:
    """Write every case to :data:`FOLDER`, removing files of cases that no longer exist."""
    FOLDER.mkdir(parents=True, exist_ok=True)
    for stale in FOLDER.glob("*.urdf"):
        if stale.stem not in CASES:
            stale.unlink()
    for name, case in CASES.items():
        (FOLDER / f"{name}.urdf").write_text(case.robot.xml())


if __name__ == "__main__":
    write()
    print(f"wrote {len(CASES)} URDF files to {FOLDER}", file=sys.stderr)
