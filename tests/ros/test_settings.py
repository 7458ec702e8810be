"""The node's parameters, joint-state matching, plan and reference, without ROS: these need no rclpy."""

from __future__ import annotations

import importlib.util
import math
import re
import subprocess
import sys
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import redik
import redik.ros
from redik.ros.plan import BadMessage, Chain, Plan, Reference
from redik.ros.settings import OBSTACLE_FIELDS, PARAMETERS, Settings, obstacle_parameter
from tests.conftest import ROOT

TIP = "panda_hand_tcp"


def values(**changes: Any) -> dict[str, Any]:
    """Every parameter at its default, the tip given, with ``changes`` (obstacles as name -> fields)."""
    chosen = {item.name: item.default for item in PARAMETERS} | {"tip": TIP}
    obstacles = changes.pop("obstacles", {})
    chosen |= changes
    if obstacles:
        chosen["obstacle_names"] = list(obstacles)
    for name, fields in obstacles.items():
        for field in OBSTACLE_FIELDS:
            chosen[obstacle_parameter(name, field.name)] = fields.get(field.name, field.default)
    return chosen


def test_the_defaults_parse_and_integers_do_for_floats() -> None:
    settings = Settings.parse(values(rate=1000, kp=50))
    assert settings.rate == 1000.0 and settings.dt == 1e-3 and settings.kp == 50.0
    assert settings.method == "best" and settings.secondary == "joint_centring"
    assert settings.velocity_limits == () and settings.obstacles == ()


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"tip": ""}, "tip is empty"),
        ({"rate": "200"}, "rate must be a finite number, got '200'"),
        ({"rate": 0.0}, "rate must be positive"),
        ({"rate": True}, "rate must be a finite number"),
        ({"kp": 300.0}, "kp=300 1/s is more than the rate (200 Hz)"),
        ({"ks": -1.0}, "ks must be at least 0"),
        ({"method": "fastest"}, "method must be one of priority, best, gradient, got 'fastest'"),
        ({"secondary": "elbow"}, "secondary must be one of none, posture"),
        ({"secondary": "clearance"}, "secondary=clearance needs obstacles"),
        ({"command_interface": "effort"}, "command_interface must be one of position, trajectory"),
        ({"margin": 0.2}, "influence (0.1 m) must be greater than margin (0.2 m)"),
        ({"velocity_limits": [1.0, 0.0]}, "velocity_limits[1] must be positive"),
        ({"acceleration_limits": "fast"}, "acceleration_limits must be a list of numbers"),
        ({"load": [0.0, -10.0]}, "load must have 3 values"),
        ({"posture": [0.0, math.nan]}, "posture[1] must be a finite number"),
        ({"position_limits": 1}, "position_limits must be true or false"),
        ({"package_dirs": "/opt"}, "package_dirs must be a list of strings"),
        ({"obstacle_names": ["a", "a"]}, "obstacle_names names 'a' twice"),
        ({"obstacle_names": ["a.b"]}, "is not a parameter name"),
        ({"obstacles": {"post": {"type": "cone"}}}, "obstacles.post.type must be one of sphere, box"),
        ({"obstacles": {"post": {"type": "sphere"}}}, "obstacles.post.radius must be given for a sphere"),
        ({"obstacles": {"post": {"type": "box", "size": [0.1, 0.1]}}}, "obstacles.post.size must have 3"),
        ({"obstacles": {"post": {"type": "mesh"}}}, "obstacles.post.mesh must be given for a mesh"),
        (
            {"obstacles": {"post": {"type": "sphere", "radius": 0.1, "orientation": [0.0] * 4}}},
            "obstacles.post.orientation is the zero quaternion",
        ),
    ],
)
def test_a_bad_parameter_is_refused_with_its_name_and_the_reason(
    changes: dict[str, Any], message: str
) -> None:
    with pytest.raises(redik.InvalidInput, match=re.escape(message)):
        Settings.parse(values(**changes))


