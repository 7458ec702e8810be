"""A fuzz suite of hostile input: the URDF corpus of ``tests/corpus.py``, generated URDFs and values.

Each case asserts the exact error class and that the message names the
offending element, or a correct finite result. The cases that used to crash
or hang the interpreter run in a subprocess, so that a regression fails the
test instead of killing the suite.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import redik
from redik.benchmarks.chains import planar_chain_urdf
from redik.model import validation
from tests import corpus
from tests.conftest import PLANAR_4R, finite_difference

FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _raises(kind: type[Exception], call: Callable[[], object], *needles: str) -> str:
    with pytest.raises(redik.RedikError) as info:
        call()
    assert type(info.value) is kind, f"{type(info.value).__name__}: {info.value}"
    message = str(info.value)
    for needle in needles:
        assert needle in message, f"{needle!r} not in {message!r}"
    return message


# -- the reference kinematics of a URDF, from its numbers alone -------------------------------------


def _rotation(rpy: np.ndarray) -> np.ndarray:
    roll, pitch, yaw = rpy
    x = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)], [0, math.sin(roll), math.cos(roll)]])
    y = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0], [-math.sin(pitch), 0, math.cos(pitch)]])
    z = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0], [0, 0, 1]])
    return z @ y @ x


def _about(axis: np.ndarray, angle: float) -> np.ndarray:
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * k @ k


def _reference_placements(urdf: corpus.Urdf, position: Callable[[str], float]) -> dict[str, np.ndarray]:
    """World 4x4 placement of every link, composing each joint's origin and motion (unit axis)."""
    placements = {urdf.links[0].name: np.eye(4)}
    pending = list(urdf.joints)
    while pending:
        for joint in [j for j in pending if j.parent in placements]:
            origin = np.eye(4)
            origin[:3, :3] = _rotation(np.array(joint.rpy.split(), dtype=float))
            origin[:3, 3] = np.array(joint.xyz.split(), dtype=float)
            motion = np.eye(4)
            if joint.type != "fixed":
                axis = np.array((joint.axis or "1 0 0").split(), dtype=float)
                axis /= math.hypot(*axis)
                value = position(joint.name)
                if joint.type == "prismatic":
                    motion[:3, 3] = value * axis
                else:
                    motion[:3, :3] = _about(axis, value)
            placements[joint.child] = placements[joint.parent] @ origin @ motion
            pending.remove(joint)
    return placements


def _position_of(robot: redik.Robot, urdf: corpus.Urdf, q: np.ndarray) -> Callable[[str], float]:
    """The angle or offset of each URDF joint at q; mimic joints follow their directing joint."""
    joints = {joint.name: joint for joint in urdf.joints}

    def position(name: str) -> float:
        joint = joints[name]
        if joint.mimic is not None:
            return float(joint.mimic[1]) * position(joint.mimic[0]) + float(joint.mimic[2])
        model_joint = robot.model.joints[robot.model.getJointId(name)]
        if model_joint.nq == 2:  # a continuous joint: (cos, sin)
            return math.atan2(q[model_joint.idx_q + 1], q[model_joint.idx_q])
        return float(q[model_joint.idx_q])

    return position


def _assert_kinematics_of_the_numbers(robot: redik.Robot, urdf: corpus.Urdf, seed: int) -> None:
    rng = np.random.default_rng(seed)
    for _ in range(3):
        q = robot.random_configuration(rng)
        expected = _reference_placements(urdf, _position_of(robot, urdf, q))
        for link, placement in expected.items():
            np.testing.assert_allclose(robot.frame_placement(q, link).homogeneous, placement, atol=1e-9)
        tip = redik.PositionTask(robot, urdf.links[-1].name, np.zeros(3))
        jacobian = tip.jacobian(q)
        assert np.isfinite(jacobian).all()
        numeric = finite_difference(
            lambda x: robot.frame_placement(x, urdf.links[-1].name).translation, robot, q
        )
        np.testing.assert_allclose(jacobian, numeric, atol=1e-6)


