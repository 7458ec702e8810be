"""The Panda's hand on a line past a sphere on its elbow's path: notebook 03 and ``redik view --obstacles``.

The hand of the capsule Panda (example-robot-data's ``panda_collision``)
follows a 30 cm line, one [`Stack.step`][redik.solvers.stack.Stack.step] per target
point, while the redundancy serves the static torques of a 20 N load in the
hand ([`StaticTorqueTask`][redik.StaticTorqueTask]). The sphere is set where the elbow
goes without an obstacle, half-way along. With [`Collisions`][redik.Collisions]
every pair (the SRDF self-pairs and the sphere) keeps a 2 cm margin; coal
measures every pair after every step, whatever the run constrains, so that
all runs are judged alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

import redik
from redik.viewer.camera import frame_positions
from redik.viewer.scenes import Scene, Shown

TIP = "panda_hand_tcp"
ELBOW = "panda_link4"
Q0 = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8])
"""The start: the elbow up, the hand in front of the base."""
LINE = np.array([0.0, -0.30, 0.0])
"""The hand's path, from where it starts (m, world axes)."""
MARGIN, INFLUENCE = 0.02, 0.10
RADIUS = 0.05
"""The sphere's radius, m."""
LIFT = np.array([0.0, 0.0, 0.06])
"""How far above the unobstructed elbow's half-way point the sphere's centre is, m."""
LOAD = (0.0, 0.0, -20.0)
"""The load in the hand, N, world axes."""
TORQUE_GAIN = 0.05
"""ks of the load's torques."""
STEPS = 120
VIEW_DIRECTION = (-0.6, -0.1, 1.0)
"""Camera direction: from above and behind the arm, where the gap between the elbow and the sphere shows."""
FPS = 30.0


@dataclass(frozen=True)
class Run:
    """One run along the line; each series has one entry per step (STEPS + 1)."""

    q: np.ndarray
    """(STEPS + 1, nq) the configurations reached."""
    distance: np.ndarray
    """The smallest distance of any pair, m (negative: two bodies overlap)."""
    elbow: np.ndarray
    """The smallest distance of the arm to the sphere, m."""
    torque: np.ndarray
    """The norm of the load's static torques, N m."""
    error: np.ndarray
    """The hand's distance from its target, m."""
    active: np.ndarray
    """The rows held at their bound (pairs at their velocity damper's bound)."""
    saturated: np.ndarray
    """The joints saturated at the limits."""


def load() -> redik.Robot:
    """The capsule Panda, its chain ending at the hand's centre point."""
    return redik.load("panda_collision", tip=TIP)


def targets(robot: redik.Robot, steps: int = STEPS) -> np.ndarray:
    """(steps + 1, 3) the hand's target at each step: along the line in 80 % of them, then held at its end."""
    start = robot.frame_placement(Q0, TIP).translation
    return np.array([start + min(1.0, k / (0.8 * steps)) * LINE for k in range(steps + 1)])


def load_torques(robot: redik.Robot) -> redik.StaticTorqueTask:
    """The secondary: the static torques of [`LOAD`][redik.experiments.obstacles.LOAD] in the hand."""
    return redik.StaticTorqueTask(robot, TIP, force=list(LOAD))


