"""Shared robots and helpers for the test suite."""

from __future__ import annotations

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


def finite_difference(function, robot: redik.Robot, q: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Central differences of ``function`` along each tangent direction, on the manifold."""
    columns = []
    for direction in np.eye(robot.nv):
        forward = function(pin.integrate(robot.model, q, step * direction))
        backward = function(pin.integrate(robot.model, q, -step * direction))
        columns.append((forward - backward) / (2.0 * step))
    return np.stack(columns, axis=-1)
