r"""Redundancy resolution: matrices in, joint increments out.

This module is pure linear algebra (no Pinocchio), one function per equation. A *level* is a task
Jacobian ``J`` (l, n) with a wanted task increment ``d`` (l,). Level 0 is the
primary task, met through the weighted pseudoinverse, eq. (3):

$$
dq_P = J_{PA}^+ dp, \qquad J_{PA}^+ = A^{-1} J_P^T (J_P A^{-1} J_P^T)^{-1}.
$$

Every later level moves only in the null space of all the levels above it.
Three ways to do that are implemented side by side:

- ``"best"``: the paper's best projection, eqs. (24)/(25)/(29).

    The paper writes ``dq_N = J_S^+ U U^T (ds - ds_P)``, where the columns of
    ``U`` are the principal axes of the secondary manipulability ellipsoid.
    That vector lies in the null space of ``J_P`` only when ``J_S`` is square
    and invertible. redik uses the form that is exact for every shape and
    rank: with ``Z`` an orthonormal basis of the null space,

    $$
    dq_N = Z (J_S Z)^+ (ds - J_S dq_P).
    $$

    Its image is ``J_S dq_N = U U^T (ds - ds_P)`` because ``(J_S Z)(J_S Z)^+``
    is the orthogonal projector onto the range of ``J_S Z``, which is the span
    of ``u_A1 .. u_AD``. It is the shortest such increment, and it reduces
    to the paper's formula when ``J_S`` is invertible. What eq. (26) makes
    independent of the weighting ``A``, exactly: the projector ``U U^T``;
    the secondary increment at kp = 0, ``Z (J_S Z)^+ ds``; and, for any kp,
    what the secondary attains along the ellipsoid's axes,
    ``U U^T J_S dq = U U^T ds``. With kp > 0, ``dq_N`` itself changes with
    ``A``, because ``ds_P = J_S dq_P`` does; and where ``J_S Z`` is not
    injective the total ``dq`` changes too (tests/resolve/test_methods.py). The
    projector needs *a* basis of that range, not its eigenvectors, so the
    eigenvector computation the paper calls its "major criticism" is replaced
    by one small QR.

- ``"gradient"``: standard gradient projection, eq. (28).

    ``dq_N = N_PA J_S^+ ds``: the wanted increment is mapped to joint space
    first and projected afterwards, which may distort it.

- ``"priority"``: task priority, eq. (16).

    ``dq_N = N_PA (J_S N_PA)^+ (ds - J_S dq_P)``, computed literally.

With ``A = I`` task priority and best projection are the same formula; for
any ``A`` they coincide whenever ``J_S Z`` has full column rank. They differ
only when ``A != I`` and the lower level cannot use all the redundancy (for
example a scalar cost, l = 1 < D): task priority then returns the
``A``-distorted increment, best projection the shortest one.

Typos of the printed paper, corrected here: eqs. (25) and (29) subtract
``J_PA^+ dp`` (a joint-space vector) from a secondary-space vector; the
dimensionally right term is ``ds_P = J_S dq_P``, eq. (15). Eq. (12) prints
``J_PA`` where ``J_P`` is meant: ``N_PA = I - J_PA^+ J_P``.

Rank decisions use the column-pivoted QR of each level's matrix: a pivot
``|R_ii| <= rtol * ||J||_F`` counts as zero, so the redundancy
``D = n - rank(J_P)`` (eq. (13)) follows the configuration through
singularities and no increment is ever infinite. ``damping`` (lambda) turns
every pseudoinverse into damped least squares,
``argmin |J x - d|^2 + lambda^2 |x|^2``.
"""

from __future__ import annotations

from typing import Literal, get_args

from .._native.resolve import (
    BEST,
    GRADIENT,
    PRIORITY,
    best_projection,
    gradient_projection,
    null_projector,
    primary_decomposition,
    reduce_null,
    task_priority,
    weighted_pseudoinverse,
)
from ..errors import InvalidInput

__all__ = [
    "BEST",
    "GRADIENT",
    "METHODS",
    "METHOD_CODES",
    "PRIORITY",
    "RTOL",
    "Method",
    "best_projection",
    "gradient_projection",
    "method_code",
    "null_projector",
    "primary_decomposition",
    "reduce_null",
    "task_priority",
    "weighted_pseudoinverse",
]

Method = Literal["priority", "best", "gradient"]
"""A null-space method: task priority (eq. (16)), best projection (eqs. (25)/(29)), gradient (eq. (28))."""

#: Names accepted by ``method=``, in the order the paper introduces them.
METHODS: tuple[Method, ...] = get_args(Method)
#: The integer code of each method inside the compiled core.
METHOD_CODES: dict[str, int] = {"best": BEST, "gradient": GRADIENT, "priority": PRIORITY}

#: Relative rank tolerance: pivots at most ``RTOL * ||J||_F`` count as zero.
RTOL: float = 1e-10


def method_code(name: object) -> int:
    """The compiled core's code of a method named ``"best"``, ``"gradient"`` or ``"priority"``."""
    if not isinstance(name, str) or name not in METHOD_CODES:
        options = ", ".join(repr(m) for m in METHODS)
        raise InvalidInput(f"method must be one of {options}; got {name!r}")
    return METHOD_CODES[name]
