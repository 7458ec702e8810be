"""The secondary manipulability ellipsoid of Section 3 (Fig. 1)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from .errors import InvalidInput
from .resolve import methods
from .solvers.calls import stack_arguments
from .solvers.stack import Stack
from .solvers.weighting import WeightingLike
from .tasks.base import Task


@dataclass(frozen=True)
class Ellipsoid:
    """The secondary task increments reachable by null-space motions, Section 3.

    The unit sphere ``dq_S^T dq_S = 1`` of joint increments, projected by
    ``N_PA`` into the null space of J_P, maps under ``J_S`` onto an ellipsoid
    in the secondary task space: its principal axes ``u_A1 .. u_AD`` are the
    eigenvectors of ``J_S N_PA (J_S N_PA)^T`` and its lengths the singular
    values of ``J_S N_PA``. With A = I it is the image of unit null-space
    motions. The lengths depend on A; the span, and with it the best
    projection ``U U^T``, does not (eq. (26)).
    """

    axes: np.ndarray
    """(l, k) orthonormal principal axes u_A1 .. u_Ak, longest first; k = rank(J_S N_PA)."""
    lengths: np.ndarray
    """(k,) semi-axis lengths."""
    redundancy: int
    """D = n - rank(J_P); k = D whenever J_S is injective on the null space."""
    full_axes: np.ndarray
    """(l, r) principal axes of the full manipulability ellipsoid of J_S (eigenvectors of J_S J_S^T)."""
    full_lengths: np.ndarray
    """(r,) its semi-axis lengths, the singular values of J_S."""

    @property
    def projector(self) -> np.ndarray:
        """(l, l) the orthogonal projector U U^T onto the reachable secondary space."""
        return self.axes @ self.axes.T


def secondary_ellipsoid(
    primary: Task | Sequence[Task],
    secondary: Task | ArrayLike | None = None,
    q: ArrayLike | None = None,
    weighting: WeightingLike = None,
    rtol: float = methods.RTOL,
) -> Ellipsoid:
    """The secondary manipulability ellipsoid of ``secondary`` under ``primary`` at q.

    ``secondary_ellipsoid(P, S, q)`` or ``secondary_ellipsoid([P, S], q)``, the
    two forms of [`step`][redik.solvers.calls.step].
    """
    tasks, q = stack_arguments(primary, secondary, q)
    if len(tasks) != 2:
        raise InvalidInput(
            f"the secondary ellipsoid needs a primary and one secondary task, got {len(tasks)} task(s)"
        )
    # A Stack checks what a step would: the tasks' robot, the weighting, rtol.
    stack = Stack(tasks, weighting=weighting, rtol=rtol)
    kinematics = stack.robot.kinematics(q)
    primary_jacobian = tasks[0].evaluate(kinematics).jacobian
    secondary_jacobian = tasks[1].evaluate(kinematics).jacobian
    matrix, _ = stack.weighting.at(kinematics)
    _, null, projector = methods.primary_decomposition(primary_jacobian, matrix, 0.0, stack.rtol)
    tol = stack.rtol * np.linalg.norm(secondary_jacobian)
    axes, lengths = _principal_axes(secondary_jacobian @ projector, tol)
    full_axes, full_lengths = _principal_axes(secondary_jacobian, tol)
    return Ellipsoid(axes, lengths, int(null.shape[1]), full_axes, full_lengths)


def _principal_axes(matrix: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    if matrix.size == 0:
        return np.zeros((matrix.shape[0], 0)), np.zeros(0)
    left, values, _ = np.linalg.svd(matrix, full_matrices=False)
    keep = values > tol
    return left[:, keep], values[keep]
