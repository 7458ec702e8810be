"""load(..., floating_base=True): a free-flyer under any URDF, kept on SE(3) by pinocchio.integrate."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import PLANAR_4R

FLOATING_ROOT = """<robot name="floating">
  <link name="world"/>
  <link name="body"/>
  <joint name="float" type="floating"><parent link="world"/><child link="body"/></joint>
</robot>
"""


@pytest.fixture(scope="module")
def floating_arm() -> redik.Robot:
    return redik.load(PLANAR_4R, floating_base=True)


def test_a_free_flyer_goes_under_the_urdf_root(floating_arm: redik.Robot, planar: redik.Robot) -> None:
    assert (floating_arm.nq, floating_arm.nv) == (planar.nq + 7, planar.nv + 6)
    assert floating_arm.model.joints[1].shortname() == "JointModelFreeFlyer"
    assert floating_arm.joint_names[0] == "root_joint"
    # At the identity base the arm is where the fixed one is; a base placement moves every frame.
    q = planar.random_configuration(0)
    base = pin.SE3(pin.exp3(np.array([0.2, -0.4, 0.9])), np.array([0.5, -1.0, 0.3]))
    floating_q = np.concatenate([pin.SE3ToXYZQUAT(base), q])
    neutral_q = np.concatenate([pin.neutral(floating_arm.model)[:7], q])
    fixed = planar.frame_placement(q, "ee")
    assert floating_arm.frame_placement(neutral_q, "ee").isApprox(fixed, 1e-12)
    assert floating_arm.frame_placement(floating_q, "ee").isApprox(base * fixed, 1e-12)


def test_the_free_flyer_stays_on_se3_through_integrate(floating_arm: redik.Robot) -> None:
    rng = np.random.default_rng(1)
    q = floating_arm.random_configuration(rng)
    for _ in range(200):
        q = pin.integrate(floating_arm.model, q, rng.normal(scale=0.7, size=floating_arm.nv))
        assert abs(np.linalg.norm(q[3:7]) - 1.0) < 1e-12
        floating_arm.configuration(q)  # a valid configuration: unit quaternion
    # integrate and difference are inverse on the manifold, base included.
    dq = rng.normal(size=floating_arm.nv)
    np.testing.assert_allclose(floating_arm.difference(q, floating_arm.integrate(q, dq)), dq, atol=1e-10)


def test_tasks_see_the_base_move(floating_arm: redik.Robot) -> None:
    """Translating the base translates the end and the centre of mass one for one, in the base's axes."""
    q = floating_arm.random_configuration(2)
    rotation = pin.Quaternion(q[3:7]).toRotationMatrix()
    tip = redik.PositionTask(floating_arm, "ee", np.zeros(3)).jacobian(q)
    com = redik.ComTask(floating_arm, np.zeros(3)).jacobian(q)
    np.testing.assert_allclose(tip[:, :3], rotation, atol=1e-12)
    np.testing.assert_allclose(com[:, :3], rotation, atol=1e-12)


def test_an_example_robot_gets_one_and_talos_keeps_its_own(talos: redik.Robot) -> None:
    panda = redik.load("panda", tip="panda_hand_tcp", floating_base=True)
    assert (panda.nq, panda.nv) == (14, 13) and panda.model.joints[1].shortname() == "JointModelFreeFlyer"
    assert panda.visual_model is not None and panda.visual_model.ngeoms > 0
    assert talos.model.joints[1].shortname() == "JointModelFreeFlyer"  # loaded without asking
    with pytest.raises(redik.InvalidInput, match=r"'talos' already stands on a free-flyer"):
        redik.load("talos", floating_base=True)


def test_a_urdf_with_a_floating_root_refuses_a_second(tmp_path: Path) -> None:
    path = tmp_path / "floating.urdf"
    path.write_text(FLOATING_ROOT)
    assert redik.load(path).model.joints[1].shortname() == "JointModelFreeFlyer"
    with pytest.raises(redik.InvalidInput, match=r"'floating' already stands on a free-flyer \('float'\)"):
        redik.load(path, floating_base=True)
    with pytest.raises(redik.InvalidInput, match="floating_base must be True or False"):
        redik.load(PLANAR_4R, floating_base="yes")  # type: ignore[arg-type]
