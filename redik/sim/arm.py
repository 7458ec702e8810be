r"""A redik robot simulated by MuJoCo: its model, its joint names both ways, its actuators and obstacles.

``MujocoArm`` compiles the robot's own URDF with MuJoCo
(``redik.sim.urdf``), so that the physics has the same joints, limits,
inertias and collision geometry as the redik model, and drives each joint
of the robot's configuration in one of two ways:

- ``"position"``: a servo, ``tau = kp (q_c - q) + kd (qdot_c - qdot)``: a
  MuJoCo position actuator (stiffness kp) beside a velocity actuator
  (damping kd) on each joint, whose targets are the commanded position and
  velocity. Gravity and the payload make it sag by ``g(q) / kp``.
- ``"torque"``: the same PD plus gravity compensation from Pinocchio,
  ``tau = kp (q_c - q) + kd (qdot_c - qdot) + g(q)``, where g holds the arm
  and its payload: a third actuator per joint, a motor, applies the g(q)
  that Pinocchio computes at every physics step. The PD stays in MuJoCo's
  actuators, whose damping MuJoCo integrates implicitly: computed outside
  the step, a damping of 100 N m s/rad makes the Panda's light wrist
  oscillate at a step of 0.5 ms.

Either way the joint's torque is clamped to the URDF's ``effort`` limit.
The joints that the robot locks are fixed in MuJoCo where the robot holds
them (the Panda cut at its hand, ``tip="panda_hand_tcp"``, has its fingers
fixed 1 mm open, where example-robot-data's reference configuration holds them). A
``<mimic>`` joint that moves follows its directing joint through a MuJoCo
joint equality and has no actuator of its own.

Contacts are simulated between the arm and the obstacles, not between two
links of the arm: the convex hulls of neighbouring links overlap (the
Panda's hand and its seventh link by 23 mm), and redik's self-collision
pairs come from the SRDF, which MuJoCo does not read.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import coal
import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput, URDFError
from ..limits import Collisions
from ..model import Robot
from ..model.collision import Obstacle
from ..model.collision.obstacle import labels
from .urdf import prepare

Control = Literal["position", "torque"]
CONTROLS = ("position", "torque")

#: The radius of the ball whose inertia a payload has, m.
PAYLOAD_RADIUS = 0.02

# Collision bits (contype, conaffinity): the arm's geoms collide with the obstacles, never with each other.
_ARM_BITS = (1, 0)
_OBSTACLE_BITS = (0, 1)
_OBSTACLE_COLOR = (0.8, 0.3, 0.3, 0.5)
_JOINT = mujoco.mjtTrn.mjTRN_JOINT


@dataclass(frozen=True)
class Payload:
    """A mass held at a frame: a ball of ``PAYLOAD_RADIUS`` centred on the frame's origin."""

    frame: str
    """The frame of the robot that holds it."""
    mass: float
    """Its mass in kg: a 20 N load is ``20 / 9.81`` kg."""


@dataclass(frozen=True)
class Contact:
    """A contact between a link of the arm and an obstacle, as MuJoCo found it."""

    time: float
    """When, in s."""
    link: str
    """The arm's link."""
    obstacle: str
    """The obstacle's name."""
    depth: float
    """How far the two overlap, in m (> 0)."""