# -- the corpus -------------------------------------------------------------------------------------


def test_the_corpus_files_are_what_the_generator_writes() -> None:
    on_disk = {path.stem: path.read_text() for path in corpus.FOLDER.glob("*.urdf")}
    assert on_disk == {name: case.robot.xml() for name, case in corpus.CASES.items()}, (
        "tests/data/corpus is stale: run python tests/corpus.py"
    )


@pytest.mark.parametrize(
    "name", [name for name, case in corpus.CASES.items() if case.error and not case.crashes]
)
def test_a_bad_corpus_file_is_refused_by_element_and_attribute(name: str) -> None:
    case = corpus.CASES[name]
    path = corpus.FOLDER / f"{name}.urdf"
    message = _raises(getattr(redik, case.error or ""), lambda: redik.load(path), *case.needles)
    assert str(path) in message
    # The same text handed over as ROS's robot_description is refused the same way.
    _raises(
        getattr(redik, case.error or ""), lambda: redik.load(path.read_text()), "<URDF text>", *case.needles
    )


_PROBE = """
import json, sys
import numpy as np
import redik
try:
    robot = redik.load(sys.argv[1])
    jacobian = robot.kinematics(robot.neutral()).jacobian(robot.model.nframes - 1)
    print(json.dumps({"loaded": True, "finite": bool(np.isfinite(jacobian).all())}))
except redik.RedikError as error:
    print(json.dumps({"error": type(error).__name__, "message": str(error)}))
"""


