"""How the solvers' objects travel to other processes: a Stack as its tasks and options; a Controller not.

Registered with `copyreg` here, so that the classes need not know how
they pickle (as [`redik.model.loading`][redik.model.loading] does for robots). Both held
compiled buffers that pickle refused with a raw ``TypeError``. The rules hold
for ``copy.copy`` and ``copy.deepcopy`` too, which read the same registry.
"""

from __future__ import annotations

import copyreg
from collections.abc import Callable

from ..errors import InvalidInput
from ..tasks.base import Task
from .options import Options
from .stack import Stack
from .track import Controller


def _stack(stack: Stack) -> tuple[Callable[..., Stack], tuple[list[Task], Options]]:
    """A Stack is its tasks and options, checked, and the buffers built from them: it is built again.

    It keeps nothing from one step to the next that a new one lacks (a step
    is given the previous increment), so the copy steps as the original does;
    a copy also gets buffers of its own, which one thread may use while
    another steps the original.
    """
    return Stack, (list(stack.tasks), stack.options)


def _controller(controller: Controller) -> tuple[Callable[..., Controller], tuple[object, ...]]:
    raise InvalidInput(
        "a Controller does not pickle or copy: it carries the state of a running loop (the previous "
        "update's increment, which an acceleration limit reads, and the targets it moved). Send its "
        "Stack (which travels as its tasks and options) and its trajectories, and build a Controller "
        "of them where it runs"
    )


copyreg.pickle(Stack, _stack)
copyreg.pickle(Controller, _controller)