def test_an_obstacle_gets_a_unit_quaternion() -> None:
    fields = {"type": "capsule", "radius": 0.05, "length": 0.4, "orientation": [0.0, 0.0, 2.0, 2.0]}
    (spec,) = Settings.parse(values(obstacles={"post": fields})).obstacles
    assert spec.orientation == pytest.approx((0.0, 0.0, math.sqrt(0.5), math.sqrt(0.5)))


@pytest.fixture(scope="module")
def panda() -> redik.Robot:
    return redik.load("panda", tip=TIP)


def test_joint_states_are_matched_by_name_in_any_order_with_extra_joints_ignored(panda: redik.Robot) -> None:
    chain = Chain(panda)
    q = panda.random_configuration(rng=3)
    names = ["panda_finger_joint1", *reversed(chain.names)]
    positions = [0.04, *q[::-1].tolist()]
    np.testing.assert_array_equal(chain.configuration(names, positions), q)
    np.testing.assert_array_equal(chain.positions(q), q)  # the Panda's chain: q in URDF order


@pytest.mark.parametrize(
    ("kind", "names", "positions", "message"),
    [
        ("lengths", "all", [0.0] * 6, "it names 7 joints but gives 6 positions"),
        (
            "duplicate",
            ["panda_joint1", *[f"panda_joint{i}" for i in range(1, 8)]],
            [0.0] * 8,
            "names panda_joint1 twice",
        ),
        ("missing", "first6", [0.0] * 6, "it lacks the chain's joints panda_joint7 (the chain"),
        ("unknown", ["elbow", "wrist"], [0.0, 0.0], "it names elbow, wrist, which the chain has not"),
        (
            "not_finite",
            "all",
            [0.0, 0.0, math.inf, 0.0, 0.0, 0.0, 0.0],
            "the position of panda_joint3 is inf",
        ),
    ],
)
def test_a_bad_joint_state_is_refused_with_its_kind(
    panda: redik.Robot, kind: str, names: Any, positions: list[float], message: str
) -> None:
    chain = Chain(panda)
    chosen = (
        {"all": list(chain.names), "first6": list(chain.names[:6])}.get(names, names)
        if isinstance(names, str)
        else names
    )
    with pytest.raises(BadMessage, match=re.escape(message)) as caught:
        chain.configuration(chosen, positions)
    assert caught.value.kind == kind


def test_a_chain_the_node_cannot_drive_is_refused() -> None:
    with pytest.raises(redik.InvalidInput, match="root_joint is a JointModelFreeFlyer with 7 coordinates"):
        Chain(redik.load("talos", tip="gripper_left_joint"))


def test_the_plan_builds_the_limits_and_refuses_limits_of_the_wrong_length(panda: redik.Robot) -> None:
    q = panda.neutral()
    plan = Plan(panda, Settings.parse(values(velocity_limits=[0.5], acceleration_limits=[3.0])), q)
    assert plan.frame == "panda_link0" and np.allclose(plan.base_placement.homogeneous, np.eye(4))
    velocity = next(limit for limit in plan.limits if isinstance(limit, redik.VelocityLimit))
    np.testing.assert_array_equal(velocity.velocity, np.full(7, 0.5))
    np.testing.assert_array_equal(velocity.acceleration, np.full(7, 3.0))
    assert plan.collisions is None and isinstance(plan.secondary, redik.JointCentringTask)
    with pytest.raises(redik.InvalidInput, match="velocity_limits must have one value or 7"):
        Plan(panda, Settings.parse(values(velocity_limits=[0.5, 0.5])), q)
    with pytest.raises(redik.InvalidInput, match="q_ref"):
        Plan(panda, Settings.parse(values(secondary="posture", posture=[0.0, 0.0])), q)


def test_the_clearance_secondary_keeps_clear_of_the_obstacles_the_collisions_limit_holds(
    panda: redik.Robot,
) -> None:
    fields = {"type": "capsule", "position": [0.4, 0.0, 0.3], "radius": 0.05, "length": 0.4}
    settings = Settings.parse(values(secondary="clearance", influence=0.15, obstacles={"post": fields}))
    plan = Plan(panda, settings, panda.neutral())
    assert isinstance(plan.secondary, redik.ClearanceTask) and plan.secondary.influence == 0.15
    assert plan.collisions is not None and plan.collisions.margin == 0.02
    assert plan.secondary.pairs.obstacles == plan.collisions.pairs.obstacles == plan.obstacles


