"""Redundancy resolution: matrices in, increments out (redik.resolve)."""

from collections.abc import Sequence
from typing import Annotated

import numpy
from numpy.typing import NDArray


BEST: int = 0

GRADIENT: int = 1

PRIORITY: int = 2

class Resolution:
    """What stays the same from one step of a stack to the next."""

    def __init__(self, dims: Sequence[int], weights: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], gains: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], method: int, damping: float = 0.0, rtol: float = 1e-10) -> None:
        """
        dims (k,) rows of each level; weights (L,) the diagonals of the W; gains (k,) kp then ks; the method code; damping lambda of every pseudoinverse; the relative rank tolerance.
        """

    @property
    def dims(self) -> list[int]: ...

    @property
    def weights(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @property
    def gains(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @property
    def method(self) -> int: ...

    @property
    def damping(self) -> float: ...

    @property
    def rtol(self) -> float: ...

    @property
    def weighting(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
        """The weighting A (nv, nv) of the step, or (0, 0) for A = I."""

    @weighting.setter
    def weighting(self, arg: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], /) -> None: ...

class Box:
    """The joint increments lower <= dq <= upper (nv,) that the limits allow."""

    def __init__(self, lower: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], upper: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]) -> None: ...

    @property
    def lower(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @property
    def upper(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

class Rows:
    """Inequality rows matrix @ dq >= bounds on a step."""

    def __init__(self, matrix: Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], bounds: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]) -> None: ...

    @property
    def matrix(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]: ...

    @property
    def bounds(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

class Resolved:
    """One step: the increment of every level and how each fared."""

    @property
    def increments(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
        """(k + 1, nv) the total increment, then each level's."""

    @property
    def residual_norms(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """(k,) |r| of each level."""

    @property
    def costs(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """(k,) 1/2 r^T W r of each level."""

    @property
    def ranks(self) -> Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C')]:
        """(k,) each level's rank in the null space of the levels above."""

    @property
    def nullities(self) -> Annotated[NDArray[numpy.int32], dict(shape=(None,), order='C')]:
        """(k,) the redundancy left after each level (D first)."""

    @property
    def stationarity(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """(k,) each level's projected gradient |Z^T J^T W s|."""

    @property
    def saturated(self) -> Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C')]:
        """(nv,) the joints fixed at a bound of the box."""

    @property
    def active(self) -> Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C')]:
        """(r,) the rows met as equalities."""

    @property
    def step_norm(self) -> float:
        """|dq|, NaN when the step is not finite."""

    @property
    def bad_row(self) -> int:
        """The first input row holding NaN or inf, or -1."""

    @property
    def conflict(self) -> bool:
        """The rows and the box could not both hold: the step was shortened."""

    @property
    def row_scale(self) -> float:
        """The fraction of the step that a conflict left."""

def resolve(resolution: Resolution, jacobians: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], residuals: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], box: Box | None = None, rows: Rows | None = None, feedforward: Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')] | None = None) -> Resolved:
    """
    Resolve one configuration's stack: jacobians (L, nv) and residuals (L,) of the levels, the box and rows of the limits, and the feed-forward term (L,) of a tracking law. The primary wants dp = -kp r_P + f_P, each lower level ds = -ks W s + f.
    """

def rank_revealing(m: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], tol: float) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], list[int], int]:
    """
    Rank-revealing QR of m.T (c, r): m.T[:, perm] = Q R; returns Q, R, perm and the rank.
    """

def least_squares(m: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], b: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], damping: float, tol: float) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], int]:
    """
    Minimum-norm damped least squares of m x = b: x (c,), a null basis (c, c - rank) and the rank.
    """

def cholesky_solve(a: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], b: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)]) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
    """
    a x = b for a symmetric positive definite; NaN where a is not numerically so.
    """

def null_projector(null: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], weighting: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)]) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
    """
    The null-space projector N_PA of eq. (12), from an orthonormal basis null (n, D) of the null space of J_P. Without weighting ((0, 0): A = I) N = Z Z^T; with A (n, n) it is the oblique projector N_PA = I - J_PA^+ J_P = Z (Z^T A Z)^-1 Z^T A: same range, kernel A^-1 range(J_P^T).
    """

def weighted_pseudoinverse(jacobian: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], wanted: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], weighting: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], damping: float, tol: float) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], int]:
    """
    The primary increment dq_P = J_PA^+ dp of eqs. (3) and (9): jacobian (m, n) is J_P, wanted (m,) dp. Returns dq_P (n,), an orthonormal basis Z (n, D) of the null space of J_P and its rank. The weighted solution is the A-shortest increment with the image of the minimum-norm one: that one minus its A-projection on the null space, dq_P = (I - N_PA) J_P^+ dp.
    """

def best_projection(jacobian: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], null: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], wanted: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], damping: float, tol: float) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], int]:
    """
    Best projection of a wanted increment into the null space, eqs. (24), (25) and (29): jacobian (l, n) is J_S, null (n, D) an orthonormal basis of the null space of the levels above, wanted (l,) is ds - ds_P. Returns dq_N = Z (J_S Z)^+ wanted (n,), the basis Z' of what is left of the null space for the levels below, and rank(J_S Z).
    """

def gradient_projection(jacobian: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], projector: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], wanted: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], damping: float, tol: float) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
    """
    Gradient projection, eq. (28): dq_N = N_PA J_S^+ ds, jacobian (l, n) J_S, projector (n, n) N_PA, wanted (l,) ds: mapped to joint space first and projected afterwards.
    """

def task_priority(jacobian: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], projector: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], wanted: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], damping: float, tol: float) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
    """
    Task priority, eq. (16), computed literally: dq_N = N_PA (J_S N_PA)^+ wanted, jacobian (l, n) J_S, projector (n, n) N_PA, wanted (l,) ds - J_S dq_P.
    """

def reduce_null(jacobian: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], null: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], tol: float) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], int]:
    """
    The null space left below a level: a basis of {Z x : J Z x = 0} and rank(J Z), what best_projection returns beside its increment, for the two methods that do not factor J Z themselves.
    """

def primary_decomposition(jacobian: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], weighting: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], damping: float, rtol: float) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]]:
    """
    J_PA^+ (n, m), an orthonormal null basis Z (n, D) and N_PA (n, n) of a primary Jacobian: the three matrices the paper builds on, column by column from weighted_pseudoinverse; for analysis, not the step.
    """

def most_critical(total: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], saturated: Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C')], box: Box) -> tuple[int, float]:
    """
    The SNS choice: the free joint whose increment overshoots its bound the most, and that bound; (-1, 0).
    """

def damped_step(jacobian: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)], residual: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], damping: float, box: Box) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
    """
    The Levenberg-Marquardt step of one task, argmin |J dq + r|^2 + damping^2 |dq|^2, saturated at the box.
    """
