"""redik.sim.run: redik's controller drives the MuJoCo Panda in closed loop, judged by what MuJoCo measures.

The scene is notebook 06's (:mod:`redik.experiments.mujoco_circle`), run for
2 s: the hand on a 10 cm circle, a 20 N payload, position servos. These
need the ``[mujoco]`` extra and are skipped without it, except where
REDIK_REQUIRE_MUJOCO=1 (CI sets it), where they fail.
"""

from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import ROOT, require_mujoco

require_mujoco()

from redik.experiments import mujoco_circle as scene  # noqa: E402  (after the check above)
from redik.sim import MujocoArm, Payload, Record, run  # noqa: E402

DOCS = ROOT / "docs" / "mujoco.md"
DURATION = 2.0
TRACKING_RMS = 3.3e-3
"""The RMS of the hand's pose error |log6| over these 2 s without a secondary, as docs/mujoco.md states."""


@pytest.fixture(scope="module")
def robot() -> redik.Robot:
    return scene.load()


@pytest.fixture(scope="module")
def hand_only(robot: redik.Robot) -> Record:
    return scene.closed_loop(robot, None, DURATION)


def test_the_hand_tracks_the_circle_on_position_servos(robot: redik.Robot, hand_only: Record) -> None:
    assert hand_only.rms_error() < 10 * TRACKING_RMS
    circle = scene.circle(robot, DURATION)
    # The hand went round: 2 s of a 5 s turn is 0.8 pi of the circle's 10 cm radius.
    travelled = robot.frame_placement(hand_only.q[-1], scene.TIP).translation - circle(0.0)[0].translation
    assert np.linalg.norm(travelled) > 0.15
    # The error is the measured pose's: MuJoCo's configurations, not the commanded ones.
    final = redik.PoseTask(robot, scene.TIP, circle(hand_only.time[-1])[0]).residual(hand_only.q[-2])
    assert np.linalg.norm(final) == pytest.approx(hand_only.errors[-1, 0], rel=1e-9)


def test_the_record_holds_every_update(robot: redik.Robot, hand_only: Record) -> None:
    updates = round(DURATION / scene.DT)
    assert hand_only.time.shape == (updates,)
    assert hand_only.q.shape == hand_only.velocity.shape == (updates + 1, robot.nq)
    assert hand_only.commanded.shape == (updates, robot.nq)
    assert hand_only.errors.shape == (updates, 1)
    assert hand_only.torque.shape == (updates, robot.nv)
    np.testing.assert_allclose(hand_only.time, scene.DT * np.arange(updates))
    np.testing.assert_array_equal(hand_only.q[0], scene.Q0)
    np.testing.assert_array_equal(hand_only.velocity[0], np.zeros(robot.nv))
    assert np.isnan(hand_only.clearance).all() and hand_only.contacts == ()
    # Every command is within one step of the configuration it was computed at.
    steps = [robot.difference(q, c) for q, c in zip(hand_only.q[:-1], hand_only.commanded, strict=True)]
    speed = redik.VelocityLimit(robot, scene.DT).velocity
    assert np.all(np.abs(steps) <= speed * scene.DT * (1 + 1e-9))
    # Holding the payload takes the Panda's shoulder (joint 2) tens of N m, within its 87 N m.
    assert 20.0 < np.abs(hand_only.torque[:, 1]).mean() < 87.0


def test_with_collisions_mujoco_finds_no_contact_and_without_it_does(robot: redik.Robot) -> None:
    sphere = scene.sphere()
    avoided = scene.closed_loop(robot, "best", DURATION, sphere, avoid=True)
    entered = scene.closed_loop(robot, "best", DURATION, sphere, avoid=False)
    assert avoided.contacts == ()
    assert avoided.clearance.min() > 0.0
    assert len(entered.contacts) > 0
    assert entered.clearance.min() < 0.0
    assert {contact.obstacle for contact in entered.contacts} == {"sphere"}
    assert {contact.link for contact in entered.contacts} <= {"panda_link3", "panda_link4"}


def test_best_projection_lowers_the_torques_mujoco_applies(robot: redik.Robot, hand_only: Record) -> None:
    best = scene.closed_loop(robot, "best", DURATION)
    assert best.mean_torque < hand_only.mean_torque
    assert best.rms_error() < 10 * TRACKING_RMS


def test_torque_control_holds_the_arm_and_its_payload_still(robot: redik.Robot) -> None:
    """PD plus Pinocchio's gravity compensation holds the start; the position servos sag under the load."""
    held = {}
    for control in ("torque", "position"):
        arm = MujocoArm(robot, control=control, payload=Payload(scene.TIP, 20.0 / 9.81))
        arm.reset(scene.Q0)
        arm.model.opt.timestep = scene.PHYSICS_DT
        for _ in range(1000):
            arm.step()
        held[control] = np.abs(robot.difference(scene.Q0, arm.q)).max()
    assert held["torque"] < 1e-6
    assert held["position"] > 1e-3


