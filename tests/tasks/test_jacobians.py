"""Every task's analytic Jacobian against central finite differences of its residual.

The torque tasks are the delicate ones: their Jacobians come from Pinocchio's
kinematic Hessian and gravity derivatives, each with its own conventions, and
the force of StaticTorqueTask is fixed in the world frame.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import PAPER_FORCE, PAPER_TARGET, WHOLE_BODY_FRAMES, finite_difference

# The README's claim: every task Jacobian matches central differences (h = 1e-6) to 1e-8,
# relative to the largest entry of the Jacobian (the worst measured is 9e-9, ManipulabilityTask).
TOLERANCE = 1e-8


def _tasks(robot: redik.Robot, rng: np.random.Generator, extra: np.random.Generator) -> list[Entry]:
    """The tasks to check, each alone (checked at a random q) or with the q to check it at.

    The whole-body tasks draw from ``extra``, so that the draws of the others stay those
    their tolerance was measured with; they come with a q near the one their target
    was built at, away from a rotation error of pi.
    """
    tip = robot.tip or "ee"
    if robot.name == "planar_4r":
        return [
            redik.PositionTask(robot, "ee", PAPER_TARGET, axes="xy"),
            redik.StaticTorqueTask(robot, "ee", PAPER_FORCE),
            redik.StaticTorqueTask(robot, "link3", [0.3, -1.0, 0.2, 0.1, 0.5, -0.4]),
            redik.PostureTask(robot, robot.random_configuration(rng)),
            redik.PoseTask(robot, "ee", robot.frame_placement(robot.random_configuration(rng), "ee")),
            redik.JointCentringTask(robot),
            (redik.ComTask(robot, [0.5, 0.2, 0.0]), robot.random_configuration(extra)),
            _relative(robot, extra, "link2", "ee"),
        ]
    if robot.name in WHOLE_BODY_FRAMES:
        return _whole_body_tasks(robot, extra)
    near = robot.random_configuration(rng)
    # A target near the arm keeps the rotation error away from pi, where log6 is not smooth.
    target = robot.frame_placement(near, tip) * pin.exp6(pin.Motion(0.2 * rng.standard_normal(6)))
    elbow = robot.model.names[robot.model.njoints // 2]
    return [
        redik.PoseTask(robot, tip, target),
        redik.PositionTask(robot, tip, rng.standard_normal(3)),
        redik.PositionTask(robot, elbow, rng.standard_normal(2), axes="zx", weight=[2.0, 0.5]),
        redik.StaticTorqueTask(robot, tip, rng.standard_normal(3)),
        redik.StaticTorqueTask(robot, tip, rng.standard_normal(6)),
        redik.StaticTorqueTask(robot, elbow, rng.standard_normal(6)),
        redik.GravityTorqueTask(robot),
        redik.PostureTask(robot, robot.random_configuration(rng)),
        redik.JointCentringTask(robot, weight=rng.uniform(0.5, 2.0)),
        # s = 1 / w: the analytic gradient of sqrt(det(J J^T)) from the kinematic Hessian
        redik.ManipulabilityTask(robot, tip),
        redik.ManipulabilityTask(robot, tip, rows="linear"),
        redik.ManipulabilityTask(robot, tip, rows="angular", weight=3.0),
        (redik.ComTask(robot, extra.standard_normal(3)), robot.random_configuration(extra)),
        (
            redik.ComTask(robot, extra.standard_normal(2), axes="yx", weight=[0.5, 4.0]),
            robot.random_configuration(extra),
        ),
        _relative(robot, extra, elbow, tip),
    ]


Entry = redik.Task | tuple[redik.Task, np.ndarray]


def _perturbed(robot: redik.Robot, rng: np.random.Generator, q: np.ndarray) -> np.ndarray:
    """A configuration near q: a random tangent step of 0.3 rad (or m) per coordinate at most."""
    return pin.integrate(robot.model, q, rng.uniform(-0.3, 0.3, robot.nv))


def _relative(robot: redik.Robot, rng: np.random.Generator, frame_a: str, frame_b: str) -> Entry:
    """frame_b held relative to frame_a near where it is at a random q, checked near that q."""
    q = robot.random_configuration(rng)
    kinematics = robot.kinematics(q)
    a, b = (kinematics.placement(robot.frame_id(frame)) for frame in (frame_a, frame_b))
    target = a.actInv(b) * pin.exp6(pin.Motion(0.2 * rng.standard_normal(6)))
    return redik.RelativePoseTask(robot, frame_a, frame_b, target), _perturbed(robot, rng, q)


def _whole_body_tasks(robot: redik.Robot, rng: np.random.Generator) -> list[Entry]:
    """The tasks of a floating-base robot: contacts, centre of mass, relative frames, torques."""
    foot, other_foot, hand, other = WHOLE_BODY_FRAMES[robot.name]
    q = robot.random_configuration(rng)
    near = _perturbed(robot, rng, q)
    reach = robot.frame_placement(q, hand) * pin.exp6(pin.Motion(0.2 * rng.standard_normal(6)))
    return [
        (redik.ComTask(robot, rng.standard_normal(3)), robot.random_configuration(rng)),
        (redik.ComTask(robot, rng.standard_normal(2), axes="xy"), robot.random_configuration(rng)),
        (redik.ContactTask(robot, [foot, other_foot], q), near),
        (redik.PoseTask(robot, hand, reach), near),
        _relative(robot, rng, other, hand),
        _relative(robot, rng, foot, hand),
        (redik.StaticTorqueTask(robot, hand, rng.standard_normal(6)), robot.random_configuration(rng)),
        (redik.GravityTorqueTask(robot), robot.random_configuration(rng)),
        (redik.PostureTask(robot, robot.random_configuration(rng)), robot.random_configuration(rng)),
    ]


@pytest.mark.parametrize(
    "robot_name", ["planar", "panda", "ur5", "kinova", "so100", "talos", "anymal_kinova"]
)
def test_task_jacobians_match_finite_differences(robot_name: str, request: pytest.FixtureRequest) -> None:
    robot = request.getfixturevalue(robot_name)
    rng, extra = np.random.default_rng(7), np.random.default_rng(8)
    worst = 0.0
    for _ in range(5):
        for entry in _tasks(robot, rng, extra):
            task, q = entry if isinstance(entry, tuple) else (entry, robot.random_configuration(rng))
            analytic = task.jacobian(q)
            numeric = finite_difference(task.residual, robot, q)
            assert analytic.shape == (task.dim, robot.nv)
            error = float(np.abs(analytic - numeric).max()) / float(np.abs(numeric).max())
            worst = max(worst, error)
            assert error < TOLERANCE, f"{task!r} at q={q.tolist()}: relative error {error:.2e}"
    print(f"{robot_name}: worst relative finite-difference error {worst:.2e}")


def test_clearance_jacobian_matches_finite_differences(panda_capsules: redik.Robot) -> None:
    """ClearanceTask on a Panda of capsules and spheres, against spheres and a capsule, and itself.

    coal computes the distances of these shapes in closed form, exact to
    rounding, so the loop's tolerance holds. (Between the convex hulls of
    meshes, GJK stops at ~1e-13 m, which a central difference with h = 1e-6
    turns into ~1e-7: tests/model/collision/test_collision.py checks those with h = 1e-5.) Apart
    from the loop, whose configurations (one random stream for all tasks) it
    leaves as they were, and at configurations where pairs lie within the
    influence distance, so that s > 0.
    """
    robot = panda_capsules
    rng = np.random.default_rng(13)
    worst = 0.0
    for _ in range(8):
        q = robot.random_configuration(rng)
        # 5 cm obstacles 10 cm from where the elbow, the wrist and the hand are at q.
        offsets = rng.standard_normal((3, 3))
        offsets *= 0.1 / np.linalg.norm(offsets, axis=1, keepdims=True)
        centres = [robot.frame_placement(q, f"panda_link{link}").translation for link in (4, 6, 7)]
        obstacles = [
            redik.Obstacle.sphere(centres[0] + offsets[0], 0.05),
            redik.Obstacle.sphere(centres[1] + offsets[1], 0.05),
            redik.Obstacle.capsule(
                pin.SE3(pin.exp3(rng.standard_normal(3)), centres[2] + offsets[2]), 0.05, 0.1
            ),
        ]
        for task in (
            redik.ClearanceTask(robot, obstacles, influence=0.3),
            redik.ClearanceTask(robot, influence=0.3, self_collisions=True, weight=2.0),
        ):
            assert task.residual(q)[0] > 0.0
            analytic = task.jacobian(q)
            numeric = finite_difference(task.residual, robot, q, step=1e-6)
            error = float(np.abs(analytic - numeric).max()) / float(np.abs(numeric).max())
            worst = max(worst, error)
            assert error < TOLERANCE, f"{task!r} at q={q.tolist()}: relative error {error:.2e}"
    print(f"worst relative finite-difference error of ClearanceTask {worst:.2e}")


def _moved(target: np.ndarray | pin.SE3, velocity: np.ndarray, time: float) -> np.ndarray | pin.SE3:
    """The target after ``time`` at constant ``velocity``: (dp/dt, w) in world axes for a placement."""
    if isinstance(target, pin.SE3):
        return pin.SE3(
            pin.exp3(velocity[3:] * time) @ target.rotation, target.translation + velocity[:3] * time
        )
    return target + velocity * time


@pytest.mark.parametrize("robot_name", ["planar", "panda", "talos", "anymal_kinova"])
def test_residual_rates_match_finite_differences_in_time(
    robot_name: str, request: pytest.FixtureRequest
) -> None:
    """dr/dt at fixed q when the target moves: what the tracking controller feeds forward."""
    robot = request.getfixturevalue(robot_name)
    rng = np.random.default_rng(11)
    step = 1e-6
    checked = set()
    for entry in _tasks(robot, rng, np.random.default_rng(12)):
        task, q = entry if isinstance(entry, tuple) else (entry, robot.random_configuration(rng))
        if not hasattr(task, "target"):
            with pytest.raises(redik.InvalidInput, match="no target"):
                task.residual_rate(robot.kinematics(q), np.zeros(6))
            continue
        kinematics = robot.kinematics(q)
        start = task.target
        velocity = rng.standard_normal(6 if isinstance(start, pin.SE3) else task.dim)
        analytic = task.residual_rate(kinematics, velocity)
        residuals = []
        for time in (step, -step):
            task.target = _moved(start, velocity, time)
            residuals.append(task.residual(q))
        task.target = start
        numeric = (residuals[0] - residuals[1]) / (2.0 * step)
        np.testing.assert_allclose(analytic, numeric, atol=1e-6, err_msg=repr(task))
        assert np.abs(numeric).max() > 1e-3  # the target's motion does move the residual
        checked.add(type(task).__name__)
    assert {"PoseTask", "ComTask", "RelativePoseTask"} <= checked
