r"""The closed loop: redik's ``redik.Controller`` driving a ``redik.sim.MujocoArm``.

At each control period ``run`` reads the configuration q and the joint
velocities from MuJoCo, calls ``Controller.update(q, t)``, and commands the
servos to ``q_c = q (+) dq`` at the velocity ``qdot_c = dq / control_dt``,
the step's resolved rate; then it steps the physics at its finer period
until the next update. The tracking error that each update reports is
measured at the configuration MuJoCo reached, so it holds the servos' lag,
the sag under gravity and every contact.

Since ``q_c - q`` is one step's increment, a servo's effort comes mostly
from its damping term ``kd (dq / control_dt - qdot)``: the servos track the
resolved rate. The kinematic gains (the stack's ``kp`` and ``ks``) must then
stay below what the servos can follow: ``kp = 1``, one whole correction per
period, drives the servos to their effort limits when the secondary's steps
are long (see ``docs/mujoco.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput, NumericalError
from ..solvers import Controller
from .arm import Contact, MujocoArm

# How far a control period may be from a whole number of physics steps, relatively.
_WHOLE = 1e-9


@dataclass(frozen=True)
class Record:
    """What a closed-loop run measured: n updates at ``time``, n + 1 states (the last control_dt after)."""

    time: np.ndarray
    """(n,) the time of each update, s."""
    q: np.ndarray
    """(n + 1, nq) the configuration MuJoCo reached, at each update and at the end."""
    velocity: np.ndarray
    """(n + 1, nv) the joint velocities MuJoCo reached."""
    commanded: np.ndarray
    """(n, nq) the configuration ``q (+) dq`` each update commanded."""
    errors: np.ndarray
    """(n, k) each level's residual norm at each update, at the measured q (column 0: the primary's
    tracking error; |log6| in m and rad for a pose)."""
    torque: np.ndarray
    """(n, nv) the joint torques the actuators applied, averaged over each control period, N m."""
    clearance: np.ndarray
    """(n + 1,) the smallest distance between the moving links and the obstacles, as MuJoCo
    measures it, m (1 m when none is closer; NaN without obstacles)."""
    contacts: tuple[Contact, ...]
    """Every contact between a link and an obstacle at the end of a physics step."""
    control_dt: float
    """The period of the updates, s."""
    physics_dt: float
    """MuJoCo's time step, s."""

    def rms_error(self, level: int = 0) -> float:
        """Root mean square of one level's residual norm over the run."""
        return math.sqrt(float(np.mean(self.errors[:, level] ** 2)))

    @property
    def mean_torque(self) -> float:
        """The mean over the run of the norm of the actuators' joint torques, N m."""
        return float(np.linalg.norm(self.torque, axis=1).mean())


