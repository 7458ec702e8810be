"""Loading robots, cutting chains, limits and configuration arithmetic."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import PLANAR_4R


def test_planar_4r_is_the_papers_arm(planar: redik.Robot) -> None:
    assert (planar.nq, planar.nv) == (4, 4)
    assert planar.joint_names == ["joint1", "joint2", "joint3", "joint4"]
    assert planar.visual_model is not None and planar.visual_model.ngeoms >= 9
    stretched = planar.frame_placement(np.zeros(4), "ee").translation
    np.testing.assert_allclose(stretched, [3.4, 0.0, 0.0], atol=1e-12)


def test_tip_cuts_the_panda_to_its_arm(panda: redik.Robot) -> None:
    assert (panda.nq, panda.nv) == (7, 7)
    assert panda.joint_names == [f"panda_joint{i}" for i in range(1, 8)]
    assert panda.tip == "panda_hand_tcp"
    assert panda.visual_model is not None and panda.visual_model.ngeoms > 0
    full = redik.load("panda")
    # Seven arm joints and one finger joint: the other finger mimics it.
    assert full.nq == 8
    assert full.mimic_joints == ("panda_finger_joint2",)


def test_base_and_tip_select_a_sub_chain() -> None:
    robot = redik.load("panda", tip="panda_link5", base="panda_link2")
    assert robot.joint_names == ["panda_joint3", "panda_joint4", "panda_joint5"]


def test_locked_joints_keep_the_reference_posture() -> None:
    full = redik.load("panda")
    arm = redik.load("panda", tip="panda_link7")
    q = arm.random_configuration(0)
    q_full = np.concatenate([q, np.zeros(1)])
    expected = full.frame_placement(q_full, "panda_link7")
    assert np.allclose(arm.frame_placement(q, "panda_link7").homogeneous, expected.homogeneous)


def test_random_configurations_respect_the_limits(panda: redik.Robot) -> None:
    rng = np.random.default_rng(0)
    samples = np.array([panda.random_configuration(rng) for _ in range(500)])
    assert np.all(samples >= panda.lower) and np.all(samples <= panda.upper)
    # uniform: every joint explores most of its range
    spread = (samples.max(axis=0) - samples.min(axis=0)) / (panda.upper - panda.lower)
    assert np.all(spread > 0.9)
    np.testing.assert_array_equal(panda.random_configuration(3), panda.random_configuration(3))


def test_continuous_joints_have_no_position_limit(kinova: redik.Robot) -> None:
    assert (kinova.nq, kinova.nv) == (9, 6)
    assert np.isinf(kinova.lower).sum() == 6  # three (cos, sin) pairs
    q = kinova.random_configuration(1)
    assert pin.isNormalized(kinova.model, q)
    dq = np.full(6, 0.3)
    q1 = kinova.integrate(q, dq)
    assert pin.isNormalized(kinova.model, q1)
    np.testing.assert_allclose(kinova.difference(q, q1), dq, atol=1e-12)


def test_frame_ids_accept_names_and_indices(planar: redik.Robot) -> None:
    index = planar.frame_id("ee")
    assert planar.frame_id(index) == index
    assert planar.model.frames[index].name == "ee"


def test_load_accepts_path_objects_and_strings() -> None:
    assert redik.load(PLANAR_4R).nq == redik.load(str(PLANAR_4R)).nq == 4


def test_a_name_shared_by_a_joint_and_a_link_means_the_link(so100: redik.Robot) -> None:
    """so100 calls both its last link and its finger joint 'gripper'; Pinocchio cannot cut it as is."""
    frame = so100.model.frames[so100.frame_id("gripper")]
    assert frame.type == pin.FrameType.BODY
    assert so100.joint_names == ["shoulder_pan", "shoulder_lift", "elbow_flex", "wrist_flex", "wrist_roll"]
    full = redik.load("so100")
    q = so100.random_configuration(0)
    q_full = np.concatenate([pin.neutral(full.model)[:7], q, [0.0]])
    np.testing.assert_allclose(
        so100.frame_placement(q, "gripper").homogeneous, full.frame_placement(q_full, "gripper").homogeneous
    )
    z1 = redik.load("z1", tip="gripperStator")
    assert z1.model.frames[z1.frame_id("gripperStator")].type == pin.FrameType.BODY


# -- a Robot built from a Pinocchio model passes the checks of a URDF ---------------------------------


def _arm(joint: pin.JointModel | None = None) -> pin.Model:
    """A one-joint arm with a unit mass on its link and a frame 'tip' at its end."""
    model = pin.Model()
    index = model.addJoint(0, joint or pin.JointModelRZ(), pin.SE3.Identity(), "shoulder")
    model.appendBodyToJoint(
        index, pin.Inertia(1.0, np.array([0.5, 0.0, 0.0]), np.eye(3) * 0.01), pin.SE3.Identity()
    )
    tip = pin.SE3(np.eye(3), np.array([1.0, 0.0, 0.0]))
    model.addFrame(pin.Frame("tip", index, 0, tip, pin.FrameType.OP_FRAME))
    return model


def _limit(attribute: str, value: float, model: pin.Model | None = None) -> pin.Model:
    model = model or _arm()
    values = np.array(getattr(model, attribute))
    values[0] = value
    setattr(model, attribute, values)
    return model


def _nan_origin() -> pin.Model:
    model = _arm()
    placement = pin.SE3.Identity()
    placement.translation = np.array([np.nan, 0.0, 0.0])
    model.jointPlacements[1] = placement
    return model


def _sheared_frame() -> pin.Model:
    model = _arm()
    frame = model.frames[model.getFrameId("tip")].copy()
    frame.placement = pin.SE3(np.diag([1.0, 2.0, 1.0]), np.zeros(3))
    model.frames[model.getFrameId("tip")] = frame
    return model


def _inertia(mass: float, rotational: np.ndarray) -> pin.Model:
    model = _arm()
    inertia = pin.Inertia(abs(mass), np.zeros(3), np.eye(3))
    inertia.mass, inertia.inertia = mass, rotational  # what the constructor would refuse
    model.inertias[1] = inertia
    return model


_BAD_MODELS = {
    "no_joint": (pin.Model, ["no moving joint"]),
    "zero_axis": (lambda: _arm(pin.JointModelRevoluteUnaligned(0.0, 0.0, 0.0)), ["joint 'shoulder'", "unit"]),
    "long_axis": (lambda: _arm(pin.JointModelPrismaticUnaligned(np.array([0.0, 2.0, 0.0]))), ["unit"]),
    "nan_origin": (_nan_origin, ["joint 'shoulder'", "placement", "finite"]),
    "sheared_frame": (_sheared_frame, ["frame 'tip'", "placement", "rotation"]),
    "limits_reversed": (
        lambda: _limit("lowerPositionLimit", 2.0, _limit("upperPositionLimit", 1.0)),
        ["'shoulder'", "lower", "upper"],
    ),
    "nan_limit": (lambda: _limit("upperPositionLimit", np.nan), ["'shoulder'", "NaN"]),
    "negative_velocity": (lambda: _limit("velocityLimit", -1.0), ["'shoulder'", "velocity", "negative"]),
    "negative_effort": (lambda: _limit("effortLimit", -1.0), ["'shoulder'", "effort", "negative"]),
    "negative_mass": (lambda: _inertia(-1.0, np.eye(3)), ["joint 'shoulder'", "mass", "negative"]),
    "indefinite": (
        lambda: _inertia(1.0, np.diag([1.0, -1.0, 1.0])),
        ["'shoulder'", "positive semi-definite"],
    ),
}


@pytest.mark.parametrize("case", sorted(_BAD_MODELS))
def test_a_model_is_refused_where_its_urdf_would_be(case: str) -> None:
    """The constructor ran no check: Robot(pin.Model()) had nq=0, and its first Jacobian crashed."""
    make, needles = _BAD_MODELS[case]
    with pytest.raises(redik.InvalidInput) as info:
        redik.Robot(make(), name="arm")
    for needle in needles:
        assert needle in str(info.value), str(info.value)


def test_a_good_model_and_the_arguments_are_checked() -> None:
    robot = redik.Robot(_arm(), name="arm")
    assert (robot.nq, robot.nv) == (1, 1)
    with pytest.raises(redik.InvalidInput, match=r"pinocchio\.Model"):
        redik.Robot("panda", name="arm")  # type: ignore[arg-type]
    with pytest.raises(redik.InvalidInput, match="name"):
        redik.Robot(_arm(), name=3)  # type: ignore[arg-type]
    with pytest.raises(redik.InvalidInput, match="collision_model"):
        redik.Robot(_arm(), name="arm", collision_model="meshes")  # type: ignore[arg-type]


def test_a_model_too_large_is_refused_with_the_limit() -> None:
    model = pin.Model()
    for index in range(redik.model.validation.MAX_DOF + 1):
        model.addJoint(index, pin.JointModelRZ(), pin.SE3.Identity(), f"j{index}")
    with pytest.raises(redik.InvalidInput, match="201 degrees of freedom"):
        redik.Robot(model, name="long")
