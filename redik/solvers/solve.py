"""The iterative solver: the paper's eq. (35), q^{r+1} = q^r (+) dq^r, or a line search along it."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal, overload

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import InvalidInput
from ..resolve.methods import Method
from ..tasks.base import Task
from .calls import stack_arguments
from .options import OptionKeywords, Options
from .runs import LineSearch, run_settings
from .stack import Stack

if TYPE_CHECKING:
    from typing_extensions import Unpack

StepControl = Literal["fixed", "line_search"] | LineSearch
"""How [`solve`][] steps: ``"fixed"`` (the paper's gains), ``"line_search"`` or a [`LineSearch`][]."""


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
    """(r + 1, k - 1) each lower level's projected gradient ([`Step.stationarity`][])."""

    @classmethod
    def of(cls, outcome: _native.solvers.Outcome) -> History:
        """The history a compiled run recorded."""
        return cls(*outcome.history)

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
    """The outcome of [`solve`][redik.solvers.solve.solve]."""

    q: np.ndarray
    """(nq,) the last iterate."""
    converged: bool
    """Fixed gains: the primary residual and the step both fell to ``tol``. Line search: the
    primary is within ``tol`` and the secondary is stationary ([`LineSearch`][])."""
    iterations: int
    """Number of steps taken."""
    history: History
    """Every iterate with its residual and costs."""
    method: Method
    """The null-space method used."""
    evaluations: int
    """Kinematics evaluations, the line search's trials and corrections included."""


def control_of(value: object) -> LineSearch | None:
    """The line search of ``step_control`` (None for fixed gains); refuses anything else."""
    if value == "fixed" and isinstance(value, str):
        return None
    if value == "line_search" and isinstance(value, str):
        return LineSearch()
    if isinstance(value, LineSearch):
        return value
    raise InvalidInput(f"step_control must be 'fixed', 'line_search' or a redik.LineSearch, got {value!r}")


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
    """Iterate [`step`][redik.solvers.calls.step] from q0 until it stops moving.

    ``solve(P, S, q0)`` or, for a priority stack, ``solve([T1, T2, ...], q0)``;
    ``options`` and the keyword arguments are those of [`step`][redik.solvers.calls.step]
    ([`Options`][redik.Options]).

    With ``step_control="fixed"`` (the paper's eq. (35)) each step is the
    method's at the gains kp, ks, and converged means that the primary
    residual norm and the step norm are both at most ``tol``: q is a fixed
    point of the iteration. With ``"line_search"`` (or a [`LineSearch`][redik.solvers.runs.LineSearch])
    the secondary's step is scaled until its true cost decreases (Armijo),
    every trial corrected back onto the primary's manifold, and converged
    means that the primary is within ``tol`` and the secondary stationary
    there ([`redik.solvers.runs`][redik.solvers.runs] gives the algorithm). An unreachable
    target never converges, and the result still holds the (finite) last
    iterate. With limits every step is saturated at them (see
    [`Stack`][redik.Stack]), so that with position limits every iterate after
    q0 lies within them. The whole run is one compiled call.

    ``starts`` > 1 runs as many seeds, q0 and ``starts - 1`` configurations
    drawn uniformly within the limits from ``rng``, together (as
    [`solve_batch`][redik.solve_batch] does), and returns the best: the lowest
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
    q = robot.configuration(q0, "q0")
    if starts > 1:
        generator = _checks.generator(rng)
        seeds = [q, *(robot.random_configuration(generator) for _ in range(starts - 1))]
        outcomes = _native.solvers.run_batch(
            stack.native, seeds, run_settings(max_iter, tol, control, record=False)
        )
        q = seeds[best_of(outcomes, tol)]
    outcome = stack.native.run(q, run_settings(max_iter, tol, control, record=True))
    return Result(
        outcome.q,
        outcome.converged,
        outcome.iterations,
        History.of(outcome),
        stack.method,
        outcome.evaluations,
    )


def best_of(outcomes: Sequence[_native.solvers.Outcome], tol: float) -> int:
    """The index of the best outcome: the primary met within tol (converged first), then the lowest cost."""
    met = [b for b, outcome in enumerate(outcomes) if outcome.primary <= tol]
    if not met:
        return min(range(len(outcomes)), key=lambda b: outcomes[b].primary)
    return min(met, key=lambda b: (not outcomes[b].converged, outcomes[b].cost))
