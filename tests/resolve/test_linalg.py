"""The decompositions under every step (Eigen's pivoted QR, compiled) against numpy's SVD."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from redik.resolve import linalg


@st.composite
def matrices(draw: st.DrawFn) -> np.ndarray:
    rows = draw(st.integers(0, 9))
    cols = draw(st.integers(0, 9))
    rank = draw(st.integers(0, min(rows, cols)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    scale = 10.0 ** draw(st.integers(-3, 3))
    return scale * rng.standard_normal((rows, rank)) @ rng.standard_normal((rank, cols))


def _reference(matrix: np.ndarray, b: np.ndarray, damping: float, tol: float) -> np.ndarray:
    if matrix.size == 0:
        return np.zeros(matrix.shape[1])
    left, values, right = np.linalg.svd(matrix, full_matrices=False)
    keep = values > tol
    return right[keep].T @ (values[keep] / (values[keep] ** 2 + damping**2) * (left[:, keep].T @ b))


@settings(max_examples=200, deadline=None)
@given(matrices(), st.sampled_from([0.0, 0.05, 1.0]))
def test_least_squares_is_the_damped_pseudoinverse_with_a_null_basis(
    matrix: np.ndarray, damping: float
) -> None:
    rng = np.random.default_rng(0)
    b = rng.standard_normal(matrix.shape[0])
    tol = 1e-10 * max(np.linalg.norm(matrix), 1e-300)
    x, null, rank = linalg.least_squares(matrix, b, damping, tol)
    assert rank == np.linalg.matrix_rank(matrix, tol=1e-8 * max(np.linalg.norm(matrix), 1e-300))
    np.testing.assert_allclose(
        x, _reference(matrix, b, damping, tol), atol=1e-8 * max(1.0, np.abs(x).max(initial=0.0))
    )
    assert null.shape == (matrix.shape[1], matrix.shape[1] - rank)
    np.testing.assert_allclose(null.T @ null, np.eye(null.shape[1]), atol=1e-12)
    if matrix.size:
        np.testing.assert_allclose(matrix @ null, 0.0, atol=1e-9 * np.abs(matrix).max())


@settings(max_examples=100, deadline=None)
@given(matrices())
def test_rank_revealing_qr_factorises_the_transpose(matrix: np.ndarray) -> None:
    tol = 1e-10 * max(np.linalg.norm(matrix), 1e-300)
    q, r, perm, rank = linalg.rank_revealing(matrix, tol)
    np.testing.assert_allclose(
        q @ r, matrix.T[:, perm], atol=1e-12 * max(1.0, np.abs(matrix).max(initial=0.0))
    )
    np.testing.assert_allclose(q.T @ q, np.eye(len(q)), atol=1e-12)
    diagonal = np.abs(np.diag(r))
    assert np.all(diagonal[:-1] >= diagonal[1:] - 1e-12 * max(1.0, diagonal.max(initial=0.0)))
    np.testing.assert_array_equal(np.tril(r, -1), 0.0)
    assert rank == int(np.sum(diagonal > tol)) and np.all(diagonal[:rank] > tol)


@pytest.mark.parametrize("shape", [(32, 32), (40, 56), (64, 48), (64, 64)])
@pytest.mark.parametrize("damping", [0.0, 0.05, 1e6])
def test_least_squares_of_the_larger_matrices(shape: tuple[int, int], damping: float) -> None:
    """The 64-joint chains' sizes: the same contract, and a damping whose square would be 1e12 times J's."""
    rng = np.random.default_rng(shape[0] * 100 + shape[1])
    rank = min(shape) - 3
    matrix = rng.standard_normal((shape[0], rank)) @ rng.standard_normal((rank, shape[1]))
    b = rng.standard_normal(shape[0])
    tol = 1e-10 * np.linalg.norm(matrix)
    x, null, found = linalg.least_squares(matrix, b, damping, tol)
    assert found == rank
    np.testing.assert_allclose(x, _reference(matrix, b, damping, tol), atol=1e-9 * max(1.0, np.abs(x).max()))
    assert null.shape == (shape[1], shape[1] - rank)
    np.testing.assert_allclose(null.T @ null, np.eye(null.shape[1]), atol=1e-12)
    np.testing.assert_allclose(matrix @ null, 0.0, atol=1e-9 * np.abs(matrix).max())
    q, r, perm, found = linalg.rank_revealing(matrix, tol)
    np.testing.assert_allclose(q @ r, matrix.T[:, perm], atol=1e-12 * np.abs(matrix).max())
    np.testing.assert_array_equal(np.tril(r, -1), 0.0)
    diagonal = np.abs(np.diag(r))
    assert np.all(diagonal[:-1] >= diagonal[1:] - 1e-9 * diagonal[0])
