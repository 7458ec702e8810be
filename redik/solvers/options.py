"""One set of options for every solver, with one set of defaults.

[`Stack`][redik.Stack], [`step`][redik.solvers.calls.step], [`solve`][redik.solvers.solve.solve],
[`solve_batch`][redik.solve_batch] and [`ik`][redik.solvers.ik.ik] all take ``options=Options(...)``
or the same names as keyword arguments, which build one. Keyword arguments are
laid over ``options`` when both are given.
"""

from __future__ import annotations

import dataclasses
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, TypedDict

import numpy as np

from .. import _checks
from ..errors import InvalidInput
from ..limits import Limit
from ..resolve.methods import RTOL, Method, method_code
from .weighting import WeightingLike

if TYPE_CHECKING:
    from typing_extensions import Unpack


class OptionKeywords(TypedDict, total=False):
    """The fields of [`Options`][redik.solvers.options.Options], as keyword arguments of the solvers."""

    method: Method
    kp: float
    ks: float | Sequence[float]
    weighting: WeightingLike
    damping: float
    rtol: float
    limits: bool | Sequence[Limit]


@dataclass(frozen=True, eq=False)
class Options:
    """How a solver resolves each step.

    Attributes:
        method: ``"best"`` (best projection, eqs. (25)/(29)), ``"gradient"``
            (gradient projection, eq. (28)) or ``"priority"`` (task priority,
            eq. (16)). Default ``"best"``: the paper's method, which gives the
            largest secondary motion the null space allows, whatever the weighting.
        kp: primary gain, ``dp = -kp r_P``. Default 1: the whole linearised
            correction of the primary error in one step, the Gauss-Newton
            step (and the usual gain of a resolved-rate control step).
        ks: secondary gain, ``ds = -ks W s``, or one per lower level. Default
            1: with best projection this is the step that minimises the
            linearised secondary cost within the null space, exactly (the
            paper's Fig. 6, eq. (29)); the other methods reach less of it.
            An iteration on a strongly curved cost may need less: the paper
            runs (a) at kp = 0.5, ks = 0.25 (``redik paper`` measures where
            that converges).
        weighting: the weighting A of eq. (3): ``None`` (A = I, the paper's
            setting), ``"inertia"`` (A = M(q), the kinetic-energy metric) or an
            (nv, nv) symmetric positive definite array.
        damping: lambda of damped least squares in every pseudoinverse.
            Default 0: exact pseudoinverses, with rank decisions by ``rtol``.
        rtol: relative rank tolerance of every decomposition: a pivot at most
            ``rtol ||J||_F`` counts as zero. Default 1e-10, well above the
            rounding of double precision (1e-16 times the conditioning of a
            step) and far below any singular value that a real task needs.
        limits: constraints on every step (`redik.limits`), resolved above
            every task; ``True`` is short for the robot's position limits,
            ``[PositionLimit(robot)]``. Default none.
    """

    method: Method = "best"
    kp: float = 1.0
    ks: float | Sequence[float] = 1.0
    weighting: WeightingLike = None
    damping: float = 0.0
    rtol: float = RTOL
    limits: bool | Sequence[Limit] = False

    def __new__(cls, *args: object, **keywords: object) -> Options:
        """Refuse unknown options by name, where the dataclass's constructor raises a TypeError."""
        _known(len(args), keywords)
        return super().__new__(cls)

    def __post_init__(self) -> None:
        method_code(self.method)
        _checks.number(self.kp, "kp", minimum=0.0)
        # A numpy vector of gains is a list of gains, a 0-d array one gain.
        ks = self.ks.tolist() if isinstance(self.ks, np.ndarray) and self.ks.ndim <= 1 else self.ks
        if isinstance(ks, (str, bytes)) or not isinstance(ks, (numbers.Real, Sequence)):
            raise InvalidInput(f"ks must be a real number >= 0 or one per lower level, got {self.ks!r}")
        if isinstance(ks, Sequence):
            object.__setattr__(self, "ks", tuple(_checks.number(gain, "ks", minimum=0.0) for gain in ks))
        else:
            object.__setattr__(self, "ks", _checks.number(ks, "ks", minimum=0.0))
        if isinstance(self.weighting, str) and self.weighting != "inertia":
            raise InvalidInput(
                "weighting must be None, 'inertia' or a symmetric positive definite array, "
                f"got {self.weighting!r}"
            )
        _checks.number(self.damping, "damping", minimum=0.0)
        rtol = _checks.number(self.rtol, "rtol", positive=True)
        if not rtol < 1.0:
            raise InvalidInput(f"rtol must lie in (0, 1), got {rtol}: at 1 or more no pivot ever counts")
        object.__setattr__(self, "limits", _limits(self.limits))

    def replace(self, **keywords: Unpack[OptionKeywords]) -> Options:
        """A copy with the given fields changed."""
        return dataclasses.replace(self, **keywords)

    @classmethod
    def build(cls, options: Options | None, keywords: OptionKeywords) -> Options:
        """``options`` (default: ``Options()``) with the keyword arguments laid over it."""
        _known(0, keywords)
        if options is None:
            return cls(**keywords)
        if not isinstance(options, Options):
            raise InvalidInput(f"options must be a redik.Options, got {type(options).__name__}")
        return options.replace(**keywords) if keywords else options


_FIELDS = tuple(field.name for field in dataclasses.fields(Options))


def _known(positional: int, keywords: Mapping[str, object]) -> None:
    """Raise unless the arguments name options: at most one positional per field, keywords among them."""
    unknown = sorted(set(keywords) - set(_FIELDS))
    if unknown:
        raise InvalidInput(
            f"unknown option {unknown[0]!r}; the options are {', '.join(_FIELDS)} (see redik.Options)"
        )
    if positional > len(_FIELDS):
        raise InvalidInput(
            f"Options takes at most {len(_FIELDS)} positional arguments ({', '.join(_FIELDS)}), "
            f"got {positional}"
        )


def _limits(value: object) -> bool | tuple[Limit, ...]:
    if isinstance(value, bool):
        return value
    if isinstance(value, Limit):
        return (value,)
    if isinstance(value, Sequence) and not isinstance(value, str):
        for position, limit in enumerate(value):
            if not isinstance(limit, Limit):
                raise InvalidInput(
                    f"limits[{position}] must be a redik Limit (PositionLimit, VelocityLimit...), "
                    f"got {type(limit).__name__}"
                )
        return tuple(value)
    raise InvalidInput(f"limits must be True, False or a list of redik Limits, got {value!r}")
