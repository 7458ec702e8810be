"""A priority stack: validated once, then stepped at many configurations by the compiled core."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import InvalidInput
from ..limits import Limit, PositionLimit
from ..model.robot import Robot
from ..resolve.kernel import Resolution
from ..resolve.methods import method_code
from ..tasks.base import Task
from .options import OptionKeywords, Options
from .step import Step
from .weighting import Weighting

if TYPE_CHECKING:
    from typing_extensions import Unpack


class Stack:
    """A validated priority stack, built once and stepped at many configurations.

    ``Stack([P, S], method="best")`` (or ``Stack([P, S], options)``) checks
    its arguments once and builds the compiled stack (``native/solvers/stack.cpp``);
    [`step`][redik.solvers.stack.Stack.step] is then one compiled call: one kinematics pass, every task,
    the limits and the resolution, with no Python in between for the built-in
    tasks and limits. Use it in control loops; [`step`][redik.solvers.calls.step] and
    [`solve`][redik.solvers.solve.solve] build one per call. The options are those of
    [`Options`][redik.Options].

    With limits (``limits=True`` for the position limits, or a list of
    `redik.limits` objects), every step is saturated at the box of
    increments that all of them allow ([`redik.resolve.saturation`][redik.resolve.saturation]),
    so that with position limits ``q (+) dq`` stays within ``robot.lower``
    and ``robot.upper`` whenever q does. A limit with rows, such as
    [`Collisions`][redik.Collisions], has them resolved above every task by an
    active set ([`redik.resolve.active_set`][redik.resolve.active_set]), and may shorten the step
    ([`Step.scale`][redik.solvers.step.Step.scale]): with collisions, ``q (+) dq`` keeps every pair at
    the margin whenever q does, as coal measures it. What a limit could not
    hold at a step is named in [`Step.relaxed`][redik.solvers.step.Step.relaxed].

    A Stack may be shared by threads: they take turns in its compiled stack.
    """

    def __init__(
        self, tasks: Sequence[Task], options: Options | None = None, **keywords: Unpack[OptionKeywords]
    ) -> None:
        if not isinstance(tasks, Sequence) or isinstance(tasks, str):
            raise InvalidInput(f"a Stack needs a list of redik Tasks, primary first; got {tasks!r}")
        self.tasks = list(tasks)
        if not self.tasks or not all(isinstance(task, Task) for task in self.tasks):
            raise InvalidInput("a Stack needs a non-empty list of redik Tasks, primary first")
        self.robot: Robot = self.tasks[0].robot
        for task in self.tasks[1:]:
            if task.robot is not self.robot:
                raise InvalidInput("all tasks must belong to the same Robot object")
        self.options = Options.build(options, keywords)
        self.method = self.options.method
        lower_levels = len(self.tasks) - 1
        ks = self.options.ks
        if isinstance(ks, Sequence):
            if len(ks) != lower_levels:
                raise InvalidInput(
                    f"ks must be one gain or a vector of shape ({lower_levels},), one per lower level; "
                    f"got {len(ks)} gains"
                )
            secondary_gains = [float(gain) for gain in ks]
        else:
            secondary_gains = [float(ks)] * lower_levels
        self.gains = np.array([float(self.options.kp), *secondary_gains])
        self.weighting = Weighting(self.options.weighting, self.robot)
        self.damping = float(self.options.damping)
        self.rtol = float(self.options.rtol)
        self.limits = _robot_limits(self.options.limits, self.robot)
        self.dims = np.array([task.dim for task in self.tasks], dtype=np.int64)
        self.weights = np.concatenate([task.weight for task in self.tasks])
        self.resolution = Resolution(
            self.dims.tolist(), self.weights, self.gains, method_code(self.method), self.damping, self.rtol
        )
        """What every step resolves with ([`redik.resolve.kernel`][redik.resolve.kernel])."""
        self.native = _native.solvers.Stack(
            self.robot.native,
            [task.compiled() for task in self.tasks],
            self.resolution,
            self.weighting.native,
            self.weighting.matrix,
            [limit.compiled() for limit in self.limits],
        )
        """The compiled stack."""

    @property
    def compiled(self) -> bool:
        """Whether every task and limit is compiled: no Python runs in a step, and batches use every core."""
        return bool(self.native.compiled)

    def step(self, q: ArrayLike, previous: ArrayLike | None = None) -> Step:
        """The [`Step`][] at configuration q; ``previous`` (nv,) is the last increment (None: at rest).

        Raises:
            NumericalError: a task residual or Jacobian holds NaN or inf, or
                the step came out not finite.
            CollisionError: a [`Collisions`][redik.Collisions] pair is closer than
                its margin at q.
        """
        configuration = self.robot.configuration(q, copy=False)
        last = None if previous is None else _checks.vector(previous, self.robot.nv, "previous")
        return Step(self.native.step(configuration, last))

    def integrate(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """``q (+) dq`` brought back within every limit (rounding only), for checked q (nq,) and dq (nv,)."""
        return self.native.integrate(q, dq)


def _robot_limits(limits: bool | Sequence[Limit], robot: Robot) -> tuple[Limit, ...]:
    if limits is True:
        return (PositionLimit(robot),)
    if limits is False:
        return ()
    for position, limit in enumerate(limits):
        if limit.robot is not robot:
            raise InvalidInput(f"limits[{position}] belongs to another Robot object than the tasks")
    return tuple(limits)
