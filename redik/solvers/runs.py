r"""How one problem iterates: the paper's fixed-gain iteration, or a line search, as a coroutine.

A *run* is a generator. It yields an :class:`Ask` (a configuration to evaluate,
with the whole stack or with the primary alone), receives a :class:`Reply` (the
kernel's outputs there) and returns an :class:`Outcome`. :func:`~redik.solve`
drives one run and :func:`~redik.solve_batch` many, their evaluations resolved
together by one parallel kernel call: both run the same code, so they give the
same results bit for bit.

**Fixed gains** (:func:`fixed_run`), the paper's eq. (35): ``q <- q (+) dq`` with
``dq`` the method's step at the gains kp, ks, until the primary residual and
the step both fall to ``tol``.

**Line search** (:func:`line_search_run`). Along best projection the linearised
secondary cost is a parabola whose minimum is at ks = 1 exactly (the paper's
Fig. 6), but after the true step the best ks is elsewhere (at the paper's q0,
about 4.9), so fixed gains can overshoot into limit cycles. Each iteration here:

1. at q, on the primary's manifold, takes the method's step
   ``dq = dq_P + dq_N``, ``dq_N`` the lower levels' part;
2. tries ``q (+) (dq_P + alpha dq_N)`` for alpha = 1, 1/2, 1/4, ..., each trial
   corrected back onto the manifold by Gauss-Newton steps of the primary alone;
3. accepts the first corrected trial whose true secondary cost
   ``c = 1/2 s^T W s`` satisfies Armijo's condition
   ``c(trial) <= c(q) + armijo alpha dc``, ``dc = (W s)^T J_S dq_N`` the
   directional derivative, with the primary no worse than before (or within tol).

It stops, converged, when the primary is met and the secondary's projected
gradient ``|Z^T J_S^T W s|`` (:data:`~redik.resolve._kernel.STATIONARITY`) is at
most ``stationarity`` times the unprojected ``|J_S^T W s|``: the cost's gradient
points out of the manifold, so no motion that keeps the primary lowers it to
first order. It stops unconverged when ``dq_N`` is no descent direction
(gradient projection's ``N J_S^+ ds`` need not be one: ``J_S N J_S^+`` is an
oblique projector) or when alpha falls below ``min_step``.

Where ``J_S Z`` is nearly singular the Gauss-Newton step is many radians long
and the search halves it far down at every iteration: the run crawls. The
``damping`` option bounds it and moves no fixed point (the damped step vanishes
where the projected gradient does): in the workspace study, ``damping=0.1``
converges all 1000 runs of best projection, against 887 undamped.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import pinocchio as pin

from .. import _checks
from ..errors import InvalidInput
from ..model.kinematics import Kinematics
from ..resolve._kernel import COST, RESIDUAL_NORM, STATIONARITY

if TYPE_CHECKING:
    from ..tasks.base import Task
    from .stack import Stack


class Ask(NamedTuple):
    """What a run wants evaluated next."""

    q: np.ndarray
    """(nq,) the configuration."""
    primary_only: bool
    """Evaluate the primary alone (the corrector), not the whole stack."""


class Reply(NamedTuple):
    """The kernel's outputs at the asked configuration: views, valid until the run yields again."""

    increments: np.ndarray
    """(k + 1, nv) the total increment, then each level's."""
    summary: np.ndarray
    """(5, k) the kernel's summary (rows named in :mod:`redik.resolve._kernel`)."""
    step_norm: float
    """The norm of the total increment."""
    jacobians: np.ndarray
    """(L, nv) the stacked task Jacobians."""
    residuals: np.ndarray
    """(L,) the stacked task residuals."""


@dataclass(frozen=True)
class Outcome:
    """How a run ended."""

    q: np.ndarray
    """(nq,) the last iterate."""
    converged: bool
    """The run's own convergence test held at ``q``."""
    iterations: int
    """Steps taken (accepted steps, for a line search)."""
    evaluations: int
    """Kinematics evaluations, every trial and corrector step included."""
    primary: float
    """The primary residual norm at ``q``."""
    cost: float
    """The secondary cost at ``q`` (0 without a secondary)."""


Run = Generator[Ask, Reply, Outcome]

# A line search's corrector stops below this share of tol, or when the residual no longer halves.
_PRECISION = 1e-4
Record = Callable[[np.ndarray, Reply], None]
"""Called with every iterate and its reply, in order (for the history)."""


