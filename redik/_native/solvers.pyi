"""Stacks, runs and batches (redik.solvers)."""

from collections.abc import Sequence
import enum
from typing import Annotated

import numpy
from numpy.typing import NDArray

import redik._native.limits
import redik._native.model
import redik._native.resolve
import redik._native.tasks
import redik._native.trajectory


class Weighting(enum.Enum):
    IDENTITY = 0

    INERTIA = 1

    MATRIX = 2

class StepResult:
    """One step, and the task values it was taken from."""

    @property
    def increments(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
        """(k + 1, nv) the total increment, then each level's."""

    @property
    def residual_norms(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @property
    def costs(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @property
    def ranks(self) -> Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C')]: ...

    @property
    def nullities(self) -> Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C')]: ...

    @property
    def stationarity(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @property
    def saturated(self) -> Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C')]: ...

    @property
    def step_norm(self) -> float: ...

    @property
    def scale(self) -> float:
        """The fraction of the resolved step taken."""

    @property
    def active(self) -> list[tuple[str, str]]:
        """The rows met as equalities, by the names of their bodies."""

    @property
    def relaxed(self) -> list[str]:
        """The bounds the limits could not hold at this step."""

    @property
    def jacobians(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
        """(L, nv) the task Jacobians at q."""

    @property
    def residuals(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """(L,) the task residuals at q."""

class LineSearch:
    """The line search's constants (redik.LineSearch documents them)."""

    def __init__(self) -> None: ...

    @property
    def armijo(self) -> float: ...

    @armijo.setter
    def armijo(self, arg: float, /) -> None: ...

    @property
    def shrink(self) -> float: ...

    @shrink.setter
    def shrink(self, arg: float, /) -> None: ...

    @property
    def min_step(self) -> float: ...

    @min_step.setter
    def min_step(self, arg: float, /) -> None: ...

    @property
    def corrector_iter(self) -> int: ...

    @corrector_iter.setter
    def corrector_iter(self, arg: int, /) -> None: ...

    @property
    def stationarity(self) -> float: ...

    @stationarity.setter
    def stationarity(self, arg: float, /) -> None: ...

    @property
    def adapt(self) -> bool:
        """Whether the lower levels' damping adapts."""

    @adapt.setter
    def adapt(self, arg: bool, /) -> None: ...

class RunSettings:
    """How a run iterates and when it stops."""

    def __init__(self) -> None: ...

    @property
    def max_iter(self) -> int: ...

    @max_iter.setter
    def max_iter(self, arg: int, /) -> None: ...

    @property
    def tol(self) -> float: ...

    @tol.setter
    def tol(self, arg: float, /) -> None: ...

    @property
    def line_search(self) -> bool: ...

    @line_search.setter
    def line_search(self, arg: bool, /) -> None: ...

    @property
    def search(self) -> LineSearch:
        """The line search's constants, read when line_search is set."""

    @search.setter
    def search(self, arg: LineSearch, /) -> None: ...

    @property
    def record(self) -> bool: ...

    @record.setter
    def record(self, arg: bool, /) -> None: ...

class Outcome:
    """How a run ended, with its history."""

    @property
    def q(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @property
    def converged(self) -> bool: ...

    @property
    def iterations(self) -> int: ...

    @property
    def evaluations(self) -> int: ...

    @property
    def primary(self) -> float: ...

    @property
    def cost(self) -> float: ...

    @property
    def history(self) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]]:
        """
        (q (r + 1, nq), primary (r + 1,), level costs (r + 1, k - 1), step (r + 1,), stationarity).
        """

class Stack:
    """A priority stack, stepped by one caller at a time."""

    def __init__(self, robot: redik._native.model.Robot, tasks: Sequence[redik._native.tasks.Task], resolution: redik._native.resolve.Resolution, weighting: Weighting, matrix: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], limits: Sequence[redik._native.limits.Limit]) -> None: ...

    @property
    def compiled(self) -> bool:
        """Whether every task and limit is compiled (no Python in a step)."""

    def step(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], previous: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')] | None = None, feedforward: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')] | None = None) -> StepResult:
        """
        The step at q; previous (nv,) the last increment (None: at rest); feedforward (L,) a tracking term.
        """

    def run(self, q0: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], settings: RunSettings) -> Outcome:
        """One problem from q0 to its end."""

    def integrate(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], dq: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """q (+) dq, brought back within every limit."""

    def check_start(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]) -> None:
        """Raise if a run may not start at q (collision margins)."""

    def with_primary(self, primary: redik._native.tasks.Task) -> Stack:
        """The same stack with another primary task."""

