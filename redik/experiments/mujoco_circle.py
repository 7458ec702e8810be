"""The Panda's hand on a circle in MuJoCo, with a load and a sphere: notebook 06 and ``redik view --mujoco``.

The hand of example-robot-data's Panda (STL collision meshes) follows a
10 cm circle, one turn in 5 s with its orientation held (a
``redik.PoseTask`` on ``redik.trajectory.Circle``), while the
one joint motion left over lowers the static torques of a 20 N load in the
hand (``redik.StaticTorqueTask``). MuJoCo simulates the arm with that
load as a payload, and redik's ``redik.Controller`` drives its
position servos in closed loop (``redik.sim.run``). A 5 cm sphere stands
beside the elbow's path; with ``redik.Collisions`` in the stack the arm
keeps 2 cm from it.

It needs the ``[mujoco]`` extra; ``redik.experiments`` does not import it.
"""

from __future__ import annotations

import numpy as np

import redik
from redik.sim import Control, MujocoArm, Payload, Record, run
from redik.trajectory import Circle
from redik.viewer.camera import frame_positions
from redik.viewer.scenes import Scene, Shown

TIP = "panda_hand_tcp"
ELBOW = "panda_link4"
Q0 = np.array([0.0, 0.6, 0.0, -1.6, 0.0, 2.2, 0.8])
"""The start: the hand in front of the base, 18 cm above it, the elbow up."""
RADIUS, PERIOD = 0.1, 5.0
"""The circle's radius (m) and the time of one turn (s); its centre is 10 cm behind the start."""
LOAD = (0.0, 0.0, -20.0)
"""The load in the hand, N, world axes: a payload of 20 / 9.81 kg in MuJoCo."""
SPHERE_CENTER = (0.136, 0.173, 0.618)
"""Beside the elbow's path: where the elbow goes 1.5 s in without a secondary task, moved along the
self-motion of the elbow until that path enters the sphere by 1 cm."""
SPHERE_RADIUS = 0.05
MARGIN, INFLUENCE = 0.02, 0.10
"""The clearance Collisions keeps (m) and the distance from which it acts."""
KP, KS = 0.3, 0.001
"""The kinematic gains: a third of the pose error corrected per period, and the secondary's gain.
Higher ones drive the servos to their effort limits (see the module documentation of redik.sim.loop)."""
DT, PHYSICS_DT = 1e-3, 5e-4
"""The control period and MuJoCo's time step, s."""
SERVO_KP, SERVO_KD = 2000.0, 100.0
"""The position servos' stiffness (N m/rad) and damping (N m s/rad), every joint alike."""
METHODS: tuple[redik.Method | None, ...] = ("best", "gradient", None)
"""The secondaries compared: best projection, gradient projection, and none."""
FPS = 30.0
VIEW_DIRECTION = (0.0, 1.0, 0.35)
"""Camera direction: from the sphere's side, a little above, where the gap to the elbow shows."""


def load() -> redik.Robot:
    """The Panda with its STL collision meshes, its chain ending at the hand's centre point."""
    return redik.load("panda", tip=TIP)


def sphere() -> redik.Obstacle:
    """The sphere beside the elbow's path."""
    return redik.Obstacle.sphere(SPHERE_CENTER, SPHERE_RADIUS, name="sphere")


def circle(robot: redik.Robot, duration: float) -> Circle:
    """The hand's circle from where it starts, its orientation held, for ``duration`` s."""
    start = robot.frame_placement(Q0, TIP)
    centre = start.translation - np.array([RADIUS, 0.0, 0.0])
    return Circle(centre, RADIUS, PERIOD, duration=duration, orientation=start.rotation)


def stack(
    robot: redik.Robot, method: redik.Method | None, obstacle: redik.Obstacle | None, kp: float = KP
) -> redik.Stack:
    """The hand's pose, then the load's torques by ``method`` (none if ``None``), within the limits.

    The position limits and the URDF's joint speeds bound every step; with
    an ``obstacle``, Collisions keeps the arm ``MARGIN`` from it. The
    measured configurations may dip below the margin between two updates,
    which Collisions then pushes back out (``allow_start_in_collision``).
    """
    start = robot.frame_placement(Q0, TIP)
    limits: list[redik.Limit] = [redik.PositionLimit(robot), redik.VelocityLimit(robot, DT)]
    if obstacle is not None:
        limits.append(redik.Collisions(robot, obstacle, MARGIN, INFLUENCE, allow_start_in_collision=True))
    hand = redik.PoseTask(robot, TIP, start)
    if method is None:
        return redik.Stack([hand], kp=kp, limits=limits)
    load_torques = redik.StaticTorqueTask(robot, TIP, list(LOAD))
    return redik.Stack([hand, load_torques], method=method, kp=kp, ks=KS, limits=limits)