def test_a_run_starts_where_the_last_one_ended(robot: redik.Robot) -> None:
    arm = scene.arm(robot)
    hand = redik.PoseTask(robot, scene.TIP, robot.frame_placement(scene.Q0, scene.TIP))
    controller = redik.Controller(redik.Stack([hand], kp=scene.KP), scene.DT)
    first = run(controller, arm, 0.05, scene.Q0)
    second = run(controller, arm, 0.05)
    np.testing.assert_array_equal(second.q[0], first.q[-1])


def test_a_controller_of_the_torque_arm_tracks_too(robot: redik.Robot) -> None:
    arm = MujocoArm(robot, control="torque", payload=Payload(scene.TIP, 20.0 / 9.81))
    controller = redik.Controller(scene.stack(robot, None, None), scene.DT, scene.circle(robot, 0.5))
    record = run(controller, arm, 0.5, scene.Q0, physics_dt=scene.PHYSICS_DT)
    assert record.rms_error() < 10 * TRACKING_RMS
    # The commands are q (+) dq at the measured q.
    steps = np.array([robot.difference(q, c) for q, c in zip(record.q[:-1], record.commanded, strict=True)])
    assert np.abs(steps).max() > 0.0


def test_a_diverging_simulation_raises(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Gains far too stiff for the time step, on a pendulum whose URDF bounds no torque: it blows up."""
    monkeypatch.chdir(tmp_path)  # MuJoCo writes its warnings to MUJOCO_LOG.TXT in the working folder
    pendulum = redik.load("double_pendulum_continuous")
    arm = MujocoArm(pendulum, control="torque", kp=1e7, kd=1e5)
    q0 = pendulum.neutral()
    tip = redik.PositionTask(pendulum, "link2", pendulum.frame_placement(q0, "link2").translation + 0.01)
    with pytest.raises(redik.NumericalError, match="diverged"):
        run(redik.Controller(redik.Stack([tip]), 1e-3), arm, 0.1, q0, physics_dt=1e-3)


def test_bad_arguments_are_refused_by_name(robot: redik.Robot) -> None:
    arm = scene.arm(robot)
    controller = redik.Controller(scene.stack(robot, None, None), scene.DT, scene.circle(robot, 1.0))
    with pytest.raises(redik.InvalidInput, match=r"redik\.Controller"):
        run("controller", arm, 1.0)  # type: ignore[arg-type]
    with pytest.raises(redik.InvalidInput, match="MujocoArm"):
        run(controller, robot, 1.0)  # type: ignore[arg-type]
    other = redik.load("panda", tip="panda_hand_tcp")
    with pytest.raises(redik.InvalidInput, match=r"one redik\.Robot"):
        run(controller, MujocoArm(other), 1.0)
    with pytest.raises(redik.InvalidInput, match="whole number of physics steps"):
        run(controller, arm, 1.0, physics_dt=3e-4)
    with pytest.raises(redik.InvalidInput, match="shorter than one control period"):
        run(controller, arm, 1e-4)
    with pytest.raises(redik.InvalidInput, match="leave the span"):
        run(controller, arm, 2.0)
    with pytest.raises(redik.InvalidInput, match="q0"):
        run(controller, arm, 0.5, np.zeros(3))
    with pytest.raises(redik.InvalidInput, match="physics_dt must be > 0"):
        run(controller, arm, 0.5, physics_dt=0.0)


def test_commanded_is_the_step_from_the_measured_configuration(robot: redik.Robot, hand_only: Record) -> None:
    """Re-running the controller on the recorded configurations gives the recorded commands."""
    controller = redik.Controller(scene.stack(robot, None, None), scene.DT, scene.circle(robot, DURATION))
    for index in (0, 500, 1999):
        step = controller.update(hand_only.q[index], hand_only.time[index])
        np.testing.assert_allclose(
            hand_only.commanded[index], pin.integrate(robot.model, hand_only.q[index], step.dq), atol=1e-12
        )


# Each Python block of docs/mujoco.md, with the ```text block that follows it directly, if any.
DOCS_EXAMPLES = re.findall(
    r"```python\n(.*?)```\n(?:\n```text\n(.*?)```)?", DOCS.read_text(), flags=re.DOTALL
)


@pytest.mark.parametrize("index", range(len(DOCS_EXAMPLES)))
def test_the_docs_examples_run_and_print_what_the_page_shows(index: int) -> None:
    code, shown = DOCS_EXAMPLES[index]
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        exec(compile(code, f"docs/mujoco.md[python {index}]", "exec"), {})
    assert printed.getvalue() == shown