def _probe(path: Path) -> dict[str, object]:
    """Load a URDF and take a Jacobian in a fresh interpreter, which a crash kills instead of pytest."""
    finished = subprocess.run(
        [sys.executable, "-c", _PROBE, str(path)], capture_output=True, text=True, timeout=600, check=False
    )
    assert finished.returncode == 0, (
        f"the interpreter died ({finished.returncode}): {finished.stderr[-3000:]}"
    )
    return json.loads(finished.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("name", [name for name, case in corpus.CASES.items() if case.crashes])
def test_a_urdf_that_crashed_pinocchio_is_refused_in_a_live_interpreter(name: str) -> None:
    case = corpus.CASES[name]
    outcome = _probe(corpus.FOLDER / f"{name}.urdf")
    assert outcome.get("error") == case.error, outcome
    for needle in case.needles:
        assert needle in str(outcome["message"])


def _load_case(name: str) -> tuple[redik.Robot, corpus.Urdf]:
    case = corpus.CASES[name]
    assert case.error is None
    return redik.load(corpus.FOLDER / f"{name}.urdf"), case.robot


@pytest.mark.parametrize("name", ["tiny_axis", "long_axis", "point_range", "unmoved_bad_inertia"])
def test_a_corpus_file_that_loads_has_the_kinematics_of_its_numbers(name: str) -> None:
    robot, urdf = _load_case(name)
    _assert_kinematics_of_the_numbers(robot, urdf, seed=len(name))


def _largest_departure_from_a_rotation(model: pin.Model, q: np.ndarray) -> float:
    data = model.createData()
    pin.forwardKinematics(model, data, q)
    return max(float(np.abs(p.rotation.T @ p.rotation - np.eye(3)).max()) for p in data.oMi[1:])


def test_a_non_unit_axis_is_normalised_before_pinocchio_sees_it() -> None:
    robot, urdf = _load_case("long_axis")
    unit = urdf.joint("j1", axis="0 0 1").joint("j2", axis=f"{0.5**0.5!r} {0.5**0.5!r} 0")
    expected = pin.buildModelFromXML(unit.xml())
    assert [j.shortname() for j in robot.model.joints] == [j.shortname() for j in expected.joints]
    assert robot.model.joints[1].shortname() == "JointModelRZ"  # (0, 0, 2) is the z axis


def test_a_zero_axis_would_have_made_placements_that_are_no_rotations() -> None:
    raw = pin.buildModelFromXML(corpus.CASES["zero_axis"].robot.xml())
    data = raw.createData()
    pin.forwardKinematics(raw, data, np.full(3, 0.5))
    rotation = data.oMi[2].rotation
    assert np.abs(rotation.T @ rotation - np.eye(3)).max() > 0.1


def test_a_joint_without_range_is_left_out_of_the_joint_limit_task() -> None:
    robot, _ = _load_case("point_range")
    task = redik.JointCentringTask(robot)
    assert task.dim == 2
    target = robot.frame_placement(np.array([0.7, 0.3, -0.9]), "tip").translation[:2]
    primary = redik.PositionTask(robot, "tip", target, axes="xy")
    start = np.array([0.1, 0.3, -0.2])
    result = redik.solve(primary, task, start, max_iter=200, tol=1e-9, ks=0.5, limits=True)
    assert result.converged and np.isfinite(result.history.cost).all()
    assert result.q[1] == 0.3  # the pinned joint never moves under the limits it leaves no room in
    np.testing.assert_allclose(primary.residual(result.q), 0.0, atol=1e-9)


def test_a_mimic_joint_follows_its_directing_joint() -> None:
    robot, urdf = _load_case("mimic")
    assert (robot.nq, robot.nv) == (2, 2)
    assert robot.mimic_joints == ("j3",)
    _assert_kinematics_of_the_numbers(robot, urdf, seed=3)
    # q3 = 2 q2 + 0.1 within [-2, 2] bounds q2 to [-1.05, 0.95].
    np.testing.assert_allclose([robot.lower[1], robot.upper[1]], [-1.05, 0.95])
    target = robot.frame_placement(np.array([0.5, 0.4]), "tip").translation
    result = redik.solve(redik.PositionTask(robot, "tip", target), None, np.zeros(2), limits=True, tol=1e-10)
    assert result.converged
    np.testing.assert_allclose(robot.frame_placement(result.q, "tip").translation, target, atol=1e-9)


@pytest.mark.parametrize(
    "make",
    [
        lambda r: redik.PoseTask(r, "tip", r.frame_placement(np.array([0.5, -0.2]), "tip")),
        lambda r: redik.PostureTask(r, np.array([0.3, 0.1])),
        lambda r: redik.ComTask(r, np.zeros(3)),
        lambda r: redik.RelativePoseTask(r, "tip", "l1", pin.SE3.Identity()),
        lambda r: redik.JointCentringTask(r),
    ],
    ids=["pose", "posture", "com", "relative_pose", "joint_limits"],
)
def test_tasks_on_a_robot_with_mimic_joints_have_the_jacobians_of_finite_differences(make) -> None:
    robot, _ = _load_case("mimic")
    task = make(robot)
    q = np.array([0.2, 0.3])
    np.testing.assert_allclose(task.jacobian(q), finite_difference(task.residual, robot, q), atol=1e-8)


@pytest.mark.parametrize(
    "make",
    [
        lambda r: redik.StaticTorqueTask(r, "tip", [0.0, 0.0, 1.0]),
        lambda r: redik.GravityTorqueTask(r),
        lambda r: redik.ManipulabilityTask(r, "tip"),
    ],
    ids=["static_torque", "gravity_torque", "manipulability"],
)
def test_tasks_that_need_second_derivatives_refuse_mimic_joints(make) -> None:
    robot, _ = _load_case("mimic")
    _raises(redik.InvalidInput, lambda: make(robot), "mimic", "'j3'", "tip=")


def test_a_cut_keeps_a_mimic_that_follows_a_joint_of_the_chain() -> None:
    full = redik.load("panda")
    finger = redik.load("panda", tip="panda_leftfinger")
    assert finger.mimic_joints == ("panda_finger_joint2",)
    assert finger.joint_names[-2:] == ["panda_finger_joint1", "panda_finger_joint2"]
    q = finger.random_configuration(5)
    for frame in ("panda_leftfinger", "panda_rightfinger"):
        np.testing.assert_allclose(
            finger.frame_placement(q, frame).homogeneous,
            full.frame_placement(q, frame).homogeneous,
            atol=1e-12,
        )
    arm = redik.load("panda", tip="panda_hand_tcp")
    assert arm.mimic_joints == () and arm.nq == 7
    redik.StaticTorqueTask(arm, "panda_hand_tcp", [0.0, 0.0, 1.0])  # no mimic joint left: allowed


def test_what_pinocchio_prints_on_stderr_goes_into_the_error(capfd: pytest.CaptureFixture[str]) -> None:
    path = corpus.FOLDER / "inertial_without_mass.urdf"
    message = _raises(redik.URDFError, lambda: redik.load(path), "Inertial element must have a mass element")
    assert "link.cpp" not in message  # urdfdom's source locations are left out
    assert "mass element" not in capfd.readouterr().err  # captured, not printed


# -- XML that redik's checks and Pinocchio's parser would read as two robots -----------------------


def _moving(parent: str, child: str, joint: str, limit: str = 'effort="1" velocity="1"') -> str:
    """A link ``child`` on a revolute joint ``joint`` from link ``parent``."""
    return (
        f'<link name="{child}"/><joint name="{joint}" type="revolute"><parent link="{parent}"/>'
        f'<child link="{child}"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" {limit}/></joint>'
    )


def _entity(markup: str) -> str:
    """``markup`` as the value of an internal entity: expat expands the character references, urdfdom not."""
    return markup.replace("<", "&#60;").replace(">", "&#62;").replace('"', "&#34;")


_DOCUMENT_TYPES = {
    # Pinocchio read one link and no joint: Robot(nq=0), and the first Jacobian crashed the interpreter.
    "only_joint": (
        f'<!DOCTYPE robot [<!ENTITY arm "{_entity(_moving("a", "b", "j"))}">]>'
        '<robot name="r"><link name="a"/>&arm;</robot>'
    ),
    # Pinocchio read one joint of two, without a word.
    "part_of_the_arm": (
        f'<!DOCTYPE robot [<!ENTITY hand "{_entity(_moving("b", "c", "j2"))}">]>'
        f'<robot name="r"><link name="a"/>{_moving("a", "b", "j1")}&hand;</robot>'
    ),
    "plain": (
        '<?xml version="1.0"?>\n<!DOCTYPE robot>\n'
        f'<robot name="r"><link name="a"/>{_moving("a", "b", "j")}</robot>'
    ),
}


@pytest.mark.parametrize("name", sorted(_DOCUMENT_TYPES))
def test_a_document_type_is_refused_in_a_live_interpreter(tmp_path: Path, name: str) -> None:
    path = tmp_path / f"{name}.urdf"
    path.write_text(_DOCUMENT_TYPES[name])
    outcome = _probe(path)
    assert outcome.get("error") == "URDFError", outcome
    assert "<!DOCTYPE robot>" in str(outcome["message"]) and "entities" in str(outcome["message"])


def test_redik_info_refuses_a_document_type(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """It printed Robot(nq=0) and exited with 0."""
    from redik.cli import main

    path = tmp_path / "only_joint.urdf"
    path.write_text(_DOCUMENT_TYPES["only_joint"])
    with pytest.raises(SystemExit) as exit_info:
        main(["info", str(path)])
    assert exit_info.value.code == 2
    captured = capsys.readouterr()
    assert "nq=0" not in captured.out and "DOCTYPE" in captured.err


@pytest.mark.parametrize("where", ["link", "robot"])
def test_xml_nested_too_deep_is_refused_by_name(where: str) -> None:
    """Nesting inside a link gave a RecursionError; outside, one when the text is written again."""
    deep = "<a>" * 100_000 + "</a>" * 100_000
    inner, outer = (deep, "") if where == "link" else ("", deep)
    text = (
        f'<robot name="r"><link name="a">{inner}</link>{outer}'
        + _moving("a", "b", "j").replace('xyz="0 0 1"', 'xyz="0 0 2"')  # non-unit: the text is written again
        + "</robot>"
    )
    _raises(redik.URDFError, lambda: redik.load_string(text), "nested", "deeper than")


@pytest.mark.parametrize("attribute", ["velocity", "effort"])
@pytest.mark.parametrize("kind", ["revolute", "continuous", "prismatic"])
def test_a_negative_speed_or_effort_limit_names_its_joint(attribute: str, kind: str) -> None:
    """Pinocchio said 'Some components of min_velocity are greater than max_velocity', naming no joint."""
    joint = _moving(
        "a", "b", "j", limit='effort="1" velocity="1"'.replace(f'{attribute}="1"', f'{attribute}="-1"')
    )
    text = f'<robot name="r"><link name="a"/>{joint.replace("revolute", kind)}</robot>'
    _raises(redik.URDFError, lambda: redik.load_string(text), "joint 'j'", f"{attribute}='-1'", "negative")


# -- generated URDFs ----------------------------------------------------------------------------------

_numbers = st.floats(-1.0, 1.0, allow_nan=False).map(repr)
_triples = st.tuples(_numbers, _numbers, _numbers).map(" ".join)
_axes = (
    st.tuples(*(st.floats(-2.0, 2.0, allow_nan=False) for _ in range(3)))
    .filter(lambda axis: math.hypot(*axis) > 1e-3)
    .map(lambda axis: " ".join(map(repr, axis)))
)


@st.composite
def _inertias(draw: st.DrawFn) -> tuple[str, str, str, str, str, str]:
    factor = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=9, max_size=9))).reshape(3, 3)
    inertia = np.tril(factor) @ np.tril(factor).T  # positive semi-definite by construction
    xx, xy, xz, yy, yz, zz = (
        repr(float(inertia[i, j])) for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))
    )
    return xx, xy, xz, yy, yz, zz