class MujocoArm:
    """A redik robot in MuJoCo, built from the same URDF, with its actuators and the obstacles.

    Args:
        robot: the robot; it must come from a URDF (file, text or
            example-robot-data) and have a fixed base.
        obstacles: the world's obstacles, added to the scene as MuJoCo geoms
            at their poses of now: an ``redik.Obstacle``, a list of
            them, or a ``redik.Collisions``, whose obstacles are taken.
            Spheres, boxes and capsules are MuJoCo shapes; a mesh becomes
            MuJoCo's convex hull of it, as ``Collisions(convex=True)`` takes it.
        control: ``"position"`` (servos in MuJoCo) or ``"torque"`` (PD plus
            gravity compensation from Pinocchio), see the module documentation.
        kp: the stiffness of each joint's servo, one for all or (nv,), in
            N m/rad (N/m for a prismatic joint), > 0.
        kd: its damping, one for all or (nv,), in N m s/rad, > 0.
        payload: a mass at a frame (``Payload``), simulated by MuJoCo and
            included in the torque control's gravity compensation.

    Attributes:
        robot: the redik robot.
        model, data: MuJoCo's ``MjModel`` and ``MjData``.
        mujoco_names: the MuJoCo joint of each of the robot's joints, by the
            robot's joint name (the URDF's names, but for a joint that
            Pinocchio renamed because a link has its name).
        redik_names: the robot's joint of each MuJoCo joint: the inverse map.
        locked: the URDF joints that the robot locks, fixed in MuJoCo.
        skipped: the robot's collision geometries that MuJoCo has no shape
            for, each with the reason (none on the Panda).
        obstacle_names: the obstacles' names, one per MuJoCo obstacle geom.

    Raises:
        InvalidInput: bad arguments, a robot without a URDF or on a
            free-flyer, an obstacle MuJoCo has no shape for.
        FrameNotFound: the payload's frame is not the robot's.
        URDFError: the URDF is not the robot's, has a joint type redik.sim
            cannot drive, or MuJoCo cannot compile it (MuJoCo's reason
            included, such as a moving link without mass).
    """

    def __init__(
        self,
        robot: Robot,
        obstacles: Obstacle | Sequence[Obstacle] | Collisions = (),
        *,
        control: Control = "position",
        kp: float | ArrayLike = 2000.0,
        kd: float | ArrayLike = 100.0,
        payload: Payload | None = None,
    ) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInput(f"robot must be a redik.Robot (from redik.load), got {type(robot).__name__}")
        if control not in CONTROLS:
            raise InvalidInput(f"control must be one of {CONTROLS}, got {control!r}")
        if payload is not None and not isinstance(payload, Payload):
            raise InvalidInput(f"payload must be a redik.sim.Payload(frame, mass), got {payload!r}")
        self.robot = robot
        self.control: Control = control
        self.kp = _checks.weights(kp, robot.nv, "kp")
        self.kd = _checks.weights(kd, robot.nv, "kd")
        self.payload = payload
        obstacle_list = _obstacles(obstacles)
        prepared = prepare(robot)
        self.locked = prepared.locked
        self.mujoco_names = {joint.redik: joint.urdf for joint in prepared.joints}
        self.redik_names = {joint.urdf: joint.redik for joint in prepared.joints}
        where = robot.urdf_path or "<URDF text>"
        try:
            spec = mujoco.MjSpec.from_string(prepared.text)
        except ValueError as exc:  # MuJoCo's parser reports every error as a ValueError.
            raise URDFError(where, f"MuJoCo cannot read it: {exc}") from exc
        spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
        _place_root(robot, spec)
        self.skipped = _add_robot_geometry(robot, spec)
        self.obstacle_names = _add_obstacles(spec, obstacle_list)
        actuated = self._actuated_joints()
        if payload is not None:
            _add_payload(robot, spec, payload)
        _add_actuators(spec, actuated, control, self.kp, self.kd)
        try:
            self.model = spec.compile()
        except ValueError as exc:
            raise URDFError(where, f"MuJoCo cannot compile it: {exc}") from exc
        self.data = mujoco.MjData(self.model)
        self._index(actuated)
        self._gravity_model = _with_payload(robot, payload)
        self._gravity_data = self._gravity_model.createData()
        self.reset(np.clip(robot.neutral(), robot.lower, robot.upper))

    def _actuated_joints(self) -> list[str]:
        """The MuJoCo joints that the robot's tangent coordinates drive, in the robot's order (nv,)."""
        model = self.robot.model
        joints = []
        for joint in model.joints[1:]:
            if joint.nv == 0:  # a mimic joint: MuJoCo's joint equality moves it
                continue
            joints.append(self.mujoco_names[model.names[joint.id]])
        return joints

    def _index(self, actuated: list[str]) -> None:
        """Where each of the robot's coordinates is in MuJoCo's qpos and qvel."""
        model, robot = self.model, self.robot
        addresses = [model.joint(name) for name in actuated]
        self._qpos = np.array([int(joint.qposadr[0]) for joint in addresses], dtype=np.int64)
        self._dof = np.array([int(joint.dofadr[0]) for joint in addresses], dtype=np.int64)
        # Continuous joints: (cos, sin) in redik, an angle in MuJoCo.
        kinds = [(joint.idx_q, joint.nq) for joint in robot.model.joints[1:] if joint.nv > 0]
        self._angle = np.array([nq == 2 for _, nq in kinds], dtype=np.bool_)
        self._q_start = np.array([start for start, _ in kinds], dtype=np.int64)
        self._mimics = [
            (int(model.jnt_qposadr[model.eq_obj1id[e]]), int(model.jnt_qposadr[model.eq_obj2id[e]]), e)
            for e in range(model.neq)
            if model.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT
        ]
        self._arm_geoms = np.array(
            [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0 and model.geom_contype[g]],
            dtype=np.int64,
        )
        self._moving_geoms = self._arm_geoms[model.body_weldid[model.geom_bodyid[self._arm_geoms]] != 0]
        self._obstacle_geoms = np.array(
            [model.geom(f"obstacle:{name}").id for name in self.obstacle_names], dtype=np.int64
        )
        self._obstacle_of = dict(zip(self._obstacle_geoms.tolist(), self.obstacle_names, strict=True))

    @property
    def q(self) -> np.ndarray:
        """The configuration now, in the robot's coordinates (nq,)."""
        return self.configuration(self.data.qpos)

    @property
    def velocity(self) -> np.ndarray:
        """The joint velocities now, in the robot's tangent coordinates (nv,)."""
        return np.array(self.data.qvel[self._dof])

    @property
    def torque(self) -> np.ndarray:
        """The torques the actuators apply to the joints now (nv,), in N m (N for a prismatic joint)."""
        return np.array(self.data.qfrc_actuator[self._dof])

    def configuration(self, qpos: ArrayLike) -> np.ndarray:
        """The robot's configuration (nq,) of MuJoCo's ``qpos``."""
        angles = np.asarray(qpos, dtype=float)[self._qpos]
        q = np.empty(self.robot.nq)
        plain = ~self._angle
        q[self._q_start[plain]] = angles[plain]
        q[self._q_start[self._angle]] = np.cos(angles[self._angle])
        q[self._q_start[self._angle] + 1] = np.sin(angles[self._angle])
        return q

    def qpos(self, q: ArrayLike) -> np.ndarray:
        """MuJoCo's ``qpos`` of the robot's configuration q (nq,), the mimic joints where they follow."""
        q = self.robot.configuration(q)
        qpos = np.array(self.model.qpos0)
        plain = ~self._angle
        qpos[self._qpos[plain]] = q[self._q_start[plain]]
        start = self._q_start[self._angle]
        qpos[self._qpos[self._angle]] = np.arctan2(q[start + 1], q[start])
        for mimic, directing, equality in self._mimics:
            offset, multiplier = self.model.eq_data[equality, :2]
            qpos[mimic] = offset + multiplier * qpos[directing]
        return qpos

    def reset(self, q: ArrayLike, velocity: ArrayLike | None = None) -> None:
        """Put the arm at q (nq,) with joint velocities ``velocity`` (nv,; default at rest), holding q."""
        qpos = self.qpos(q)
        qvel = np.zeros(self.model.nv)
        if velocity is not None:
            qvel[self._dof] = _checks.vector(velocity, self.robot.nv, "velocity")
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:] = qpos
        self.data.qvel[:] = qvel
        mujoco.mj_forward(self.model, self.data)
        self.command(self.q, np.zeros(self.robot.nv))

    def command(self, q: ArrayLike, velocity: ArrayLike) -> None:
        """Make the servos track the configuration q (nq,) and joint velocities ``velocity`` (nv,)."""
        target = self.robot.configuration(q, "commanded q")
        velocity = _checks.vector(velocity, self.robot.nv, "commanded velocity")
        nv = self.robot.nv
        # A continuous joint's target angle is the one nearest to where it is.
        error = pin.difference(self.robot.model, self.q, target)
        self.data.ctrl[:nv] = self.data.qpos[self._qpos] + error
        self.data.ctrl[nv : 2 * nv] = velocity

    def step(self) -> None:
        """One physics step of ``model.opt.timestep``; under torque control, g(q) from Pinocchio first."""
        if self.control == "torque":
            nv = self.robot.nv
            self.data.ctrl[2 * nv :] = pin.computeGeneralizedGravity(
                self._gravity_model, self._gravity_data, self.q
            )
        mujoco.mj_step(self.model, self.data)

    def contacts(self) -> list[Contact]:
        """The contacts between the arm and the obstacles now, deeper than 0."""
        model, data, obstacles = self.model, self.data, self._obstacle_of
        found = []
        for contact in data.contact[: data.ncon]:
            pair = (int(contact.geom[0]), int(contact.geom[1]))
            if contact.dist >= 0.0 or not any(g in obstacles for g in pair):
                continue
            obstacle, link = pair if pair[0] in obstacles else pair[::-1]
            body = model.body(int(model.geom_bodyid[link])).name
            found.append(Contact(float(data.time), body, obstacles[obstacle], -float(contact.dist)))
        return found

    def clearance(self, limit: float = 1.0) -> float:
        """The smallest distance now between a moving link and an obstacle, in m, as MuJoCo measures it.

        Negative when they overlap; ``limit`` when none is closer than
        ``limit``, or there is no obstacle.
        """
        smallest = limit = _checks.number(limit, "limit", positive=True)
        for obstacle in self._obstacle_geoms.tolist():
            for geom in self._moving_geoms.tolist():
                distance = mujoco.mj_geomDistance(self.model, self.data, geom, obstacle, limit, None)
                smallest = min(smallest, distance)
        return smallest

    def __repr__(self) -> str:
        return (
            f"MujocoArm({self.robot.name!r}, control={self.control!r}, nq={self.robot.nq}, "
            f"geoms={len(self._arm_geoms)}, obstacles={len(self.obstacle_names)})"
        )


