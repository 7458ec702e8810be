"""JointCentringTask: each bounded joint's offset from the middle of its range."""

from __future__ import annotations

import numpy as np
import pytest

import redik


def test_the_residual_is_zero_mid_range_and_half_at_the_limits(panda: redik.Robot) -> None:
    task = redik.JointCentringTask(panda)
    middle = (panda.lower + panda.upper) / 2
    np.testing.assert_allclose(task.residual(middle), 0.0, atol=1e-15)
    np.testing.assert_allclose(task.residual(panda.upper), 0.5, atol=1e-15)
    np.testing.assert_allclose(task.residual(panda.lower), -0.5, atol=1e-15)
    # cost = n/2 * Liegeois' H at W = I
    q = panda.random_configuration(7)
    h = np.mean(((q - middle) / (panda.upper - panda.lower)) ** 2)
    assert task.cost(q) == pytest.approx(panda.nv / 2 * h, rel=1e-12)


def test_continuous_joints_are_left_out(kinova: redik.Robot) -> None:
    task = redik.JointCentringTask(kinova)
    assert task.dim == 3  # of six joints, three are continuous


def test_a_robot_without_bounded_joints_is_refused() -> None:
    text = """<robot name="wheel"><link name="a"/><link name="b"/>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
      <link name="c"/><joint name="tip" type="fixed"><parent link="b"/><child link="c"/></joint></robot>"""
    wheel = redik.load_string(text)
    with pytest.raises(redik.InvalidInput, match="no joint with two finite, distinct position limits"):
        redik.JointCentringTask(wheel)


def test_the_former_name_warns_and_builds_the_same_task(panda: redik.Robot) -> None:
    with pytest.warns(DeprecationWarning, match="JointCentringTask"):
        former = redik.JointLimitTask(panda)
    current = redik.JointCentringTask(panda)
    q = panda.random_configuration(5)
    np.testing.assert_array_equal(former.residual(q), current.residual(q))
    np.testing.assert_array_equal(former.jacobian(q), current.jacobian(q))