def run_batch(stack: Stack, starts: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]], settings: RunSettings, primaries: Sequence[redik._native.tasks.Task] = []) -> list[Outcome]:
    """
    run() of every problem from its start, shared out over threads; primaries (one per problem, optional) stand in for the stack's primary task.
    """

def set_threads(threads: int) -> None:
    """Run batches on at most this many threads (0: one per core)."""

def thread_count() -> int:
    """How many threads a batch runs on."""

class ReachSettings:
    """The budgets of a reach phase, and a batch's threads."""

    def __init__(self) -> None: ...

    @property
    def max_iter(self) -> int:
        """Trial steps per attempt."""

    @max_iter.setter
    def max_iter(self, arg: int, /) -> None: ...

    @property
    def restarts(self) -> int:
        """Random restarts allowed."""

    @restarts.setter
    def restarts(self, arg: int, /) -> None: ...

    @property
    def threads(self) -> int:
        """Threads of a batch (0: as many as set_threads allows)."""

    @threads.setter
    def threads(self, arg: int, /) -> None: ...

class Reach:
    """
    The reach phase of IK on one frame's pose or point task, under the IK's limits.
    """

    def __init__(self, primary: redik._native.tasks.Task, limits: Sequence[redik._native.limits.Limit], tol: float) -> None:
        """
        The primary (a compiled pose or point task) and the limits beyond the position limits, which are always kept, full-turn joints wrapped.
        """

    def solve(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], settings: ReachSettings, seed: int) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], bool, Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], int, int, float, float]:
        """
        (q, converged, iterates (k, nq), their residual norms (k,), iterations, restarts, position error, rotation error) of the attempts from q, then from random configurations drawn from seed.
        """

    def descend(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], max_iter: int) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], float, int, bool, Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]]:
        """One attempt from q: (q, E, trial steps, converged, accepted iterates)."""

    def errors(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]) -> tuple[float, float]:
        """
        The exact position error (m) and rotation angle error (rad, 0 for a point) at q.
        """

    def serve(self, walk: Stack, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], max_iter: int) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], int, bool, Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]]:
        """
        The secondary walk from q: (q, steps, converged, accepted iterates, their primary residual norms, their lower-level costs).
        """

    def solve_batch(self, starts: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]], targets: Sequence[Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]], seeds: Sequence[int], settings: ReachSettings) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]]:
        """
        solve() of every start towards its target (a point (3,) or a placement (4, 4)), shared out over threads without the GIL, no iterates kept: (q (n, nq), converged, iterations, restarts, position errors, rotation errors).
        """

class Controller:
    """Resolved-rate tracking of a stack's followed levels at a fixed period."""

    def __init__(self, stack: Stack, dt: float, followed: Sequence[tuple[int, redik._native.trajectory.Trajectory]]) -> None:
        """followed: (level, trajectory) pairs."""

    def update(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], t: float) -> StepResult:
        """
        The step at q and time t, the followed targets moved to their trajectories at t.
        """

    def reset(self) -> None:
        """Forget the previous increment: the next update starts at rest."""

    def track(self, q0: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], start: float, steps: int) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.bool_], dict(shape=(None, None), order='F')]]:
        """
        Updates at start + k dt: (q (n + 1, nq), dq, errors, costs, saturated).
        """
