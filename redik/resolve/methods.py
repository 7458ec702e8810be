r"""Redundancy resolution: matrices in, joint increments out.

This module is pure linear algebra (no Pinocchio), one function per equation. A *level* is a task
Jacobian ``J`` (l, n) with a wanted task increment ``d`` (l,). Level 0 is the
primary task, met through the weighted pseudoinverse, eq. (3):

.. math:: dq_P = J_{PA}^+ dp, \qquad J_{PA}^+ = A^{-1} J_P^T (J_P A^{-1} J_P^T)^{-1}.

Every later level moves only in the null space of all the levels above it.
Three ways to do that are implemented side by side:

``"best"`` -- the paper's best projection, eqs. (24)/(25)/(29).
    The paper writes ``dq_N = J_S^+ U U^T (ds - ds_P)``, where the columns of
    ``U`` are the principal axes of the secondary manipulability ellipsoid.
    That vector lies in the null space of ``J_P`` only when ``J_S`` is square
    and invertible. redik uses the form that is exact for every shape and
    rank: with ``Z`` an orthonormal basis of the null space,

    .. math:: dq_N = Z (J_S Z)^+ (ds - J_S dq_P).

    Its image is ``J_S dq_N = U U^T (ds - ds_P)`` because ``(J_S Z)(J_S Z)^+``
    is the orthogonal projector onto the range of ``J_S Z``, which is the span
    of ``u_A1 .. u_AD``. It is the shortest such increment, and it reduces
    to the paper's formula when ``J_S`` is invertible. What eq. (26) makes
    independent of the weighting ``A``, exactly: the projector ``U U^T``;
    the secondary increment at kp = 0, ``Z (J_S Z)^+ ds``; and, for any kp,
    what the secondary attains along the ellipsoid's axes,
    ``U U^T J_S dq = U U^T ds``. With kp > 0, ``dq_N`` itself changes with
    ``A``, because ``ds_P = J_S dq_P`` does; and where ``J_S Z`` is not
    injective the total ``dq`` changes too (tests/test_methods.py). The
    projector needs *a* basis of that range, not its eigenvectors, so the
    eigenvector computation the paper calls its "major criticism" is replaced
    by one small QR.
``"gradient"`` -- standard gradient projection, eq. (28).
    ``dq_N = N_PA J_S^+ ds``: the wanted increment is mapped to joint space
    first and projected afterwards, which may distort it.
``"priority"`` -- task priority, eq. (16).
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

import numpy as np

from .. import _native
from ..errors import InvalidInput

Method = Literal["priority", "best", "gradient"]
"""A null-space method: task priority (eq. (16)), best projection (eqs. (25)/(29)), gradient (eq. (28))."""

#: Names accepted by ``method=``, in the order the paper introduces them.
METHODS: tuple[Method, ...] = get_args(Method)
BEST = 0
GRADIENT = 1
PRIORITY = 2
#: The integer code of each method inside the compiled kernels.
METHOD_CODES: dict[str, int] = {"best": BEST, "gradient": GRADIENT, "priority": PRIORITY}

#: Relative rank tolerance: pivots at most ``RTOL * ||J||_F`` count as zero.
RTOL: float = 1e-10


def method_code(name: object) -> int:
    """The kernel code of a method named ``"best"``, ``"gradient"`` or ``"priority"``."""
    if not isinstance(name, str) or name not in METHOD_CODES:
        options = ", ".join(repr(m) for m in METHODS)
        raise InvalidInput(f"method must be one of {options}; got {name!r}")
    return METHOD_CODES[name]


def null_projector(null: np.ndarray, weighting: np.ndarray, weighted: bool) -> np.ndarray:
    r"""The null-space projector ``N_PA`` of eq. (12), from a null-space basis.

    ``null`` (n, D) is an orthonormal basis of the null space of ``J_P``.
    Without weighting ``N = Z Z^T``. With ``A`` (n, n) it is the oblique
    projector ``N_PA = I - J_PA^+ J_P = Z (Z^T A Z)^{-1} Z^T A``: same range,
    kernel ``A^{-1} range(J_P^T)``.
    """
    return _native.null_projector(null, weighting, weighted)


def weighted_pseudoinverse(
    jacobian: np.ndarray,
    wanted: np.ndarray,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    tol: float,
) -> tuple[np.ndarray, np.ndarray, int]:
    r"""The primary increment ``dq_P = J_PA^+ dp`` of eqs. (3) and (9).

    ``jacobian`` (m, n) is ``J_P`` and ``wanted`` (m,) is ``dp``. Returns
    ``dq_P`` (n,), an orthonormal basis ``Z`` (n, D) of the null space of
    ``J_P`` and its rank. The weighted pseudoinverse solution is the
    ``A``-shortest increment with the image of the minimum-norm one, so it is
    that one minus its ``A``-projection on the null space: ``dq_P = (I - N_PA) J_P^+ dp``.
    """
    return _native.weighted_pseudoinverse(jacobian, wanted, weighting, weighted, damping, tol)


def best_projection(
    jacobian: np.ndarray, null: np.ndarray, wanted: np.ndarray, damping: float, tol: float
) -> tuple[np.ndarray, np.ndarray, int]:
    r"""Best projection of a wanted increment into the null space, eqs. (24), (25) and (29).

    ``jacobian`` (l, n) is ``J_S``, ``null`` (n, D) an orthonormal basis of the
    null space of the levels above, ``wanted`` (l,) is ``ds - ds_P``. Returns
    ``dq_N = Z (J_S Z)^+ wanted`` (n,), the basis ``Z'`` of what is left of
    the null space for the levels below, and ``rank(J_S Z)``.
    """
    return _native.best_projection(jacobian, null, wanted, damping, tol)


def gradient_projection(
    jacobian: np.ndarray,
    projector: np.ndarray,
    wanted: np.ndarray,
    damping: float,
    tol: float,
) -> np.ndarray:
    r"""Gradient projection, eq. (28): ``dq_N = N_PA J_S^+ ds``.

    ``jacobian`` (l, n) is ``J_S``, ``projector`` (n, n) is ``N_PA`` (see
    :func:`null_projector`) and ``wanted`` (l,) is ``ds``, mapped to joint
    space first and projected afterwards.
    """
    return _native.gradient_projection(jacobian, projector, wanted, damping, tol)


def task_priority(
    jacobian: np.ndarray,
    projector: np.ndarray,
    wanted: np.ndarray,
    damping: float,
    tol: float,
) -> np.ndarray:
    r"""Task priority, eq. (16): ``dq_N = N_PA (J_S N_PA)^+ (ds - J_S dq_P)``, computed literally.

    ``jacobian`` (l, n) is ``J_S``, ``projector`` (n, n) is ``N_PA`` and
    ``wanted`` (l,) is ``ds - J_S dq_P``.
    """
    return _native.task_priority(jacobian, projector, wanted, damping, tol)


def reduce_null(jacobian: np.ndarray, null: np.ndarray, tol: float) -> tuple[np.ndarray, int]:
    """The null space left below a level: a basis of ``{Z x : J Z x = 0}`` and ``rank(J Z)``.

    What :func:`best_projection` returns beside its increment, for the two
    methods that do not factor ``J Z`` themselves.
    """
    return _native.reduce_null(jacobian, null, tol)


def resolve(
    jacobians: np.ndarray,
    wanted: np.ndarray,
    dims: np.ndarray,
    method: int,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    rtol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]:
    """Joint increment of each level of a priority stack.

    ``jacobians`` (L, n) stacks the level Jacobians, ``wanted`` (L,) their
    wanted increments (dp, ds, ...), ``dims`` (k,) the level sizes. Level 0
    goes through :func:`weighted_pseudoinverse`, every later one through
    ``method`` in the null space of the levels above. Returns
    ``increments`` (k, n); ``ranks`` (k,), the rank of each level's Jacobian
    restricted to the null space of the levels above (the dimension of what
    that level can reach, whatever the method); ``nullities`` (k,), the
    redundancy left after each level, ``nullities[0]`` being D of eq. (13);
    and whether every increment is finite.
    """
    return _native.resolve(jacobians, wanted, dims, method, weighting, weighted, damping, rtol)


def primary_decomposition(
    jacobian: np.ndarray, weighting: np.ndarray, weighted: bool, damping: float, rtol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``J_PA^+`` (n, m), an orthonormal null basis ``Z`` (n, D) and ``N_PA`` (n, n).

    The three matrices the paper builds on, column by column from
    :func:`weighted_pseudoinverse`; for analysis and tests, not the step.
    """
    return _native.primary_decomposition(jacobian, weighting, weighted, damping, rtol)