@dataclass(frozen=True)
class LineSearch:
    """Settings of the line search (``solve(..., step_control=LineSearch(...))``).

    Attributes:
        armijo: the sufficient-decrease constant of Armijo's condition.
        shrink: the factor by which a rejected trial's alpha shrinks.
        min_step: the smallest alpha tried; below it the run stops, stalled.
        corrector_iter: Gauss-Newton steps of the primary alone per trial.
        stationarity: the converged run's projected gradient, relative to the
            unprojected one. 1e-6: a first-order decrease of the cost still
            possible there is about 1e-12 of it, near what rounding resolves
            once the corrector's error is counted.
    """

    armijo: float = 1e-4
    shrink: float = 0.5
    min_step: float = 1e-8
    corrector_iter: int = 10
    stationarity: float = 1e-6

    def __post_init__(self) -> None:
        for name in ("armijo", "shrink", "min_step", "stationarity"):
            value = _checks.number(getattr(self, name), name, positive=True)
            if not value < 1.0:
                raise InvalidInput(f"{name} must lie in (0, 1), got {value}")
        _checks.count(self.corrector_iter, "corrector_iter", minimum=1)


def fixed_run(
    integrate: Callable[[np.ndarray, np.ndarray], np.ndarray], q0: np.ndarray, max_iter: int, tol: float,
    record: Record | None = None,
) -> Run:  # fmt: skip
    """The paper's iteration, eq. (35), until the primary residual and the step are both at most tol."""
    q = q0
    iterations = 0
    while True:
        reply = yield Ask(q, False)
        if record is not None:
            record(q, reply)
        primary = float(reply.summary[RESIDUAL_NORM, 0])
        converged = primary <= tol and reply.step_norm <= tol
        if converged or iterations == max_iter:
            cost = float(reply.summary[COST, 1]) if reply.summary.shape[1] > 1 else 0.0
            return Outcome(q, converged, iterations, iterations + 1, primary, cost)
        q = integrate(q, reply.increments[0])
        iterations += 1


def line_search_run(
    integrate: Callable[[np.ndarray, np.ndarray], np.ndarray],
    q0: np.ndarray,
    max_iter: int,
    tol: float,
    secondary_rows: slice,
    weights: np.ndarray,
    settings: LineSearch,
    record: Record | None = None,
) -> Run:
    """The line search of the module docstring; ``secondary_rows`` are the secondary's rows of the stack."""
    evaluations = 0

    def corrected(q: np.ndarray, budget: int) -> Generator[Ask, Reply, np.ndarray]:
        """Gauss-Newton steps of the primary alone, to the precision the arithmetic allows.

        A corrector that stopped at ``tol`` would leave the cost uncertain by
        ``|grad c| tol``, more than the decrease Armijo asks for near a minimum.
        """
        nonlocal evaluations
        last = math.inf
        for _ in range(budget):
            reply = yield Ask(q, True)
            evaluations += 1
            residual = float(reply.summary[RESIDUAL_NORM, 0])
            if residual <= _PRECISION * tol or (residual <= tol and residual > 0.5 * last):
                break
            last = residual
            q = integrate(q, reply.increments[0])
        return q

    q = yield from corrected(q0, max(max_iter, settings.corrector_iter))
    reply = yield Ask(q, False)
    evaluations += 1
    iterations = 0
    accepted = 1.0
    while True:
        if record is not None:
            record(q, reply)
        primary, cost = float(reply.summary[RESIDUAL_NORM, 0]), float(reply.summary[COST, 1])
        weighted = weights * reply.residuals[secondary_rows]
        jacobian = reply.jacobians[secondary_rows]
        gradient = float(np.linalg.norm(jacobian.T @ weighted))
        converged = primary <= tol and reply.summary[STATIONARITY, 1] <= settings.stationarity * gradient
        if converged or iterations == max_iter:
            return Outcome(q, converged, iterations, evaluations, primary, cost)
        dq_primary = reply.increments[1].copy()
        lower = reply.increments[0] - dq_primary
        slope = float(weighted @ (jacobian @ lower))
        if not slope < 0.0:
            return Outcome(q, False, iterations, evaluations, primary, cost)
        # Each search starts from twice the last accepted alpha (at most 1): where the cost is
        # strongly curved, the full step would be halved down to it again at every iteration.
        alpha = min(1.0, accepted / settings.shrink)
        while True:
            trial = yield from corrected(integrate(q, dq_primary + alpha * lower), settings.corrector_iter)
            reply = yield Ask(trial, False)
            evaluations += 1
            if (
                reply.summary[RESIDUAL_NORM, 0] <= max(tol, primary)
                and reply.summary[COST, 1] <= cost + settings.armijo * alpha * slope
            ):
                break
            alpha *= settings.shrink
            if alpha < settings.min_step:
                return Outcome(q, False, iterations, evaluations, primary, cost)
        q, accepted = trial, alpha
        iterations += 1


