"""The iterative solver of the paper's eq. (35): q^{r+1} = q^r (+) dq^r."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, overload

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..resolve._kernel import COST, RESIDUAL_NORM
from ..resolve.methods import Method
from ..tasks.base import Task
from .options import OptionKeywords, Options
from .stack import Stack, stack_arguments

if TYPE_CHECKING:
    from typing_extensions import Unpack


@dataclass(frozen=True)
class History:
    """What the solver saw at every iterate q^0 .. q^r (r + 1 rows)."""

    q: np.ndarray
    """(r + 1, nq) the iterates."""
    primary: np.ndarray
    """(r + 1,) norm of the primary residual."""
    level_costs: np.ndarray
    """(r + 1, k - 1) cost 1/2 s^T W s of each lower level."""

    @property
    def cost(self) -> np.ndarray:
        """(r + 1,) cost of the secondary task (zeros without one)."""
        if self.level_costs.shape[1] == 0:
            return np.zeros(self.level_costs.shape[0])
        return self.level_costs[:, 0]


@dataclass(frozen=True)
class Result:
    """The outcome of :func:`solve`."""

    q: np.ndarray
    """(nq,) the last iterate."""
    converged: bool
    """The primary residual and the step both fell to ``tol``."""
    iterations: int
    """Number of steps taken."""
    history: History
    """Every iterate with its residual and costs."""
    method: Method
    """The null-space method used."""


@overload
def solve(
    primary: Task,
    secondary: Task | None = None,
    q0: ArrayLike | None = None,
    *,
    options: Options | None = None,
    max_iter: int = 1000,
    tol: float = 1e-10,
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
    **keywords: Unpack[OptionKeywords],
) -> Result:
    """Iterate :func:`~redik.step` from q0 until it stops moving.

    ``solve(P, S, q0)`` or, for a priority stack, ``solve([T1, T2, ...], q0)``;
    ``options`` and the keyword arguments are those of :func:`~redik.step`
    (:class:`~redik.Options`). Converged means that the primary residual norm
    and the step norm are both at most ``tol``: q is a fixed point of the
    iteration. An unreachable target never converges, and the result still
    holds the (finite) last iterate. With limits every step is saturated at
    them (see :class:`~redik.Stack`), so that with position limits every
    iterate after q0 lies within them.
    """
    tasks, q0 = stack_arguments(primary, secondary, q0)
    stack = Stack(tasks, options, **keywords)
    robot = stack.robot
    max_iter = _checks.count(max_iter, "max_iter")
    tol = _checks.number(tol, "tol", positive=True)
    model = robot.model
    q = robot.configuration(q0, "q0")
    iterates = [q]
    primary_norms = []
    level_costs = []
    converged = False
    while True:
        increments, summary = stack.iterate(q)
        dq = increments[0]
        primary_norms.append(summary[RESIDUAL_NORM, 0])
        level_costs.append(summary[COST, 1:].copy())
        if summary[RESIDUAL_NORM, 0] <= tol and stack.step_norm <= tol:
            converged = True
            break
        if len(iterates) > max_iter:
            break
        q = pin.integrate(model, q, dq)
        stack.project(q)
        iterates.append(q)
    history = History(np.array(iterates), np.array(primary_norms), np.array(level_costs))
    return Result(q, converged, len(iterates) - 1, history, stack.method)