@st.composite
def _chains(draw: st.DrawFn) -> corpus.Urdf:
    count = draw(st.integers(1, 5))
    urdf = corpus.serial(count)
    types = draw(
        st.lists(
            st.sampled_from(["revolute", "prismatic", "continuous", "fixed"]), min_size=count, max_size=count
        )
    )
    if all(kind == "fixed" for kind in types):
        types[0] = "revolute"
    for i, kind in enumerate(types, start=1):
        lower = draw(st.floats(-3.0, 0.0))
        urdf = urdf.joint(
            f"j{i}",
            type=kind,
            xyz=draw(_triples),
            rpy=draw(_triples),
            axis=draw(_axes),
            limit=(repr(lower), repr(lower + draw(st.floats(0.0, 3.0)))),
        )
        urdf = urdf.link(
            f"l{i}", mass=repr(draw(st.floats(0.0, 5.0))), inertia=draw(_inertias()), com=draw(_triples)
        )
    return urdf


@FUZZ
@given(urdf=_chains(), seed=st.integers(0, 2**16))
def test_a_generated_chain_has_the_kinematics_of_its_numbers(urdf: corpus.Urdf, seed: int) -> None:
    robot = redik.load_string(urdf.xml())
    _assert_kinematics_of_the_numbers(robot, urdf, seed)
    assert np.isfinite(robot.kinematics(robot.neutral()).gravity()).all()


