"""One step by a function call: [`step`][], its two call forms, and the stacks it keeps.

Every solver takes ``f(P, S, q)`` or the priority-stack form ``f([T1, T2, ...], q)``
([`stack_arguments`][]); [`step`][] builds a [`Stack`][] once per
tasks and options and keeps it ([`cached_stack`][redik.solvers.calls.cached_stack]).
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from typing import TYPE_CHECKING, cast, overload

from numpy.typing import ArrayLike

from ..errors import InvalidInput
from ..tasks.base import Task
from .options import OptionKeywords, Options
from .stack import Stack
from .step import Step

if TYPE_CHECKING:
    from typing_extensions import Unpack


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


_CACHE_SIZE = 32


def cached_stack(tasks: Sequence[Task], options: Options | None, keywords: OptionKeywords) -> Stack:
    """A [`Stack`][redik.Stack] of these tasks and options, reused by later calls with the same.

    [`step`][redik.solvers.calls.step] is often called in a loop with the same tasks; building the
    Stack (validation and the compiled stack) costs more than the step itself.
    Stacks are kept per robot and per thread (in the robot's
    [`Workspace`][redik.model.robot.Workspace]: they go with the robot), keyed by
    the identity of the tasks and of ``options`` and by the keyword arguments
    with the types of their values, down into lists (so that ``kp=True`` or
    ``ks=[True]`` never finds the Stack of ``kp=1`` or ``ks=[1]``, and is
    refused). They never go stale: tasks are read at every step (targets
    included) and their weights are read-only. Options that cannot be keyed
    (a weighting array, say) get a new Stack. The 32 most recently built
    stacks of a robot and thread are kept.
    """
    try:
        key = (*tasks, options, *((name, *_typed(value)) for name, value in keywords.items()))
        cache: OrderedDict[tuple[object, ...], Stack] = tasks[0].robot.workspace.cache.setdefault(
            cached_stack, OrderedDict()
        )
        stack = cache.get(key)
    except TypeError:  # an unhashable option: a weighting array, say
        return Stack(tasks, options, **keywords)
    if stack is None:
        stack = cache[key] = Stack(tasks, options, **keywords)
        if len(cache) > _CACHE_SIZE:
            cache.popitem(last=False)
    return stack


def _typed(value: object) -> tuple[object, object]:
    """``value`` with its type, and the types of its items for a list or tuple: a cache key."""
    if isinstance(value, (list, tuple)):
        return type(value), tuple(_typed(item) for item in value)
    return type(value), value


@overload
def step(
    primary: Task,
    secondary: Task | None = None,
    q: ArrayLike | None = None,
    *,
    options: Options | None = None,
    **keywords: Unpack[OptionKeywords],
) -> Step: ...
@overload
def step(
    primary: Sequence[Task],
    secondary: ArrayLike,
    /,
    *,
    options: Options | None = None,
    **keywords: Unpack[OptionKeywords],
) -> Step: ...
def step(
    primary: Task | Sequence[Task],
    secondary: Task | ArrayLike | None = None,
    q: ArrayLike | None = None,
    *,
    options: Options | None = None,
    **keywords: Unpack[OptionKeywords],
) -> Step:
    """One joint increment that meets the primary and serves the secondary.

    ``step(P, S, q)`` or, for a priority stack, ``step([T1, T2, ...], q)``.

    Args:
        primary: the primary task, or the whole stack highest first.
        secondary: the secondary task (``None`` for none).
        q: the configuration (nq,).
        options: a [`Options`][redik.Options]; the keyword arguments (``method``,
            ``kp``, ``ks``, ``weighting``, ``damping``, ``rtol``, ``limits``)
            build one, or change the given one.
        **keywords: fields of [`Options`][redik.Options].
    """
    tasks, q = stack_arguments(primary, secondary, q)
    return cached_stack(tasks, options, keywords).step(q)
