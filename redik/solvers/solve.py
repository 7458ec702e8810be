"""The iterative solver: the paper's eq. (35), q^{r+1} = q^r (+) dq^r, or a line search along it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, overload

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import InvalidInput
from ..resolve._kernel import COST, RESIDUAL_NORM, STATIONARITY
from ..resolve.methods import Method
from ..tasks.base import Task
from .options import OptionKeywords, Options
from .runs import LineSearch, Outcome, Reply, Run, drive, drive_many, fixed_run, integrator, line_search_run
from .stack import Stack, stack_arguments

if TYPE_CHECKING:
    from typing_extensions import Unpack

StepControl = Literal["fixed", "line_search"] | LineSearch
"""How :func:`solve` steps: ``"fixed"`` (the paper's gains), ``"line_search"`` or a :class:`LineSearch`."""


@dataclass(frozen=True)
class History:
    """What the solver saw at every iterate q^0 .. q^r (r + 1 rows)."""

    q: np.ndarray
    """(r + 1, nq) the iterates."""
    primary: np.ndarray
    """(r + 1,) norm of the primary residual."""
    level_costs: np.ndarray
    """(r + 1, k - 1) cost 1/2 s^T W s of each lower level."""
    step: np.ndarray
    """(r + 1,) norm of the step resolved at each iterate (before a line search shortens it)."""
    level_stationarity: np.ndarray
    """(r + 1, k - 1) each lower level's projected gradient (:attr:`redik.Step.stationarity`)."""

    @property
    def cost(self) -> np.ndarray:
        """(r + 1,) cost of the secondary task (zeros without one)."""
        if self.level_costs.shape[1] == 0:
            return np.zeros(self.level_costs.shape[0])
        return self.level_costs[:, 0]

    @property
    def stationarity(self) -> np.ndarray:
        """(r + 1,) the secondary's projected gradient norm (NaN without a secondary)."""
        if self.level_stationarity.shape[1] == 0:
            return np.full(self.level_stationarity.shape[0], np.nan)
        return self.level_stationarity[:, 0]


@dataclass(frozen=True)
class Result:
    """The outcome of :func:`solve`."""

    q: np.ndarray
    """(nq,) the last iterate."""
    converged: bool
    """Fixed gains: the primary residual and the step both fell to ``tol``. Line search: the
    primary is within ``tol`` and the secondary is stationary (:class:`LineSearch`)."""
    iterations: int
    """Number of steps taken."""
    history: History
    """Every iterate with its residual and costs."""
    method: Method
    """The null-space method used."""
    evaluations: int
    """Kinematics evaluations, the line search's trials and corrections included."""


class _Recorder:
    """The rows of a :class:`History`, one per iterate."""

    def __init__(self) -> None:
        self.rows: list[tuple[np.ndarray, float, np.ndarray, float, np.ndarray]] = []

    def __call__(self, q: np.ndarray, reply: Reply) -> None:
        summary = reply.summary
        self.rows.append(
            (
                q,
                summary[RESIDUAL_NORM, 0],
                summary[COST, 1:].copy(),
                reply.step_norm,
                summary[STATIONARITY, 1:].copy(),
            )
        )

    def history(self) -> History:
        q, primary, costs, steps, stationarity = zip(*self.rows, strict=True)
        return History(
            np.array(q), np.array(primary), np.array(costs), np.array(steps), np.array(stationarity)
        )


def control_of(value: object) -> LineSearch | None:
    """The line search of ``step_control`` (None for fixed gains); refuses anything else."""
    if value == "fixed" and isinstance(value, str):
        return None
    if value == "line_search" and isinstance(value, str):
        return LineSearch()
    if isinstance(value, LineSearch):
        return value
    raise InvalidInput(f"step_control must be 'fixed', 'line_search' or a redik.LineSearch, got {value!r}")


def corrector_for(stack: Stack, control: LineSearch | None) -> Stack | None:
    """The primary alone at kp = 1 (Gauss-Newton), under the same options: a line search's corrector."""
    if control is None or len(stack.tasks) == 1:
        return None
    return Stack(stack.tasks[:1], stack.options.replace(kp=1.0, ks=1.0))


def make_run(
    stack: Stack,
    control: LineSearch | None,
    q0: np.ndarray,
    max_iter: int,
    tol: float,
    record: _Recorder | None,
) -> Run:
    """The run of one problem: fixed gains, or the line search when there is a secondary to search on."""
    integrate = integrator(stack)
    if control is None or len(stack.tasks) == 1:
        return fixed_run(integrate, q0, max_iter, tol, record)
    rows = slice(stack.tasks[0].dim, stack.tasks[0].dim + stack.tasks[1].dim)
    return line_search_run(integrate, q0, max_iter, tol, rows, stack.tasks[1].weight, control, record)


@overload
def solve(
    primary: Task,
    secondary: Task | None = None,
    q0: ArrayLike | None = None,
    *,
    options: Options | None = None,
    max_iter: int = 1000,
    tol: float = 1e-10,
    step_control: StepControl = "fixed",
    starts: int = 1,
    rng: np.random.Generator | int | None = None,
    **keywords: Unpack[OptionKeywords],
) -> Result: ...
@overload
def solve(
    primary: Sequence[Task],
    secondary: ArrayLike,
    /,
    *,
    options: Options | None = None,
    max_iter: int = 1000,
    tol: float = 1e-10,
    step_control: StepControl = "fixed",
    starts: int = 1,
    rng: np.random.Generator | int | None = None,
    **keywords: Unpack[OptionKeywords],
) -> Result: ...
def solve(
    primary: Task | Sequence[Task],
    secondary: Task | ArrayLike | None = None,
    q0: ArrayLike | None = None,
    *,
    options: Options | None = None,
    max_iter: int = 1000,
    tol: float = 1e-10,
    step_control: StepControl = "fixed",
    starts: int = 1,
    rng: np.random.Generator | int | None = None,
    **keywords: Unpack[OptionKeywords],
) -> Result:
    """Iterate :func:`~redik.step` from q0 until it stops moving.

    ``solve(P, S, q0)`` or, for a priority stack, ``solve([T1, T2, ...], q0)``;
    ``options`` and the keyword arguments are those of :func:`~redik.step`
    (:class:`~redik.Options`).

    With ``step_control="fixed"`` (the paper's eq. (35)) each step is the
    method's at the gains kp, ks, and converged means that the primary
    residual norm and the step norm are both at most ``tol``: q is a fixed
    point of the iteration. With ``"line_search"`` (or a :class:`LineSearch`)
    the secondary's step is scaled until its true cost decreases (Armijo),
    every trial corrected back onto the primary's manifold, and converged
    means that the primary is within ``tol`` and the secondary stationary
    there (:mod:`redik.solvers.runs` gives the algorithm). An unreachable
    target never converges, and the result still holds the (finite) last
    iterate. With limits every step is saturated at them (see
    :class:`~redik.Stack`), so that with position limits every iterate after
    q0 lies within them.

    ``starts`` > 1 runs as many seeds, q0 and ``starts - 1`` configurations
    drawn uniformly within the limits from ``rng``, together (as
    :func:`~redik.solve_batch` does), and returns the best: the lowest
    secondary cost among the runs that meet the primary within ``tol``
    (converged ones first), or the lowest primary residual if none does.
    """
    tasks, q0 = stack_arguments(primary, secondary, q0)
    stack = Stack(tasks, options, **keywords)
    robot = stack.robot
    max_iter = _checks.count(max_iter, "max_iter")
    tol = _checks.number(tol, "tol", positive=True)
    starts = _checks.count(starts, "starts", minimum=1)
    control = control_of(step_control)
    corrector = corrector_for(stack, control)
    q = robot.configuration(q0, "q0")
    if starts > 1:
        generator = _checks.generator(rng)
        seeds = [q, *(robot.random_configuration(generator) for _ in range(starts - 1))]
        runs = [make_run(stack, control, seed, max_iter, tol, None) for seed in seeds]
        q = seeds[best_of(drive_many(stack, corrector, runs), tol)]
    record = _Recorder()
    outcome = drive(stack, corrector, make_run(stack, control, q, max_iter, tol, record))
    return Result(
        outcome.q, outcome.converged, outcome.iterations, record.history(), stack.method, outcome.evaluations
    )


def best_of(outcomes: Sequence[Outcome], tol: float) -> int:
    """The index of the best outcome: the primary met within tol (converged first), then the lowest cost."""
    met = [b for b, outcome in enumerate(outcomes) if outcome.primary <= tol]
    if not met:
        return min(range(len(outcomes)), key=lambda b: outcomes[b].primary)
    return min(met, key=lambda b: (not outcomes[b].converged, outcomes[b].cost))