def test_the_plan_places_obstacles_and_loads_in_the_base_frame(panda: redik.Robot) -> None:
    base = redik.load("panda", tip=TIP, base="panda_link2")
    fields = {"type": "box", "position": [0.3, 0.0, 0.2], "size": [0.1, 0.1, 0.1]}
    settings = Settings.parse(
        values(base="panda_link2", secondary="static_torque", obstacles={"box": fields})
    )
    plan = Plan(base, settings, base.neutral())
    placement = base.frame_placement(base.neutral(), "panda_link2")
    (box,) = plan.obstacles
    np.testing.assert_allclose(box.pose.translation, placement.act(np.array([0.3, 0.0, 0.2])))
    assert not np.allclose(placement.rotation, np.eye(3))  # the base frame is turned: the test can fail
    force = plan.secondary.force[:3]  # type: ignore[union-attr]
    np.testing.assert_allclose(force, placement.rotation @ [0.0, 0.0, -10.0], atol=1e-12)


def test_a_reference_rests_then_moves_with_minimum_jerk_then_rests_at_the_goal() -> None:
    start, goal = np.zeros(3), np.array([0.3, 0.0, 0.0])
    reference = Reference(start, 1.0)
    assert reference(5.0).target is start and not reference(5.0).velocity.any()
    reference.move(start, goal, 2.0, 1.0)
    middle = reference(2.5)
    np.testing.assert_allclose(middle.target, [0.15, 0.0, 0.0])
    assert middle.velocity[0] == pytest.approx(0.3 * 30.0 / 16.0)  # ds/dtau at tau = 1/2 is 30/16
    assert not reference.finished(2.9) and reference.finished(3.0)
    np.testing.assert_array_equal(reference(4.0).target, goal)
    assert not reference(4.0).velocity.any()
    pose = Reference(pin.SE3.Identity(), 0.0)
    assert pose(0.0).velocity.shape == (6,)


def test_the_motion_lasts_as_the_speeds_say(panda: redik.Robot) -> None:
    plan = Plan(panda, Settings.parse(values(linear_speed=0.5, angular_speed=0.25)), panda.neutral())
    turned = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, 1.0), np.array([0.1, 0.0, 0.0]))
    assert plan.duration(pin.SE3.Identity(), turned) == pytest.approx(4.0)  # 1 rad at 0.25 rad/s
    assert plan.duration(np.zeros(3), np.array([0.0, 0.2, 0.0])) == pytest.approx(0.4)
    assert plan.duration(np.zeros(3), np.zeros(3)) == plan.settings.dt


def test_import_redik_and_its_command_line_never_import_rclpy() -> None:
    code = "import sys, redik, redik.cli; redik.cli.build_parser(); print('rclpy' in sys.modules)"
    printed = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, cwd=ROOT
    )
    assert printed.stdout.strip() == "False"


def test_without_rclpy_the_node_says_how_to_install_it(monkeypatch: pytest.MonkeyPatch) -> None:
    found = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None if name == "rclpy" else found(name))
    with pytest.raises(redik.RedikError, match=re.escape('pip install "redik[ros]"')):
        redik.ros.ControllerNode  # noqa: B018


def test_the_docs_list_every_parameter_with_its_default() -> None:
    docs = (ROOT / "docs" / "ros.md").read_text()
    rows = dict(re.findall(r"^\| `([a-z_]+)` \| ([^|]+) \|", docs, flags=re.MULTILINE))
    for item in (*PARAMETERS, *OBSTACLE_FIELDS):
        shown = rows[item.name].strip().strip("`")
        if item.name in ("tip", "type"):
            assert shown == "(required)"
        elif isinstance(item.default, bool):
            assert shown == str(item.default).lower(), item.name
        elif isinstance(item.default, str):
            assert shown == (item.default or '""'), item.name
        else:
            assert shown == str(item.default).replace("'", '"'), item.name