def _obstacles(obstacles: object) -> list[Obstacle]:
    if isinstance(obstacles, Collisions):
        return list(obstacles.pairs.obstacles)
    if isinstance(obstacles, Obstacle):
        return [obstacles]
    if isinstance(obstacles, (str, bytes)) or not isinstance(obstacles, Sequence):
        raise InvalidInput(
            f"obstacles must be a redik.Obstacle, a list of them or a redik.Collisions, got {obstacles!r}"
        )
    for position, obstacle in enumerate(obstacles):
        if not isinstance(obstacle, Obstacle):
            raise InvalidInput(f"obstacles[{position}] must be a redik.Obstacle, got {obstacle!r}")
    return list(obstacles)


def _add_obstacles(spec: mujoco.MjSpec, obstacles: list[Obstacle]) -> tuple[str, ...]:
    """Add each obstacle to the world as a geom named ``obstacle:<name>``; return the names."""
    names = tuple(labels(obstacles))
    for name, obstacle in zip(names, obstacles, strict=True):
        pose = obstacle.pose
        geom = spec.worldbody.add_geom(
            name=f"obstacle:{name}", pos=pose.translation, quat=_quaternion(pose.rotation)
        )
        geom.contype, geom.conaffinity = _OBSTACLE_BITS
        geom.rgba = _OBSTACLE_COLOR
        reason = _shape(spec, geom, obstacle.geometry)
        if reason is not None:
            raise InvalidInput(f"obstacle {name!r} is {reason}")
    return names