_FAULTS = ("nan_origin", "inf_mass", "zero_axis", "swapped_limits", "negative_mass", "not_psd")


@FUZZ
@given(urdf=_chains(), fault=st.sampled_from(_FAULTS), pick=st.integers(0, 10))
def test_one_fault_in_a_generated_chain_is_named(urdf: corpus.Urdf, fault: str, pick: int) -> None:
    moving = [j for j in urdf.joints if j.type != "fixed"]
    limited = [
        j for j in urdf.joints if j.type in {"revolute", "prismatic"} and j.limit and j.limit[0] != j.limit[1]
    ]
    last = urdf.links[-2].name  # below every joint of the chain, so some joint moves it
    joint = urdf.joints[pick % len(urdf.joints)]
    if fault == "nan_origin":
        faulty, needles = urdf.joint(joint.name, xyz="0 nan 0"), (f"joint {joint.name!r}", "<origin>", "xyz")
    elif fault == "inf_mass":
        faulty, needles = urdf.link(last, mass="-inf"), (f"link {last!r}", "<mass>", "not finite")
    elif fault == "zero_axis":
        joint = moving[pick % len(moving)]
        faulty, needles = urdf.joint(joint.name, axis="0 0 0"), (f"joint {joint.name!r}", "<axis>", "zero")
    elif fault == "swapped_limits" and limited:
        joint = limited[pick % len(limited)]
        assert joint.limit is not None
        faulty = urdf.joint(joint.name, limit=(joint.limit[1], joint.limit[0]))
        needles = (f"joint {joint.name!r}", "<limit>", "lower=")
    elif fault == "negative_mass":
        faulty, needles = urdf.link(last, mass="-0.5"), (f"link {last!r}", "negative")
    else:
        faulty = urdf.link(last, inertia=("1", "3", "0", "1", "0", "1"))
        needles = (f"link {last!r}", "positive semi-definite")
    _raises(redik.URDFError, lambda: redik.load_string(faulty.xml()), "<URDF text>", *needles)


