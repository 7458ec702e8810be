"""MujocoArm: the MuJoCo model built from a robot's URDF agrees with redik's model.

These need the ``[mujoco]`` extra (``pip install "redik[mujoco]"``) and are
skipped without it, except where REDIK_REQUIRE_MUJOCO=1 (CI sets it), where
they fail.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import PLANAR_4R, require_mujoco

require_mujoco()

import mujoco  # noqa: E402  (after the check above)

from redik.sim import MujocoArm, Payload  # noqa: E402


@pytest.fixture(scope="module")
def panda_arm(panda: redik.Robot) -> MujocoArm:
    return MujocoArm(panda)


def _bodies(arm: MujocoArm) -> list[tuple[int, str]]:
    """The MuJoCo bodies that are links of the robot, with their names."""
    model = arm.model
    names = [(body, model.body(body).name) for body in range(1, model.nbody)]
    return [(body, name) for body, name in names if arm.robot.model.existFrame(name, pin.FrameType.BODY)]


def _largest_placement_error(arm: MujocoArm, q: np.ndarray) -> float:
    arm.reset(q)
    errors = []
    for body, name in _bodies(arm):
        placement = arm.robot.frame_placement(q, name)
        errors.append(np.abs(arm.data.xpos[body] - placement.translation).max())
        errors.append(np.abs(arm.data.xmat[body].reshape(3, 3) - placement.rotation).max())
    return max(errors)


ROBOTS = {
    "panda": ("panda", {"tip": "panda_hand_tcp"}),
    "planar_4r": (PLANAR_4R, {}),
    "so100": ("so100", {"tip": "gripper", "base": "base"}),
    "double_pendulum_continuous": ("double_pendulum_continuous", {}),
    "panda_uncut": ("panda", {}),
}


@pytest.mark.parametrize("name", sorted(ROBOTS))
def test_every_link_is_where_redik_puts_it(name: str) -> None:
    """The forward kinematics agree at random configurations, on every link of the robot.

    so100 stands on a locked free-flyer (its root is placed from redik's model),
    the pendulum has continuous joints ((cos, sin) in redik, an angle in MuJoCo),
    and the uncut Panda moves its fingers, one of which mimics the other.
    """
    source, cut = ROBOTS[name]
    robot = redik.load(source, **cut)
    arm = MujocoArm(robot)
    assert len(_bodies(arm)) >= robot.nv
    rng = np.random.default_rng(3)
    for _ in range(10):
        q = robot.random_configuration(rng)
        assert _largest_placement_error(arm, q) < 1e-9
        np.testing.assert_allclose(arm.q, q, atol=1e-12)


@pytest.mark.parametrize("robot_name", ["panda", "planar"])
def test_the_joint_limits_are_redik_s(robot_name: str, request: pytest.FixtureRequest) -> None:
    robot = request.getfixturevalue(robot_name)
    arm = MujocoArm(robot)
    for name, joint in zip(robot.joint_names, robot.model.joints[1:], strict=True):
        mujoco_joint = arm.model.joint(arm.mujoco_names[name])
        assert mujoco_joint.limited[0]
        np.testing.assert_array_equal(
            mujoco_joint.range, [robot.lower[joint.idx_q], robot.upper[joint.idx_q]], err_msg=name
        )
    if robot_name == "planar":
        np.testing.assert_allclose(arm.model.jnt_range, [[-4 * np.pi, 4 * np.pi]] * 4)


def test_a_continuous_joint_has_no_limit_in_mujoco() -> None:
    arm = MujocoArm(redik.load("double_pendulum_continuous"))
    assert arm.model.njnt == 2
    assert not arm.model.jnt_limited.any()


@pytest.mark.parametrize("robot_name", ["panda", "planar"])
def test_gravity_and_inertia_are_pinocchio_s(robot_name: str, request: pytest.FixtureRequest) -> None:
    """MuJoCo's bias forces at rest and its mass matrix are Pinocchio's g(q) and M(q): the same inertias."""
    robot = request.getfixturevalue(robot_name)
    arm = MujocoArm(robot)
    data = robot.model.createData()
    rng = np.random.default_rng(5)
    for _ in range(5):
        q = robot.random_configuration(rng)
        arm.reset(q)
        gravity = pin.computeGeneralizedGravity(robot.model, data, q)
        np.testing.assert_allclose(arm.data.qfrc_bias, gravity, atol=1e-9 * max(1.0, np.abs(gravity).max()))
        inertia = np.zeros((arm.model.nv, arm.model.nv))
        mujoco.mj_fullM(arm.model, arm.data, inertia)
        np.testing.assert_allclose(inertia, pin.crba(robot.model, data, q), atol=1e-9)


def test_joint_names_map_both_ways(panda_arm: MujocoArm) -> None:
    assert list(panda_arm.mujoco_names) == panda_arm.robot.joint_names
    assert {mujoco: redik for redik, mujoco in panda_arm.mujoco_names.items()} == panda_arm.redik_names
    mujoco_joints = {panda_arm.model.joint(j).name for j in range(panda_arm.model.njnt)}
    assert mujoco_joints == set(panda_arm.redik_names)


def test_the_joints_the_robot_locks_are_fixed(panda_arm: MujocoArm) -> None:
    """Cut at the hand, the Panda's fingers are locked: MuJoCo has 7 joints, and 7 servos of each kind."""
    assert panda_arm.locked == ("panda_finger_joint1", "panda_finger_joint2")
    assert panda_arm.model.nq == 7
    assert panda_arm.model.nu == 14
    assert MujocoArm(panda_arm.robot, control="torque").model.nu == 21  # and a motor each for g(q)
    assert panda_arm.model.neq == 0
    assert panda_arm.skipped == ()


def test_a_mimic_joint_follows_its_directing_joint() -> None:
    """Uncut, the Panda's second finger mimics the first: a joint equality, no actuator of its own."""
    robot = redik.load("panda")
    arm = MujocoArm(robot)
    assert robot.nq == 8 and arm.model.nq == 9
    assert arm.model.neq == 1 and arm.model.nu == 2 * robot.nv
    q = robot.neutral()
    q[7] = 0.03
    arm.reset(q)
    fingers = [arm.model.joint(name).qposadr[0] for name in ("panda_finger_joint1", "panda_finger_joint2")]
    np.testing.assert_allclose(arm.data.qpos[fingers], [0.03, 0.03])


def test_the_collision_geometry_is_redik_s(panda: redik.Robot) -> None:
    """MuJoCo's distances from the hulls of the Panda's meshes to a sphere are coal's, to a micrometre."""
    sphere = redik.Obstacle.sphere([0.4, 0.2, 0.5], 0.05, name="ball")
    arm = MujocoArm(panda, sphere)
    collisions = redik.Collisions(panda, sphere, allow_start_in_collision=True)
    on_sphere = [i for i, names in enumerate(collisions.pairs.names) if names[1] == "ball"]
    assert arm.model.ngeom == len(panda.collision_model.geometryObjects) + 1
    rng = np.random.default_rng(2)
    compared = 0
    for _ in range(20):
        q = panda.random_configuration(rng)
        arm.reset(q)
        expected = collisions.pairs.signed_distances(panda.kinematics(q))[on_sphere].min()
        if expected < 0.5:
            compared += 1
            assert abs(arm.clearance() - expected) < 1e-6
    assert compared >= 10


def test_obstacles_of_every_shape_become_geoms(panda: redik.Robot, tmp_path: Path) -> None:
    pose = pin.SE3(pin.utils.rpyToMatrix(0.1, 0.2, 0.3), np.array([0.5, -0.3, 0.4]))
    cube = tmp_path / "cube.stl"
    cube.write_bytes(_cube_stl(0.1))
    obstacles = [
        redik.Obstacle.sphere([0.5, 0.0, 0.5], 0.05),
        redik.Obstacle.box(pose, [0.1, 0.2, 0.3]),
        redik.Obstacle.capsule(pose, 0.04, 0.2),
        redik.Obstacle.mesh(cube, pose, name="cube"),
    ]
    arm = MujocoArm(panda, redik.Collisions(panda, obstacles, allow_start_in_collision=True))
    assert arm.obstacle_names == ("sphere", "box", "capsule", "cube")
    geoms = [arm.model.geom(f"obstacle:{name}") for name in arm.obstacle_names]
    types = [mujoco.mjtGeom(int(geom.type[0])) for geom in geoms]
    assert types == [
        mujoco.mjtGeom.mjGEOM_SPHERE,
        mujoco.mjtGeom.mjGEOM_BOX,
        mujoco.mjtGeom.mjGEOM_CAPSULE,
        mujoco.mjtGeom.mjGEOM_MESH,
    ]
    np.testing.assert_allclose(geoms[1].size, [0.05, 0.1, 0.15])
    np.testing.assert_allclose(geoms[2].size[:2], [0.04, 0.1])
    np.testing.assert_allclose(arm.model.geom_aabb[geoms[3].id][3:], [0.05, 0.05, 0.05], atol=1e-9)


def test_a_mesh_in_a_format_mujoco_cannot_read_is_taken_from_pinocchio(tmp_path: Path) -> None:
    """A PLY collision mesh (MuJoCo reads STL and OBJ) reaches MuJoCo as the vertices Pinocchio loaded."""
    (tmp_path / "cube.ply").write_text(_cube_ply(0.1))
    urdf = tmp_path / "one_link.urdf"
    urdf.write_text(ONE_LINK.format(mesh="cube.ply"))
    robot = redik.load(urdf)
    sphere = redik.Obstacle.sphere([0.3, 0.0, 0.0], 0.05)
    arm = MujocoArm(robot, sphere)
    # The PLY file holds single-precision vertices: 0.05 to 7 digits.
    arm.reset([0.0])
    assert arm.clearance() == pytest.approx(0.3 - 0.05 - 0.05, abs=1e-7)
    arm.reset([np.pi / 4])  # the cube's edge turns towards the sphere
    assert arm.clearance() == pytest.approx(0.3 - 0.05 - 0.05 * np.sqrt(2), abs=1e-7)


def test_the_payload_weighs_on_the_hand(panda: redik.Robot) -> None:
    mass = 20.0 / 9.81
    plain, loaded = MujocoArm(panda), MujocoArm(panda, payload=Payload("panda_hand_tcp", mass))
    q = np.array([0.0, 0.6, 0.0, -1.6, 0.0, 2.2, 0.8])
    plain.reset(q)
    loaded.reset(q)
    static = redik.StaticTorqueTask(panda, "panda_hand_tcp", [0.0, 0.0, -20.0]).residual(q)
    # Holding a weight w at a frame takes tau = -J^T w more than the arm alone.
    np.testing.assert_allclose(loaded.data.qfrc_bias - plain.data.qfrc_bias, -static, atol=1e-9)


def test_bad_input_is_refused_by_name(panda: redik.Robot) -> None:
    with pytest.raises(redik.InvalidInput, match=r"redik\.Robot"):
        MujocoArm("panda")  # type: ignore[arg-type]
    with pytest.raises(redik.InvalidInput, match="control must be one of"):
        MujocoArm(panda, control="velocity")  # type: ignore[arg-type]
    with pytest.raises(redik.InvalidInput, match="kp"):
        MujocoArm(panda, kp=[1.0, 2.0])
    with pytest.raises(redik.InvalidInput, match="kd must be positive"):
        MujocoArm(panda, kd=-1.0)
    with pytest.raises(redik.InvalidInput, match="Payload"):
        MujocoArm(panda, payload=("panda_hand_tcp", 2.0))  # type: ignore[arg-type]
    with pytest.raises(redik.FrameNotFound):
        MujocoArm(panda, payload=Payload("panda_palm", 2.0))
    with pytest.raises(redik.InvalidInput, match="payload mass must be > 0"):
        MujocoArm(panda, payload=Payload("panda_hand_tcp", 0.0))
    with pytest.raises(redik.InvalidInput, match=r"obstacles\[1\]"):
        MujocoArm(panda, [redik.Obstacle.sphere([1, 0, 0], 0.1), "wall"])  # type: ignore[list-item]
    with pytest.raises(redik.InvalidInput, match="commanded q"):
        MujocoArm(panda).command(np.zeros(6), np.zeros(7))


def test_a_robot_without_a_urdf_or_on_a_free_flyer_is_refused(panda: redik.Robot) -> None:
    from_model = redik.Robot(panda.model, name="bare")
    with pytest.raises(redik.InvalidInput, match="has no URDF"):
        MujocoArm(from_model)
    with pytest.raises(redik.InvalidInput, match="free-flyer"):
        MujocoArm(redik.load(PLANAR_4R, floating_base=True))


def test_a_urdf_mujoco_cannot_simulate_is_refused_with_mujoco_s_reason(panda: redik.Robot) -> None:
    bare = re.sub(r"<collision>.*?</collision>", "", ONE_LINK, flags=re.DOTALL)
    massless = re.sub(r"<inertial>.*?</inertial>", "", bare, flags=re.DOTALL)
    with pytest.raises(redik.URDFError, match=r"MuJoCo cannot compile it: .*mass and inertia of moving"):
        MujocoArm(redik.load(massless))
    with pytest.raises(redik.URDFError, match="joint 'turn' is planar"):
        MujocoArm(redik.load(bare.replace('type="revolute"', 'type="planar"')))
    # A robot whose model is the Panda's but whose urdf_path names the 4R: not its URDF.
    mismatched = redik.Robot(panda.model, name="mismatched", urdf_path=str(PLANAR_4R))
    with pytest.raises(redik.URDFError, match="is not in"):
        MujocoArm(mismatched)


ONE_LINK = """<robot name="one_link">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <mass value="1.0"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <collision><geometry><mesh filename="{mesh}"/></geometry></collision>
  </link>
  <joint name="turn" type="revolute">
    <parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="1"/>
  </joint>
</robot>
"""

_CORNERS = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=float)
_FACES = [
    (0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1),
    (2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3),
]  # fmt: skip


def _cube_ply(side: float) -> str:
    vertices = "\n".join(" ".join(repr(float(c)) for c in corner) for corner in 0.5 * side * _CORNERS)
    faces = "\n".join(f"3 {a} {b} {c}" for a, b, c in _FACES)
    return (
        "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face 12\nproperty list uchar int vertex_indices\nend_header\n{vertices}\n{faces}\n"
    )


def _cube_stl(side: float) -> bytes:
    corners = 0.5 * side * _CORNERS
    triangles = np.array([corners[list(face)] for face in _FACES], dtype="<f4")
    records = np.zeros(
        len(triangles), dtype=[("normal", "<f4", 3), ("corners", "<f4", (3, 3)), ("pad", "<u2")]
    )
    records["corners"] = triangles
    return b" " * 80 + np.uint32(len(triangles)).tobytes() + records.tobytes()
