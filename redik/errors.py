"""redik's own exceptions.

Every error a user can cause is one of these. Errors from Pinocchio (Boost.Python)
and yourdfpy are caught at the boundary and re-raised with what was wrong and
what was expected, so a traceback never ends inside a binding.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class RedikError(Exception):
    """Base class of every exception redik raises on purpose.

    It pickles as the arguments its constructor took (``_arguments``, where
    a subclass takes others than the message), so that an error raised in a
    worker process reaches the caller as itself.
    """

    _arguments: tuple[object, ...]

    def __reduce__(self) -> tuple[object, ...]:
        """The constructor, its arguments and the error's fields."""
        return type(self), getattr(self, "_arguments", self.args), self.__dict__


class InvalidInput(RedikError, ValueError):
    """A value has the wrong shape, is not finite, or is not one of the accepted options."""


class URDFError(RedikError):
    """A URDF file is missing, malformed, or describes something redik cannot use."""

    def __init__(self, path: str, reason: str) -> None:
        self._arguments = (path, reason)
        self.path = path
        self.reason = reason
        super().__init__(f"{path}: {reason}")


class ChainError(RedikError, ValueError):
    """The requested ``base``/``tip`` do not bound a serial chain of joints."""


class NumericalError(RedikError, ArithmeticError):
    """A computation produced a non-finite value; raised instead of returning it."""


class CollisionError(InvalidInput):
    """A configuration has two bodies closer than the clearance they must keep.

    Attributes:
        pair: the names of the two bodies (links, or an obstacle's name).
        distance: their signed distance in metres, negative when they overlap.
    """

    def __init__(self, message: str, pair: tuple[str, str], distance: float) -> None:
        self._arguments = (message, pair, distance)
        self.pair = pair
        self.distance = distance
        super().__init__(message)


class RedundancyWarning(UserWarning):
    """A secondary task was given, but the primary leaves no redundancy to serve it."""


class ViewerError(RedikError):
    """The browser view failed: the meshcat server or Chromium did not start or answer."""


def closest(name: str, candidates: Iterable[str], count: int = 5) -> list[str]:
    """The ``count`` candidates closest to ``name``, best first."""
    pool = list(candidates)
    matches = difflib.get_close_matches(name, pool, n=count, cutoff=0.0)
    return matches or pool[:count]


class RobotNotFound(RedikError, LookupError):
    """Neither a URDF file nor an example-robot-data robot has this name."""

    def __init__(self, name: str, valid: Iterable[str], note: str = "") -> None:
        self.name = name
        self.valid = sorted(valid)
        self._arguments = (name, self.valid, note)
        suggestions = ", ".join(closest(name, self.valid))
        super().__init__(
            f"no robot named {name!r}: it is not an existing URDF file nor an "
            f"example-robot-data robot{note}. Closest names: {suggestions}. "
            f"All valid names: {', '.join(self.valid)}"
        )


class FrameNotFound(RedikError, LookupError):
    """The robot model has no frame of this name."""

    def __init__(self, name: object, valid: Iterable[str]) -> None:
        self.name = name
        self.suggestions = closest(str(name), valid)
        self._arguments = (name, self.suggestions)
        super().__init__(
            f"the robot has no frame {name!r}; closest valid names: {', '.join(self.suggestions)}"
        )