@FUZZ
@given(junk=st.text(max_size=200))
def test_any_text_that_starts_with_a_tag_is_refused_as_a_urdf(junk: str) -> None:
    text = "<robot" + junk
    try:
        redik.load(text)
    except redik.URDFError as error:
        assert "<URDF text>" in str(error)
    else:  # the junk happened to close a valid URDF: then it must be one
        raise AssertionError(f"{text!r} loaded")


# -- sizes: what took minutes, then failed, is refused at once -----------------------------------------


def _chain_with_extras(count: int, extra: Callable[[int], str]) -> str:
    return planar_chain_urdf(3).replace("</robot>", "".join(extra(i) for i in range(count)) + "</robot>")


@pytest.mark.parametrize(
    ("name", "make", "needles"),
    [
        (
            "a 1000-joint chain",
            lambda: planar_chain_urdf(1000),
            ("1000 degrees of freedom", f"{validation.MAX_DOF}"),
        ),
        (
            "a 50 MB URDF",
            lambda: planar_chain_urdf(3).replace("<robot", "<!--" + "x" * 50_000_000 + "--><robot", 1),
            ("50,001,", "characters", f"{validation.MAX_CHARACTERS:,}"),
        ),
        (
            "2001 links",
            lambda: _chain_with_extras(
                2001 - 5,
                lambda i: (
                    f'<link name="d{i}"/><joint name="dj{i}" type="fixed"><parent link="link1"/>'
                    f'<child link="d{i}"/></joint>'
                ),
            ),
            ("2001 links", f"{validation.MAX_LINKS}"),
        ),
        (
            "600 visuals",
            lambda: _chain_with_extras(
                600,
                lambda i: (
                    f'<link name="d{i}"><visual><geometry><sphere radius="0.01"/></geometry></visual></link>'
                    f'<joint name="dj{i}" type="fixed"><parent link="link1"/><child link="d{i}"/></joint>'
                ),
            ),
            ("603 <visual> elements", f"{validation.MAX_GEOMETRIES}"),
        ),
    ],
)
def test_a_model_too_large_to_build_in_seconds_is_refused_with_the_limit(
    tmp_path: Path, name: str, make: Callable[[], str], needles: tuple[str, ...]
) -> None:
    path = tmp_path / "large.urdf"
    path.write_text(make())
    outcome = _probe(path)
    assert outcome.get("error") == "URDFError", outcome
    for needle in needles:
        assert needle in str(outcome["message"]), outcome["message"]


def test_the_largest_model_under_the_limits_loads() -> None:
    robot = redik.load_string(planar_chain_urdf(validation.MAX_DOF), tip="ee")
    assert robot.nv == validation.MAX_DOF
    assert np.isfinite(robot.kinematics(robot.neutral()).jacobian(robot.frame_id("ee"))).all()


# -- sources ---------------------------------------------------------------------------------------------


