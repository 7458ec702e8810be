"""The two call forms of the solvers: ``f(P, S, q)`` and the priority-stack form ``f([T1, T2, ...], q)``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import cast

from numpy.typing import ArrayLike

from ..errors import InvalidInput
from ..tasks.base import Task


def stack_arguments(
    primary: Task | Sequence[Task], secondary: Task | ArrayLike | None, q: ArrayLike | None
) -> tuple[list[Task], ArrayLike]:
    """The tasks and the configuration of either call form, checked."""
    candidates: list[object]
    if isinstance(primary, Task):
        candidates = [primary] if secondary is None else [primary, secondary]
    elif isinstance(primary, Sequence) and not isinstance(primary, str):
        if q is not None:
            raise InvalidInput("with a list of tasks, pass the configuration as the second argument")
        candidates = list(primary)
        q = cast("ArrayLike | None", secondary)
    else:
        raise InvalidInput(f"expected a Task or a list of Tasks, got {type(primary).__name__}")
    if not candidates:
        raise InvalidInput("the task list is empty: give at least a primary task")
    tasks: list[Task] = []
    for position, task in enumerate(candidates):
        if not isinstance(task, Task):
            raise InvalidInput(f"task {position} must be a redik Task, got {type(task).__name__}")
        tasks.append(task)
    if q is None:
        raise InvalidInput("a configuration q is required")
    return tasks, q
