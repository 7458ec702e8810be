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


def finite_difference(function, robot: redik.Robot, q: np.ndarray, step: float = 1e-5) -> np.ndarray:
    """Fourth-order central differences of ``function`` along each tangent direction, on the manifold.

    Their truncation error is O(step^4) and their rounding error O(eps |f| / step): at 1e-5 both are
    near 1e-11 of the derivatives of the smooth tasks here, where a second-order stencil needed a step
    of 1e-6 and left a rounding error of 1e-8 (1e-16 / 1e-6, relative to |f| / |f'|). A function that is
    only C^1 (a clearance, whose pairs change features) wants the smaller step of its own test.
    """
    columns = []
    for direction in np.eye(robot.nv):
        at = [function(pin.integrate(robot.model, q, k * step * direction)) for k in (-2, -1, 1, 2)]
        columns.append((at[0] - 8.0 * at[1] + 8.0 * at[2] - at[3]) / (12.0 * step))
    return np.stack(columns, axis=-1)


def require_mujoco() -> None:
    """Skip the calling test module without the ``[mujoco]`` extra; fail where REDIK_REQUIRE_MUJOCO=1."""
    if importlib.util.find_spec("mujoco") is not None:
        return
    reason = "mujoco is not installed (pip install 'redik[mujoco]')"
    if os.environ.get("REDIK_REQUIRE_MUJOCO") == "1":
        pytest.fail(f"{reason}; REDIK_REQUIRE_MUJOCO=1 requires these tests to run", pytrace=False)
    pytest.skip(reason, allow_module_level=True)


def resolved(
    jacobians: np.ndarray,
    wanted: np.ndarray,
    dims: np.ndarray,
    method: int,
    weighting: np.ndarray | None = None,
    *,
    damping: float = 0.0,
    box: tuple[np.ndarray, np.ndarray] | None = None,
    rows: tuple[np.ndarray, np.ndarray] | None = None,
):
    """One step of redik.resolve.kernel's door for wanted increments: gains and weights of 1, r = -wanted."""
    from redik.resolve.kernel import Box, Resolution, Rows, resolve
    from redik.resolve.methods import RTOL

    dims = [int(d) for d in dims]
    resolution = Resolution(dims, np.ones(sum(dims)), np.ones(len(dims)), method, damping, RTOL)
    if weighting is not None and weighting.size:
        resolution.weighting = weighting
    return resolve(
        resolution,
        jacobians,
        -np.asarray(wanted, dtype=float),
        None if box is None else Box(*box),
        None if rows is None else Rows(*rows),
    )


def workspace_obstacles() -> list[redik.Obstacle]:
    """A sphere, a thin box and a tilted capsule in the workspace of the Panda and the UR5."""
    tilted = pin.SE3(pin.utils.rotate("x", 0.7) @ pin.utils.rotate("z", 0.3), np.array([0.3, -0.3, 0.4]))
    return [
        redik.Obstacle.sphere([0.4, 0.2, 0.5], 0.08),
        redik.Obstacle.box(pin.SE3(pin.utils.rotate("z", 0.4), np.array([0.5, 0.0, 0.2])), [0.3, 0.4, 0.05]),
        redik.Obstacle.capsule(tilted, 0.05, 0.4),
    ]