def test_a_folder_never_shadows_a_robot_name(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "planar_4r").mkdir()
    (tmp_path / "ur5").mkdir()
    assert redik.load("planar_4r").nq == 4
    assert redik.load("ur5").nq == 6
    (tmp_path / "nothing").mkdir()
    _raises(
        redik.RobotNotFound, lambda: redik.load("nothing"), "'nothing'", "a folder is never taken for a URDF"
    )
    (tmp_path / "folder.urdf").mkdir()
    _raises(redik.URDFError, lambda: redik.load("folder.urdf"), "folder.urdf", "is a directory")


def test_a_file_beats_a_name_and_a_urdf_suffix_means_a_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ur5").write_text(PLANAR_4R.read_text())  # a file called like a robot
    assert redik.load("ur5").nq == 4
    _raises(redik.URDFError, lambda: redik.load("panda.urdf"), "panda.urdf", "no such file")


def test_urdf_text_loads_like_its_file(planar: redik.Robot) -> None:
    text = PLANAR_4R.read_text()
    for robot in (redik.load(text), redik.load_string(text), redik.load("\n  " + text)):
        assert robot.name == "planar_4r" and robot.urdf_path is None
        np.testing.assert_array_equal(
            robot.frame_placement(np.full(4, 0.3), "ee").homogeneous,
            planar.frame_placement(np.full(4, 0.3), "ee").homogeneous,
        )
    assert robot.visual_model is not None and robot.visual_model.ngeoms == planar.visual_model.ngeoms


@pytest.mark.parametrize(
    ("source", "needle"),
    [("", "empty"), ("   ", "empty"), (b"panda", "URDF path"), (7, "URDF path"), (None, "URDF path")],
)
def test_sources_that_are_no_source(source: object, needle: str) -> None:
    _raises(redik.InvalidInput, lambda: redik.load(source), needle)  # type: ignore[arg-type]


@pytest.mark.parametrize("dirs", ["abc", b"abc", Path("abc"), [1], [None], 5])
def test_package_dirs_must_be_a_list_of_paths(dirs: object) -> None:
    _raises(redik.InvalidInput, lambda: redik.load("planar_4r", package_dirs=dirs), "package_dirs")  # type: ignore[arg-type]
    _raises(
        redik.InvalidInput,
        lambda: redik.load_string(PLANAR_4R.read_text(), package_dirs=dirs),
        "package_dirs",
    )  # type: ignore[arg-type]


@FUZZ
@given(name=st.text(max_size=40).filter(lambda text: not text.lstrip().startswith("<")))
def test_any_name_is_a_robot_or_a_redik_error(name: str) -> None:
    here = os.getcwd()
    os.chdir(Path(__file__).parent / "data" / "corpus")  # a folder without a file called like a robot name
    try:
        robot = redik.load(name)
        assert name in (*redik.model.loading.bundled_robots(), *redik.model.loading._example_robot_names())
        assert robot.nv > 0
    except (redik.InvalidInput, redik.RobotNotFound, redik.URDFError):
        pass
    finally:
        os.chdir(here)


# -- values ---------------------------------------------------------------------------------------------

_not_real = st.one_of(
    st.booleans(),
    st.sampled_from([np.True_, np.complex128(1.0), np.str_("1.0")]),
    st.complex_numbers(allow_nan=False, allow_infinity=False, max_magnitude=10),
    st.floats(-10, 10).map(str),
    st.text(min_size=1, max_size=5),
    st.none(),
    st.just([1.0]),
)


def _with(value: object, size: int, position: int) -> list[object]:
    vector: list[object] = [0.1] * size
    vector[position % size] = value
    return vector


@pytest.fixture(scope="module")
def arm() -> redik.Robot:
    return redik.load(PLANAR_4R)