def arm(
    robot: redik.Robot, obstacle: redik.Obstacle | None = None, control: Control = "position"
) -> MujocoArm:
    """The Panda in MuJoCo: its servos (``control``), the load as a payload, the obstacle in the scene."""
    obstacles = [] if obstacle is None else [obstacle]
    payload = Payload(TIP, -LOAD[2] / 9.81)
    return MujocoArm(robot, obstacles, control=control, kp=SERVO_KP, kd=SERVO_KD, payload=payload)


def closed_loop(
    robot: redik.Robot,
    method: redik.Method | None,
    duration: float,
    obstacle: redik.Obstacle | None = None,
    *,
    avoid: bool = True,
    control: Control = "position",
    kp: float = KP,
) -> Record:
    """One run from rest at ``Q0``: ``method``'s stack (with Collisions if ``avoid``) on the servos.

    The obstacle is in MuJoCo's scene whether the stack avoids it or not.
    """
    resolved = stack(robot, method, obstacle if avoid else None, kp)
    controller = redik.Controller(resolved, DT, circle(robot, duration))
    return run(controller, arm(robot, obstacle, control), duration, Q0, physics_dt=PHYSICS_DT)


def mujoco_view(viewer: redik.Viewer, duration: float = 3.0, record: Record | None = None) -> Scene:
    """A closed-loop run replayed from the configurations MuJoCo measured, with the sphere.

    ``record`` is a run of ``closed_loop`` (default: best projection with
    Collisions, ``duration`` s long). The segments join coal's closest points
    of the pairs within the influence distance, red at the margin and green
    at the influence distance. The still is where the arm comes closest to
    the sphere.

    Raises:
        InvalidInput: the viewer's robot is not the Panda with the hand's frame as its tip.
    """
    robot = viewer.robot
    if robot.nq != 7 or not {TIP, ELBOW} <= set(robot.frame_names):
        raise redik.InvalidInput(
            f"--mujoco needs the Panda (redik view panda --tip panda_hand_tcp --mujoco), got {robot!r}"
        )
    obstacle = sphere()
    record = record or closed_loop(robot, "best", duration, obstacle)
    every = max(1, round(1.0 / (FPS * record.control_dt)))
    frames = record.q[::every]
    closest = int(np.argmin(record.clearance))
    viewer.clear()
    viewer.obstacles(obstacle)
    viewer.ghosts([Q0], opacity=0.25, colors=["#8c8c99"])
    viewer.clearance(redik.Collisions(robot, obstacle, MARGIN, INFLUENCE, allow_start_in_collision=True), Q0)
    viewer.play(frames, fps=FPS)
    corners = np.asarray(SPHERE_CENTER) + SPHERE_RADIUS * np.vstack([np.eye(3), -np.eye(3)])
    points = [frame_positions(robot, q) for q in (Q0, record.q[closest])]
    viewer.fit(np.vstack([*points, corners]), direction=VIEW_DIRECTION, margin=1.15)
    duration = len(record.time) * record.control_dt
    caption = (
        f"The Panda in MuJoCo, its hand on a {100 * RADIUS:g} cm circle with a {-LOAD[2]:g} N load, "
        f"{duration:g} s at {1 / record.control_dt:g} Hz: redik's controller drives the position servos "
        f"in closed loop, replayed from the configurations MuJoCo measured. RMS pose error "
        f"{record.rms_error():.1e} (m, rad), mean actuator torque {record.mean_torque:.1f} N m, closest "
        f"approach to the {100 * SPHERE_RADIUS:g} cm sphere {1000 * record.clearance[closest]:.1f} mm "
        f"({len(record.contacts)} contacts).\nGrey ghost: the start. Segments: the pairs within "
        f"{100 * INFLUENCE:g} cm of the sphere, red at the {1000 * MARGIN:g} mm margin, green at the "
        "influence distance."
    )
    torque = redik.StaticTorqueTask(robot, TIP, list(LOAD))
    shown = [
        Shown(label, q, source, float(np.linalg.norm(torque.residual(q))))
        for label, q, source in (
            ("start", Q0, "at rest"),
            ("closest", record.q[closest], f"closest to the sphere, t = {closest * record.control_dt:.3f} s"),
            ("end", record.q[-1], f"t = {duration:g} s"),
        )
    ]
    return Scene("redik: the Panda in MuJoCo", caption, shown, still=(closest // every) / FPS)