def integrator(stack: Stack) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """``q (+) dq`` on the robot's configuration manifold, brought back within the limits (rounding)."""
    model, project = stack.robot.model, stack.project

    def integrate(q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        moved = pin.integrate(model, q, dq)
        project(moved)
        return moved

    return integrate


def drive(stack: Stack, corrector: Stack | None, run: Run) -> Outcome:
    """Run one problem to its end, each evaluation by :meth:`Stack.iterate` (``corrector``: the primary)."""
    ask = next(run)
    while True:
        evaluator = corrector if ask.primary_only else stack
        assert evaluator is not None
        increments, summary = evaluator.iterate(ask.q)
        reply = Reply(increments, summary, evaluator.step_norm, evaluator.jacobians, evaluator.residuals)
        try:
            ask = run.send(reply)
        except StopIteration as stop:
            outcome: Outcome = stop.value
            return outcome


class _Buffers:
    """The stacked task values of many problems for one stack, and its batch workspace."""

    def __init__(self, stack: Stack, count: int, primaries: Sequence[Task] | None) -> None:
        from .stack import task_views

        nv, rows = stack.robot.nv, int(stack.dims.sum())
        self.stack = stack
        self.workspace = stack.workspace(count)
        self.jacobians = np.empty((count, rows, nv))
        self.residuals = np.empty((count, rows))
        self.lower = np.full((count, nv), -np.inf)
        self.upper = np.full((count, nv), np.inf)
        self.weighted = stack.weighting.kind != "identity"
        self.matrices = np.empty((count, nv, nv) if self.weighted else (count, 0, 0))
        self.active = np.zeros(count, dtype=np.bool_)
        # Per-problem views, built once: indexing the stacked arrays costs more than using them.
        self.views = [
            task_views(
                stack.tasks if primaries is None else [primaries[b], *stack.tasks[1:]],
                self.jacobians[b],
                self.residuals[b],
            )
            for b in range(count)
        ]

    def evaluate(self, problems: Sequence[int], configurations: Sequence[np.ndarray]) -> None:
        """Evaluate the tasks of the given problems at their configurations and resolve them all at once."""
        stack, robot = self.stack, self.stack.robot
        self.active[:] = False
        for b, q in zip(problems, configurations, strict=True):
            kinematics = Kinematics(robot, q)
            for task, residual, jacobian in self.views[b]:
                task.write(kinematics, residual, jacobian)
            if self.weighted:
                self.matrices[b] = stack.weighting.at(kinematics)[0]
            if stack.limits:
                self.lower[b], self.upper[b] = stack.bounds(kinematics)
            self.active[b] = True
        workspace = self.workspace
        workspace.iterate_batch(
            self.jacobians, self.residuals, self.matrices, self.lower, self.upper, self.active
        )
        norms = workspace.step_norms
        for b, q in zip(problems, configurations, strict=True):
            if not np.isfinite(norms[b]):
                raise stack.not_finite(q, int(workspace.bad_rows[b]))

    def reply(self, b: int) -> Reply:
        """Problem b's outputs from the last :meth:`evaluate`."""
        workspace = self.workspace
        return Reply(
            workspace.increments[b], workspace.summary[b], float(workspace.step_norms[b]),
            self.jacobians[b], self.residuals[b],
        )  # fmt: skip


def drive_many(
    stack: Stack,
    corrector: Stack | None,
    runs: Sequence[Run],
    primaries: Sequence[Task] | None = None,
) -> list[Outcome]:
    """Run many problems to their ends, the evaluations of all of them resolved by one kernel call per round.

    ``primaries`` (one per problem, optional) stand in for the stack's primary
    task: copies of it with each problem's own target. Stacks whose limits give
    rows or shorten steps resolve one configuration at a time: their runs go
    through :func:`drive` one after the other, the stack's primary taking each
    problem's target in turn.
    """
    count = len(runs)
    outcomes: list[Outcome | None] = [None] * count
    if stack.stepwise:
        for b, run in enumerate(runs):
            if primaries is not None:
                stack.tasks[0].target = primaries[b].target  # type: ignore[attr-defined]
            outcomes[b] = drive(stack, corrector, run)
    else:
        evaluators = {
            False: _Buffers(stack, count, primaries),
            True: None if corrector is None else _Buffers(corrector, count, primaries),
        }
        asks = [next(run) for run in runs]
        alive = list(range(count))
        while alive:
            for primary_only in (False, True):
                group = [b for b in alive if asks[b].primary_only is primary_only]
                evaluator = evaluators[primary_only]
                if not group or evaluator is None:
                    continue
                evaluator.evaluate(group, [asks[b].q for b in group])
                for b in group:
                    try:
                        asks[b] = runs[b].send(evaluator.reply(b))
                    except StopIteration as stop:
                        outcomes[b] = stop.value
            alive = [b for b in alive if outcomes[b] is None]
    return [outcome for outcome in outcomes if outcome is not None]