_CALLS: dict[str, Callable[[redik.Robot, object, int], object]] = {
    "q": lambda r, v, i: redik.step(redik.PositionTask(r, "ee", [1.0, 1.0], axes="xy"), None, _with(v, 4, i)),
    "q0": lambda r, v, i: redik.solve_batch(redik.GravityTorqueTask(r), None, [r.neutral(), _with(v, 4, i)]),
    "target": lambda r, v, i: redik.PositionTask(r, "ee", _with(v, 2, i), axes="xy"),
    "force": lambda r, v, i: redik.StaticTorqueTask(r, "ee", _with(v, 3, i)),
    "weight": lambda r, v, i: redik.GravityTorqueTask(r, weight=_with(v, 4, i)),
    "q_ref": lambda r, v, i: redik.PostureTask(r, _with(v, 4, i)),
    "dq": lambda r, v, i: r.integrate(r.neutral(), _with(v, 4, i)),
    "velocity": lambda r, v, i: redik.VelocityLimit(r, 0.01, velocity=_with(v, 4, i)),
    "dt": lambda r, v, i: redik.VelocityLimit(r, v),  # type: ignore[arg-type]
    "kp": lambda r, v, i: redik.step(redik.GravityTorqueTask(r), None, r.neutral(), kp=v),  # type: ignore[arg-type]
    "ks": lambda r, v, i: redik.Options(ks=[0.5, v]),  # type: ignore[list-item]
    "damping": lambda r, v, i: redik.Options(damping=v),  # type: ignore[arg-type]
    "rtol": lambda r, v, i: redik.Options(rtol=v),  # type: ignore[arg-type]
    "weighting": lambda r, v, i: redik.Stack(
        [redik.GravityTorqueTask(r)],
        weighting=[
            [v if row == column == i % 4 else float(row == column) for column in range(4)] for row in range(4)
        ],
    ),
}


@FUZZ
@given(value=_not_real, argument=st.sampled_from(sorted(_CALLS)), position=st.integers(0, 7))
def test_a_value_that_is_no_real_number_is_refused_by_name(
    arm: redik.Robot, value: object, argument: str, position: int
) -> None:
    _raises(redik.InvalidInput, lambda: _CALLS[argument](arm, value, position), f"{argument} must")


def test_the_step_cache_refuses_a_bool_where_it_holds_the_number(arm: redik.Robot) -> None:
    task, posture = redik.GravityTorqueTask(arm), redik.PostureTask(arm, arm.neutral())
    q = np.full(4, 0.2)
    redik.step(task, posture, q, kp=1, ks=[1])
    _raises(redik.InvalidInput, lambda: redik.step(task, posture, q, kp=True, ks=[1]), "kp", "True")
    _raises(redik.InvalidInput, lambda: redik.step(task, posture, q, kp=1, ks=[True]), "ks", "True")
    _raises(redik.InvalidInput, lambda: redik.step(task, posture, q, kp=1, ks=(True,)), "ks", "True")
    np.testing.assert_array_equal(
        redik.step(task, posture, q, kp=1, ks=[1]).dq, redik.step(task, posture, q, kp=1.0, ks=[1.0]).dq
    )


def test_the_ellipsoid_takes_the_arguments_of_step(arm: redik.Robot) -> None:
    hand = redik.PositionTask(arm, "ee", [1.2, 0.9], axes="xy")
    torque = redik.StaticTorqueTask(arm, "ee", [0.0, 1.0, 0.0])
    q = np.array([2.43, -2.18, 0.70, -1.57])
    apart = redik.secondary_ellipsoid(hand, torque, q)
    listed = redik.secondary_ellipsoid([hand, torque], q)
    np.testing.assert_array_equal(apart.lengths, listed.lengths)
    assert apart.redundancy == listed.redundancy == 2
    _raises(redik.InvalidInput, lambda: redik.secondary_ellipsoid(hand, None, q), "secondary", "1 task")
    _raises(redik.InvalidInput, lambda: redik.secondary_ellipsoid([hand], q), "secondary", "1 task")
    three = [hand, torque, redik.PostureTask(arm, q)]
    _raises(redik.InvalidInput, lambda: redik.secondary_ellipsoid(three, q), "3 task")
    _raises(redik.InvalidInput, lambda: redik.secondary_ellipsoid(hand, torque), "configuration")
