"""The secondary manipulability ellipsoid of Section 3 (Fig. 1)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from . import methods
from .tasks.base import Task
from .weighting import Weighting, WeightingLike


@dataclass(frozen=True)
class Ellipsoid:
    """The secondary task increments reachable by unit null-space motions.

    ``{J_S dq_N : J_P dq_N = 0, dq_N^T A dq_N <= 1}`` is an ellipsoid in the
    secondary task space whose principal axes ``u_A1 .. u_AD`` are the left
    singular vectors of ``J_S Z_A`` (``Z_A`` an A-orthonormal basis of the
    null space of J_P), with the singular values as lengths. Its span, and so
    the best projection ``U U^T``, does not depend on A (eq. (26)).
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
    primary: Task,
    secondary: Task,
    q: ArrayLike,
    weighting: WeightingLike = None,
    rtol: float = methods.RTOL,
) -> Ellipsoid:
    """The secondary manipulability ellipsoid of ``secondary`` under ``primary`` at q."""
    robot = primary.robot
    kinematics = robot.kinematics(q)
    primary_jacobian = np.ascontiguousarray(primary.evaluate(kinematics).jacobian)
    secondary_jacobian = np.array(secondary.evaluate(kinematics).jacobian)
    matrix, weighted = Weighting(weighting, robot).at(kinematics)
    _, null, _ = methods.primary_decomposition(primary_jacobian, matrix, weighted, 0.0, rtol)
    if weighted and null.shape[1]:
        # Z L^-T is A-orthonormal when L L^T = Z^T A Z.
        lower = np.linalg.cholesky(null.T @ matrix @ null)
        null = np.linalg.solve(lower, null.T).T
    tol = rtol * np.linalg.norm(secondary_jacobian)
    axes, lengths = _principal_axes(secondary_jacobian @ null, tol)
    full_axes, full_lengths = _principal_axes(secondary_jacobian, tol)
    return Ellipsoid(axes, lengths, int(null.shape[1]), full_axes, full_lengths)


def _principal_axes(matrix: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    if matrix.size == 0:
        return np.zeros((matrix.shape[0], 0)), np.zeros(0)
    left, values, _ = np.linalg.svd(matrix, full_matrices=False)
    keep = values > tol
    return left[:, keep], values[keep]