def run(
    controller: Controller,
    arm: MujocoArm,
    duration: float,
    q0: ArrayLike | None = None,
    *,
    physics_dt: float = 5e-4,
    control_dt: float | None = None,
    start_time: float | None = None,
) -> Record:
    """Run the controller on the simulated arm for ``duration`` seconds, from rest at q0.

    Args:
        controller: the controller, of the arm's robot.
        arm: the simulated arm.
        duration: how long to run, s.
        q0: the configuration to start from at rest (nq,); default: where the arm is.
        physics_dt: MuJoCo's time step, s; the control period must be a whole number of them.
        control_dt: how often the controller is called, s; default its own ``dt``.
            Another period runs a controller tuned for one period at another (its
            feed-forward scales with its own dt).
        start_time: the time of the first update; default the start of the
            trajectories' span (0 for callables), as ``redik.track`` does.

    Raises:
        InvalidInput: bad arguments, or a run that leaves a trajectory's span.
        NumericalError: the physics diverged (MuJoCo found a bad acceleration); a
            smaller physics_dt or softer gains may hold it.
    """
    if not isinstance(controller, Controller):
        raise InvalidInput(f"controller must be a redik.Controller, got {type(controller).__name__}")
    if not isinstance(arm, MujocoArm):
        raise InvalidInput(f"arm must be a redik.sim.MujocoArm, got {type(arm).__name__}")
    if controller.robot is not arm.robot:
        raise InvalidInput(
            f"the controller drives {controller.robot!r} and the arm simulates {arm.robot!r}: "
            "build both from one redik.Robot"
        )
    physics_dt = _checks.number(physics_dt, "physics_dt", positive=True)
    if control_dt is None:
        control_dt = controller.dt
    control_dt = _checks.number(control_dt, "control_dt", positive=True)
    substeps = round(control_dt / physics_dt)
    if substeps < 1 or abs(substeps * physics_dt - control_dt) > _WHOLE * control_dt:
        raise InvalidInput(
            f"control_dt={control_dt} must be a whole number of physics steps physics_dt={physics_dt}"
        )
    times = _update_times(controller, duration, control_dt, start_time)
    robot = arm.robot
    arm.model.opt.timestep = physics_dt
    arm.reset(arm.q if q0 is None else robot.configuration(q0, "q0"))
    controller.reset()
    updates, levels = len(times), len(controller.stack.tasks)
    measured = np.empty((updates + 1, robot.nq))
    velocity = np.empty((updates + 1, robot.nv))
    commanded = np.empty((updates, robot.nq))
    errors = np.empty((updates, levels))
    torque = np.empty((updates, robot.nv))
    clearance = np.full(updates + 1, np.nan)
    contacts: list[Contact] = []
    watch = len(arm.obstacle_names) > 0
    for index, time in enumerate(times.tolist()):
        q = arm.q
        measured[index], velocity[index] = q, arm.velocity
        if watch:
            clearance[index] = arm.clearance()
        step = controller.update(q, time)
        errors[index] = step.residual_norms
        commanded[index] = pin.integrate(robot.model, q, step.dq)
        arm.command(commanded[index], step.dq / control_dt)
        applied = np.zeros(robot.nv)
        for _ in range(substeps):
            arm.step()
            applied += arm.torque
            if watch:
                contacts.extend(arm.contacts())
        _check(arm, time + control_dt)
        torque[index] = applied / substeps
    measured[-1], velocity[-1] = arm.q, arm.velocity
    if watch:
        clearance[-1] = arm.clearance()
    return Record(
        time=times,
        q=measured,
        velocity=velocity,
        commanded=commanded,
        errors=errors,
        torque=torque,
        clearance=clearance,
        contacts=tuple(contacts),
        control_dt=control_dt,
        physics_dt=physics_dt,
    )


def _update_times(
    controller: Controller, duration: float, control_dt: float, start_time: float | None
) -> np.ndarray:
    """The times of the updates: every control_dt for ``duration`` s, within the trajectories' span."""
    duration = _checks.number(duration, "duration", positive=True)
    updates = math.floor(duration / control_dt + 1e-9)
    if updates < 1:
        raise InvalidInput(f"duration={duration} is shorter than one control period {control_dt}")
    first, last = controller.span
    if start_time is None:
        start = first if math.isfinite(first) else 0.0
    else:
        start = _checks.number(start_time, "start_time")
    times = start + control_dt * np.arange(updates)
    if start < first or times[-1] > last:
        raise InvalidInput(
            f"updates from t={start} to t={times[-1]} leave the span [{first}, {last}] of the trajectories"
        )
    return times


_DIVERGED = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)


def _check(arm: MujocoArm, time: float) -> None:
    """Raise if MuJoCo found the physics diverging."""
    warnings = arm.data.warning
    bad = [
        mujoco.mjtWarning.mjWARN_BADQACC,
        mujoco.mjtWarning.mjWARN_BADQPOS,
        mujoco.mjtWarning.mjWARN_BADQVEL,
    ]
    if any(warnings[int(kind)].number > 0 for kind in bad) or not np.all(np.isfinite(arm.data.qpos)):
        raise NumericalError(
            f"the physics diverged by t={time:.4f} s (MuJoCo reset the state): take a smaller "
            "physics_dt, or softer gains kp and kd"
        )
