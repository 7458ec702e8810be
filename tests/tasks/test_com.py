"""The centre-of-mass task against Pinocchio's own centre of mass, and its bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import redik

MASSLESS = """<robot name="massless">
  <link name="base"/>
  <link name="arm"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_residual_is_pinocchio_centre_of_mass_minus_target(talos: redik.Robot) -> None:
    q = talos.random_configuration(2)
    target = np.array([0.1, -0.2, 0.8])
    data = talos.model.createData()
    expected = pin.centerOfMass(talos.model, data, q) - target
    np.testing.assert_allclose(redik.ComTask(talos, target).residual(q), expected, atol=1e-12)
    task = redik.ComTask(talos, target[[2, 0]], axes="zx")
    np.testing.assert_allclose(task.residual(q), expected[[2, 0]], atol=1e-12)
    assert task.dim == 2 and task.jacobian(q).shape == (2, talos.nv)


def test_a_stale_kinematics_still_gives_its_own_centre_of_mass(panda: redik.Robot) -> None:
    first, second = panda.random_configuration(0), panda.random_configuration(1)
    kinematics = panda.kinematics(first)
    panda.kinematics(second).com()
    expected = pin.centerOfMass(panda.model, panda.model.createData(), first)
    np.testing.assert_allclose(kinematics.com(), expected, atol=1e-12)
    assert kinematics.com_jacobian().shape == (3, panda.nv)


def test_the_free_flyer_carries_the_centre_of_mass(talos: redik.Robot) -> None:
    """Translating the base translates the centre of mass: the base's linear columns are R_base."""
    q = talos.random_configuration(4)
    jacobian = redik.ComTask(talos, np.zeros(3)).jacobian(q)
    rotation = pin.Quaternion(q[3:7]).toRotationMatrix()
    np.testing.assert_allclose(jacobian[:, :3], rotation, atol=1e-12)


def test_a_com_target_is_reached_by_the_solver(panda: redik.Robot) -> None:
    goal = panda.kinematics(panda.random_configuration(5)).com()
    task = redik.ComTask(panda, goal)
    result = redik.solve(task, None, panda.random_configuration(6), max_iter=200)
    assert result.converged
    np.testing.assert_allclose(panda.kinematics(result.q).com(), goal, atol=1e-9)


def test_a_robot_without_mass_gets_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "massless.urdf"
    path.write_text(MASSLESS)
    robot = redik.load(path)
    with pytest.raises(redik.InvalidInput, match=r"ComTask needs a robot with mass.*'massless' weighs 0"):
        redik.ComTask(robot, np.zeros(3))


def test_a_robot_whose_only_mass_is_fixed_says_where_it_is() -> None:
    """It said the robot weighs 0 kg and its URDF gives no mass, of a robot with 2 kg on its base."""
    heavy_base = MASSLESS.replace(
        '<link name="base"/>',
        '<link name="base"><inertial><mass value="2"/>'
        '<inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>',
    )
    robot = redik.load_string(heavy_base)
    with pytest.raises(redik.InvalidInput) as info:
        redik.ComTask(robot, np.zeros(3))
    for needle in ("2 kg", "fixed to the world", "no joint moves", "floating_base=True"):
        assert needle in str(info.value), str(info.value)


@pytest.mark.parametrize(
    ("target", "axes", "match"),
    [
        ([0.0, 0.0], "xyz", r"target must be a finite vector of shape \(3,\)"),
        ([0.0, np.nan], "xy", r"target\[1\] is nan"),
        ([0.0, 0.0, 0.0], "xw", "axes must be distinct letters"),
    ],
)
def test_bad_targets_and_axes(panda: redik.Robot, target: list[float], axes: str, match: str) -> None:
    with pytest.raises(redik.InvalidInput, match=match):
        redik.ComTask(panda, target, axes=axes)