def sphere_on_the_elbow_path(robot: redik.Robot, steps: int = STEPS) -> redik.Obstacle:
    """The sphere, set [`LIFT`][] above where the elbow passes half-way along without an obstacle."""
    primary = redik.PositionTask(robot, TIP, robot.frame_placement(Q0, TIP).translation)
    stack = redik.Stack([primary, load_torques(robot)], ks=TORQUE_GAIN, limits=True)
    q, path = Q0.copy(), []
    for target in targets(robot, steps):
        primary.target = target
        q = pin.integrate(robot.model, q, stack.step(q).dq)
        path.append(robot.frame_placement(q, ELBOW).translation)
    return redik.Obstacle.sphere(path[len(path) // 2] + LIFT, RADIUS, name="sphere")


def pass_the_sphere(
    robot: redik.Robot, sphere: redik.Obstacle, method: redik.Method, avoid: bool, steps: int = STEPS
) -> Run:
    """The hand along the line by ``method``, the pairs kept at the margin if ``avoid``."""
    watch = redik.Collisions(robot, sphere, MARGIN, INFLUENCE, allow_start_in_collision=True)
    on_sphere = [i for i, name in enumerate(watch.pairs.names) if name[1] == sphere.name]
    primary = redik.PositionTask(robot, TIP, robot.frame_placement(Q0, TIP).translation)
    limits: list[redik.Limit] = [redik.PositionLimit(robot)]
    if avoid:
        limits.append(redik.Collisions(robot, sphere, MARGIN, INFLUENCE))
    load = load_torques(robot)
    stack = redik.Stack([primary, load], method=method, ks=TORQUE_GAIN, limits=limits)
    q = Q0.copy()
    rows: list[tuple[float, float, float, float, int, int]] = []
    configurations = []
    for target in targets(robot, steps):
        primary.target = target
        step = stack.step(q)
        q = stack.integrate(q, step.dq)
        configurations.append(q.copy())
        distances = watch.pairs.signed_distances(robot.kinematics(q))
        rows.append(
            (
                distances.min(),
                distances[on_sphere].min(),
                float(np.linalg.norm(load.residual(q))),
                float(np.linalg.norm(primary.residual(q))),
                len(step.active),
                int(step.saturated.sum()),
            )
        )
    distance, elbow, torque, error, active, saturated = (
        np.array(column) for column in zip(*rows, strict=True)
    )
    return Run(np.array(configurations), distance, elbow, torque, error, active, saturated)


@dataclass(frozen=True)
class Passing:
    """The sphere on the elbow's path, and one method's runs past it with and without avoidance."""

    sphere: redik.Obstacle
    avoided: Run
    entered: Run


def passing_runs(robot: redik.Robot, method: redik.Method = "best", steps: int = STEPS) -> Passing:
    """The sphere on the elbow's path and the runs of ``method`` past it, with and without Collisions."""
    sphere = sphere_on_the_elbow_path(robot, steps)
    return Passing(
        sphere,
        pass_the_sphere(robot, sphere, method, avoid=True, steps=steps),
        pass_the_sphere(robot, sphere, method, avoid=False, steps=steps),
    )


def obstacles_view(viewer: redik.Viewer, passing: Passing | None = None, steps: int = STEPS) -> Scene:
    """A run with Collisions replayed, with the sphere and the clearance segments.

    The segments join the witness points of the pairs within the influence
    distance at every frame, red at the margin, green at the influence
    distance. The still (`Scene.still`) is the step at which the arm
    comes closest to the sphere; a ghost shows the run without avoidance at
    the same step, in the sphere. ``passing`` holds the sphere and the two
    runs (default: [`passing_runs`][] of the best projection, ``steps`` long).

    Raises:
        InvalidInput: the viewer's robot is not the capsule Panda with the hand's frame as its tip.
    """
    robot = viewer.robot
    if robot.nq != 7 or not {TIP, ELBOW} <= set(robot.frame_names) or robot.collision_model is None:
        raise redik.InvalidInput(
            "--obstacles needs the capsule Panda (redik view panda_collision --tip panda_hand_tcp "
            f"--obstacles), got {robot!r}"
        )
    passing = passing or passing_runs(robot, "best", steps)
    sphere, avoided, entered = passing.sphere, passing.avoided, passing.entered
    steps = len(avoided.q) - 1
    closest = int(np.argmin(avoided.elbow))
    limit = redik.Collisions(robot, sphere, MARGIN, INFLUENCE, allow_start_in_collision=True)
    viewer.clear()
    viewer.obstacles(sphere)
    viewer.ghosts([entered.q[closest]], opacity=0.3, colors=["#8c8c99"])
    viewer.clearance(limit, avoided.q[0])
    viewer.play(avoided.q, fps=FPS)
    corners = sphere.pose.translation + RADIUS * np.vstack([np.eye(3), -np.eye(3)])
    points = [frame_positions(robot, q) for q in (avoided.q[closest], entered.q[closest])]
    viewer.fit(np.vstack([*points, corners]), direction=VIEW_DIRECTION, margin=1.2, pad=0.08)
    depth = -1000.0 * entered.elbow[closest]
    caption = (
        f"The capsule Panda's hand on a 30 cm line past a {100 * RADIUS:g} cm sphere set on its elbow's "
        f"path, step {closest} of {steps}: best projection with Collisions ({1000 * MARGIN:g} mm margin), "
        f"the closest pair {1000 * avoided.elbow[closest]:.1f} mm apart. Segments: the pairs within "
        f"{100 * INFLUENCE:g} cm, between coal's closest points, red at the margin, green at the influence.\n"
        f"Grey ghost: the same step without avoidance, the arm {depth:.0f} mm into the sphere."
    )
    shown = [
        Shown("start", Q0, "notebook 03's start", float(avoided.torque[0])),
        Shown(
            "closest",
            avoided.q[closest],
            f"best + Collisions, step {closest}",
            float(avoided.torque[closest]),
        ),
        Shown(
            "ghost", entered.q[closest], f"best, no avoidance, step {closest}", float(entered.torque[closest])
        ),
    ]
    return Scene("redik: the Panda past a sphere", caption, shown, still=closest / FPS)
