"""Shared robots and helpers for the test suite."""

from __future__ import annotations

import importlib.util
import os
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import redik

ROOT = Path(__file__).resolve().parents[1]
PLANAR_4R = ROOT / "robots" / "planar_4r.urdf"

# The paper's setting, Section 6.
PAPER_Q0 = np.array([2.43, -2.18, 0.70, -1.57])
PAPER_TARGET = np.array([1.2, 0.9])
PAPER_FORCE = np.array([0.0, 1.0, 0.0])


@pytest.fixture(scope="session")
def zoo_arms() -> dict[str, redik.Robot]:
    """The arms of the zoo, each loaded on first use by :func:`zoo_arm` and kept for the session."""
    return {}


def zoo_arm(arms: dict[str, redik.Robot], name: str) -> redik.Robot:
    if name not in arms:
        arms[name] = redik.zoo.load_arm(name)
    return arms[name]


@pytest.fixture(scope="session")
def planar() -> redik.Robot:
    return redik.load(PLANAR_4R)


@pytest.fixture(scope="session")
def panda() -> redik.Robot:
    return redik.load("panda", tip="panda_hand_tcp")


@pytest.fixture(scope="session")
def ur5() -> redik.Robot:
    return redik.load("ur5", tip="tool0")


@pytest.fixture(scope="session")
def panda_capsules() -> redik.Robot:
    """example-robot-data's Panda whose collision geometry is capsules and spheres."""
    return redik.load("panda_collision", tip="panda_hand_tcp")


@pytest.fixture(scope="session")
def kinova() -> redik.Robot:
    return redik.load("kinova", tip="j2s6s200_end_effector")


@pytest.fixture(scope="session")
def so100() -> redik.Robot:
    """A 5-joint arm whose joint 'gripper' shares its name with a link."""
    return redik.load("so100", tip="gripper", base="base")


@pytest.fixture(scope="session")
def talos() -> redik.Robot:
    """The full humanoid on its free-flyer (nq 39, nv 38)."""
    return redik.load("talos")


@pytest.fixture(scope="session")
def anymal_kinova() -> redik.Robot:
    """A quadruped with a 6-joint arm on its back, on its free-flyer."""
    return redik.load("anymal_kinova")


@pytest.fixture(scope="session")
def half_sitting() -> np.ndarray:
    """Talos standing on bent knees (example-robot-data's reference posture), shape (39,)."""
    from example_robot_data.robots_loader import ROBOTS

    return np.array(ROBOTS["talos"]().robot.q0)


# Frames of the floating-base robots that the whole-body tests hold, reach with and compare.
WHOLE_BODY_FRAMES = {
    "talos": ("left_sole_link", "right_sole_link", "gripper_right_base_link", "gripper_left_base_link"),
    "anymal_kinova": ("LF_FOOT", "RH_FOOT", "j2s6s200_end_effector", "base"),
}


def finite_difference(function, robot: redik.Robot, q: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Central differences of ``function`` along each tangent direction, on the manifold."""
    columns = []
    for direction in np.eye(robot.nv):
        forward = function(pin.integrate(robot.model, q, step * direction))
        backward = function(pin.integrate(robot.model, q, -step * direction))
        columns.append((forward - backward) / (2.0 * step))
    return np.stack(columns, axis=-1)


def require_mujoco() -> None:
    """Skip the calling test module without the ``[mujoco]`` extra; fail where REDIK_REQUIRE_MUJOCO=1."""
    if importlib.util.find_spec("mujoco") is not None:
        return
    reason = "mujoco is not installed (pip install 'redik[mujoco]')"
    if os.environ.get("REDIK_REQUIRE_MUJOCO") == "1":
        pytest.fail(f"{reason}; REDIK_REQUIRE_MUJOCO=1 requires these tests to run", pytrace=False)
    pytest.skip(reason, allow_module_level=True)