def _quaternion(rotation: np.ndarray) -> list[float]:
    """MuJoCo's (w, x, y, z) of a rotation matrix."""
    quaternion = pin.Quaternion(rotation)
    return [quaternion.w, quaternion.x, quaternion.y, quaternion.z]


def _place_root(robot: Robot, spec: mujoco.MjSpec) -> None:
    """Put the URDF's root link where the robot holds it: a locked free-flyer may have moved it."""
    model = robot.model
    for body in spec.worldbody.bodies:
        if model.existFrame(body.name, pin.FrameType.BODY):
            placement = model.frames[model.getFrameId(body.name, pin.FrameType.BODY)].placement
            body.pos = placement.translation
            body.quat = _quaternion(placement.rotation)


def _add_robot_geometry(robot: Robot, spec: mujoco.MjSpec) -> tuple[str, ...]:
    """Give each link the robot's collision geometry; return what MuJoCo has no shape for."""
    if robot.collision_model is None:
        return ("all: the robot has no collision geometry (its meshes could not be loaded)",)
    skipped = []
    model = robot.model
    for item in robot.collision_model.geometryObjects:
        frame = model.frames[item.parentFrame]
        link, placement = _link_body(robot, spec, int(item.parentFrame))
        placement = placement * frame.placement.inverse() * item.placement
        geom = link.add_geom(name=item.name, pos=placement.translation, quat=_quaternion(placement.rotation))
        geom.contype, geom.conaffinity = _ARM_BITS
        reason = _shape(spec, geom, item.geometry)
        if reason is not None:
            spec.delete(geom)
            skipped.append(f"{item.name} (link {frame.name}): {reason}")
    return tuple(skipped)


