"""Property-based tests of the three null-space methods (pure linear algebra).

Shapes cover l < D, l = D and l > D, rank-deficient primaries (singular
configurations, so D changes) and singular secondary Jacobians.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from redik.resolve import methods
from tests.conftest import resolved

NONE = np.zeros((0, 0))
CODES = methods.METHOD_CODES


@dataclass
class Case:
    primary: np.ndarray  # J_P (m, n)
    secondary: np.ndarray  # J_S (l, n)
    dp: np.ndarray
    ds: np.ndarray
    weighting: np.ndarray  # A (n, n) SPD


def _rank_limited(rng: np.random.Generator, rows: int, cols: int, rank: int) -> np.ndarray:
    return rng.standard_normal((rows, rank)) @ rng.standard_normal((rank, cols))


@st.composite
def cases(draw: st.DrawFn) -> Case:
    n = draw(st.integers(2, 9))
    m = draw(st.integers(1, n - 1))
    rows = draw(st.integers(1, n + 2))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    primary_rank = draw(st.integers(1, m))  # < m: a singular configuration
    secondary_rank = draw(st.integers(1, min(rows, n)))  # < min(l, n): a singular J_S
    basis = rng.standard_normal((n, n))
    return Case(
        primary=_rank_limited(rng, m, n, primary_rank),
        secondary=_rank_limited(rng, rows, n, secondary_rank),
        dp=rng.standard_normal(m),
        ds=rng.standard_normal(rows),
        weighting=basis @ basis.T + 0.1 * np.eye(n),
    )


def _resolve(case: Case, method: str, weighted: bool, dp: np.ndarray | None = None) -> np.ndarray:
    jacobians = np.vstack([case.primary, case.secondary])
    wanted = np.concatenate([case.dp if dp is None else dp, case.ds])
    dims = np.array([case.primary.shape[0], case.secondary.shape[0]])
    weighting = case.weighting if weighted else NONE
    step = resolved(jacobians, wanted, dims, CODES[method], weighting)
    assert np.isfinite(step.step_norm)
    return step.increments[1:]


def _null_basis(matrix: np.ndarray) -> np.ndarray:
    _, values, vt = np.linalg.svd(matrix)
    rank = int(np.sum(values > methods.RTOL * np.linalg.norm(matrix)))
    return vt[rank:].T


@settings(max_examples=150, deadline=None)
@given(cases(), st.booleans())
def test_null_projector_is_idempotent_and_annihilated_by_primary(case: Case, weighted: bool) -> None:
    weighting = case.weighting if weighted else NONE
    pseudoinverse, null, projector = methods.primary_decomposition(case.primary, weighting, 0.0, methods.RTOL)
    scale = max(1.0, np.abs(projector).max())
    np.testing.assert_allclose(projector @ projector, projector, atol=1e-9 * scale)
    np.testing.assert_allclose(case.primary @ projector, 0.0, atol=1e-9 * scale * np.abs(case.primary).max())
    np.testing.assert_allclose(null.T @ null, np.eye(null.shape[1]), atol=1e-12)
    # eq. (12): N_PA = I - J_PA^+ J_P
    np.testing.assert_allclose(
        projector, np.eye(len(projector)) - pseudoinverse @ case.primary, atol=1e-8 * scale
    )
    # eq. (13): D = n - rank(J_P), independent of A
    assert null.shape[1] == case.primary.shape[1] - np.linalg.matrix_rank(case.primary)


@settings(max_examples=100, deadline=None)
@given(cases())
def test_weighted_pseudoinverse_is_eq_3_at_full_rank(case: Case) -> None:
    primary = np.random.default_rng(0).standard_normal(case.primary.shape)  # full row rank
    inverse = np.linalg.inv(case.weighting)
    expected = inverse @ primary.T @ np.linalg.inv(primary @ inverse @ primary.T)
    pseudoinverse, _, _ = methods.primary_decomposition(primary, case.weighting, 0.0, methods.RTOL)
    np.testing.assert_allclose(pseudoinverse, expected, atol=1e-8 * max(1.0, np.abs(expected).max()))


@settings(max_examples=150, deadline=None)
@given(cases(), st.sampled_from(methods.METHODS), st.booleans())
def test_secondary_increment_is_in_the_primary_null_space(case: Case, method: str, weighted: bool) -> None:
    increments = _resolve(case, method, weighted)
    scale = max(1.0, np.abs(increments).max()) * max(1.0, np.abs(case.primary).max())
    np.testing.assert_allclose(case.primary @ increments[1], 0.0, atol=1e-9 * scale)


@settings(max_examples=150, deadline=None)
@given(cases())
def test_best_projection_attains_the_smallest_linearised_secondary_residual(case: Case) -> None:
    null = _null_basis(case.primary)
    # A singular value of J_S Z near the rank tolerance is rank 1 to a pivoted QR and rank 2 to an
    # SVD, or the other way round: the claim is about problems whose rank is not in doubt.
    values = np.linalg.svd(case.secondary @ null, compute_uv=False)
    scale = np.linalg.norm(case.secondary)
    assume(not np.any((values > 1e-3 * methods.RTOL * scale) & (values < 1e3 * methods.RTOL * scale)))
    increments = _resolve(case, "best", weighted=True)
    dq_primary = increments[0]
    # The best any null-space motion can do, by an independent least squares.
    remaining = case.ds - case.secondary @ dq_primary
    gamma = np.linalg.lstsq(case.secondary @ null, remaining, rcond=None)[0]
    optimum = np.linalg.norm(remaining - case.secondary @ null @ gamma)
    best = np.linalg.norm(remaining - case.secondary @ increments[1])
    assert best <= optimum + 1e-8 * max(1.0, np.linalg.norm(remaining))
    for other in ("gradient", "priority"):
        rival = _resolve(case, other, weighted=True)
        assert np.allclose(rival[0], dq_primary)
        rival_residual = np.linalg.norm(remaining - case.secondary @ rival[1])
        assert best <= rival_residual + 1e-8 * max(1.0, np.linalg.norm(remaining))


@settings(max_examples=150, deadline=None)
@given(cases())
def test_best_projection_does_not_depend_on_the_weighting(case: Case) -> None:
    """Eq. (26): the secondary part is the same for A and for I."""
    zero = np.zeros_like(case.dp)
    weighted = _resolve(case, "best", weighted=True, dp=zero)[1]
    plain = _resolve(case, "best", weighted=False, dp=zero)[1]
    np.testing.assert_allclose(weighted, plain, atol=1e-9 * max(1.0, np.abs(plain).max()))
    # With a primary motion, what the secondary attains along the ellipsoid's
    # axes, U U^T J_S dq = U U^T ds, is still independent of A.
    null = _null_basis(case.primary)
    left, values, _ = np.linalg.svd(case.secondary @ null, full_matrices=False)
    axes = left[:, values > methods.RTOL * np.linalg.norm(case.secondary)]
    for flag in (True, False):
        total = _resolve(case, "best", weighted=flag).sum(axis=0)
        np.testing.assert_allclose(
            axes.T @ case.secondary @ total, axes.T @ case.ds, atol=1e-8 * max(1.0, np.abs(total).max())
        )


def test_with_a_primary_motion_the_best_increments_depend_on_the_weighting() -> None:
    """What eq. (26) does not make independent of A: dq_N once kp > 0, and dq when J_S Z is not injective."""
    rng = np.random.default_rng(11)
    basis = rng.standard_normal((5, 5))
    case = Case(
        primary=rng.standard_normal((2, 5)),
        secondary=rng.standard_normal((1, 5)),  # l = 1 < D = 3: J_S Z is not injective
        dp=rng.standard_normal(2),
        ds=rng.standard_normal(1),
        weighting=basis @ basis.T + 0.1 * np.eye(5),
    )
    weighted, plain = _resolve(case, "best", weighted=True), _resolve(case, "best", weighted=False)
    # Changes of a few per cent, twelve orders of magnitude above rounding.
    assert np.linalg.norm(weighted[1] - plain[1]) > 0.01 * np.linalg.norm(plain[1])
    assert np.linalg.norm(weighted.sum(axis=0) - plain.sum(axis=0)) > 0.01 * np.linalg.norm(plain.sum(axis=0))
    # ... while what the secondary attains stays: here U U^T = I (l = 1), so J_S dq = ds exactly.
    for increments in (weighted, plain):
        np.testing.assert_allclose(case.secondary @ increments.sum(axis=0), case.ds, atol=1e-10)


@settings(max_examples=100, deadline=None)
@given(cases())
def test_task_priority_coincides_with_best_projection_without_weighting(case: Case) -> None:
    best = _resolve(case, "best", weighted=False)
    priority = _resolve(case, "priority", weighted=False)
    np.testing.assert_allclose(priority, best, atol=1e-8 * max(1.0, np.abs(best).max()))


def test_task_priority_differs_from_best_when_weighted_and_the_secondary_is_scalar() -> None:
    """l = 1 < D with A != I: eq. (16) returns an A-distorted, longer increment."""
    rng = np.random.default_rng(4)
    basis = rng.standard_normal((5, 5))
    case = Case(
        primary=rng.standard_normal((2, 5)),
        secondary=rng.standard_normal((1, 5)),
        dp=np.zeros(2),
        ds=np.ones(1),
        weighting=basis @ basis.T + 0.1 * np.eye(5),
    )
    best = _resolve(case, "best", weighted=True)[1]
    priority = _resolve(case, "priority", weighted=True)[1]
    # Same image in the secondary space ...
    np.testing.assert_allclose(case.secondary @ best, case.secondary @ priority, atol=1e-10)
    # ... but best projection is the shortest increment that attains it.
    assert np.linalg.norm(best) < np.linalg.norm(priority) - 1e-6


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(3, 8))
def test_best_projection_reduces_to_the_paper_formula_for_square_invertible_j_s(seed: int, n: int) -> None:
    """With J_S invertible, eq. (24): dq_N = J_S^-1 U U^T (ds - ds_P)."""
    rng = np.random.default_rng(seed)
    case = Case(
        primary=rng.standard_normal((n - 2, n)),
        secondary=rng.standard_normal((n, n)) + 3 * np.eye(n),
        dp=rng.standard_normal(n - 2),
        ds=rng.standard_normal(n),
        weighting=np.eye(n),
    )
    increments = _resolve(case, "best", weighted=False)
    null = _null_basis(case.primary)
    left, _, _ = np.linalg.svd(case.secondary @ null, full_matrices=False)
    remaining = case.ds - case.secondary @ increments[0]
    paper = np.linalg.solve(case.secondary, left @ left.T @ remaining)
    np.testing.assert_allclose(increments[1], paper, atol=1e-8 * max(1.0, np.abs(paper).max()))


def test_gradient_projection_is_eq_28() -> None:
    rng = np.random.default_rng(5)
    case = Case(
        primary=rng.standard_normal((2, 4)),
        secondary=rng.standard_normal((4, 4)),
        dp=rng.standard_normal(2),
        ds=rng.standard_normal(4),
        weighting=np.eye(4),
    )
    increments = _resolve(case, "gradient", weighted=False)
    projector = np.eye(4) - np.linalg.pinv(case.primary) @ case.primary
    np.testing.assert_allclose(increments[0], np.linalg.pinv(case.primary) @ case.dp, atol=1e-12)
    np.testing.assert_allclose(
        increments[1], projector @ np.linalg.solve(case.secondary, case.ds), atol=1e-10
    )


@pytest.mark.parametrize("method", methods.METHODS)
def test_singular_and_empty_levels_stay_finite(method: str) -> None:
    """Zero Jacobians, a fully constrained primary and no redundancy at all."""
    jacobians = np.vstack([np.zeros((2, 4)), np.eye(4), np.ones((1, 4))])
    wanted = np.array([1.0, -1.0, 1.0, 2.0, 3.0, 4.0, 5.0])
    step = resolved(jacobians, wanted, np.array([2, 4, 1]), CODES[method])
    increments, ranks, nullities, finite = (
        step.increments[1:],
        step.ranks,
        step.nullities,
        np.isfinite(step.step_norm),
    )
    assert finite
    assert list(ranks) == [0, 4, 0]
    assert list(nullities) == [4, 0, 0]
    np.testing.assert_allclose(increments[0], 0.0)
    np.testing.assert_allclose(increments[2], 0.0)


def test_damping_bounds_the_step_at_a_singularity() -> None:
    primary = np.array([[1.0, 0.0, 0.0], [0.0, 1e-9, 0.0]])
    wanted = np.array([0.0, 1.0])
    undamped = resolved(primary, wanted, np.array([2]), 0).increments[1:]
    damped = resolved(primary, wanted, np.array([2]), 0, damping=0.1).increments[1:]
    assert np.linalg.norm(undamped) > 1e8
    assert np.linalg.norm(damped) < 1e-6