def _shape(spec: mujoco.MjSpec, geom: mujoco.MjsGeom, geometry: coal.CollisionGeometry) -> str | None:
    """Give ``geom`` the shape of a coal geometry; say why not when MuJoCo has none like it.

    A mesh becomes a MuJoCo mesh of its vertices, whose convex hull MuJoCo collides.
    """
    if isinstance(geometry, coal.Sphere):
        geom.type, geom.size = mujoco.mjtGeom.mjGEOM_SPHERE, [geometry.radius, 0.0, 0.0]
    elif isinstance(geometry, coal.Capsule):
        geom.type, geom.size = mujoco.mjtGeom.mjGEOM_CAPSULE, [geometry.radius, geometry.halfLength, 0.0]
    elif isinstance(geometry, coal.Cylinder):
        geom.type, geom.size = mujoco.mjtGeom.mjGEOM_CYLINDER, [geometry.radius, geometry.halfLength, 0.0]
    elif isinstance(geometry, coal.Box):
        geom.type, geom.size = mujoco.mjtGeom.mjGEOM_BOX, np.asarray(geometry.halfSide)
    elif isinstance(geometry, coal.Ellipsoid):
        geom.type, geom.size = mujoco.mjtGeom.mjGEOM_ELLIPSOID, np.asarray(geometry.radii)
    elif isinstance(geometry, (coal.BVHModelBase, coal.ConvexBase)):
        points = geometry.vertices() if isinstance(geometry, coal.BVHModelBase) else geometry.points()
        vertices = np.asarray(points, dtype=float)
        if len(vertices) < 4:
            return f"a mesh of {len(vertices)} vertices, which has no volume"
        mesh = spec.add_mesh(name=f"mesh:{geom.name}", uservert=vertices.ravel().tolist())
        geom.type, geom.meshname = mujoco.mjtGeom.mjGEOM_MESH, mesh.name
    else:
        return f"a coal {type(geometry).__name__}, which MuJoCo has no shape for"
    return None


def _link_body(robot: Robot, spec: mujoco.MjSpec, frame: str | int) -> tuple[mujoco.MjsBody, pin.SE3]:
    """The MuJoCo body that moves with a frame of the robot, and the frame's placement in it.

    The frame's own link when it is one, else the first link of its joint.
    """
    model = robot.model
    index = robot.frame_id(frame)
    joint = model.frames[index].parentJoint
    own = model.frames[index]
    candidates = [own] if own.type == pin.FrameType.BODY else []
    candidates += [f for f in model.frames if f.type == pin.FrameType.BODY and f.parentJoint == joint]
    for candidate in candidates:
        body = spec.body(candidate.name)
        if body is not None:
            return body, candidate.placement.inverse() * own.placement
    raise InvalidInput(f"no link of {robot!r} moves with frame {model.frames[index].name!r}")


def _add_payload(robot: Robot, spec: mujoco.MjSpec, payload: Payload) -> None:
    mass = _checks.number(payload.mass, "payload mass", positive=True)
    body, placement = _link_body(robot, spec, payload.frame)
    ball = 0.4 * mass * PAYLOAD_RADIUS**2
    body.add_body(
        name="payload",
        pos=placement.translation,
        quat=_quaternion(placement.rotation),
        mass=mass,
        inertia=[ball, ball, ball],
        explicitinertial=True,
    )


def _with_payload(robot: Robot, payload: Payload | None) -> pin.Model:
    """The robot's Pinocchio model with the payload's inertia added to the joint that holds it."""
    model = robot.model.copy()
    if payload is not None:
        frame = model.frames[robot.frame_id(payload.frame)]
        ball = pin.Inertia.FromSphere(payload.mass, PAYLOAD_RADIUS)
        model.inertias[frame.parentJoint] = model.inertias[frame.parentJoint] + frame.placement.act(ball)
    return model


def _add_actuators(
    spec: mujoco.MjSpec, joints: list[str], control: Control, kp: np.ndarray, kd: np.ndarray
) -> None:
    """Per joint, a position and a velocity actuator (the servo), then under torque control a motor.

    Their controls are, in this order, the joints' target positions, their
    target velocities and (torque control) the gravity torques.
    """
    for joint, stiffness in zip(joints, kp.tolist(), strict=True):
        spec.add_actuator(name=f"position:{joint}", target=joint, trntype=_JOINT).set_to_position(
            kp=stiffness, kv=0.0
        )
    for joint, damping in zip(joints, kd.tolist(), strict=True):
        spec.add_actuator(name=f"velocity:{joint}", target=joint, trntype=_JOINT).set_to_velocity(kv=damping)
    if control == "torque":
        for joint in joints:
            spec.add_actuator(name=f"gravity:{joint}", target=joint, trntype=_JOINT)
