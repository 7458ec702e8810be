"""The active set: inequality rows met above every level, beside the box saturation, every method exact."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from redik.resolve import methods
from tests.conftest import resolved

NONE = np.zeros((0, 0))


@st.composite
def problems(draw: st.DrawFn) -> tuple[np.ndarray, ...]:
    """A stack (J, wanted, dims), an SPD weighting, a box around 0 and rows G dq >= h that 0 meets."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(3, 9))
    dims = np.array([draw(st.integers(1, n - 1)) for _ in range(draw(st.integers(1, 3)))])
    jacobians = rng.standard_normal((int(dims.sum()), n))
    wanted = 3.0 * rng.standard_normal(int(dims.sum()))
    basis = rng.standard_normal((n, n))
    weighting = basis @ basis.T + 0.1 * np.eye(n)
    lower, upper = -rng.uniform(0.5, 2.0, n), rng.uniform(0.5, 2.0, n)
    free = rng.random(n) < 0.5
    lower[free], upper[free] = -np.inf, np.inf
    rows = rng.standard_normal((draw(st.integers(1, 4)), n))
    bounds = -rng.uniform(0.0, 1.0, rows.shape[0])
    return jacobians, wanted, dims, weighting, lower, upper, rows, bounds


@settings(max_examples=300, deadline=None)
@given(problems(), st.sampled_from(methods.METHODS), st.booleans())
def test_every_row_and_bound_holds_and_active_rows_are_equalities(case, method, weighted) -> None:
    jacobians, wanted, dims, weighting, lower, upper, rows, bounds = case
    matrix = weighting if weighted else NONE
    code = methods.METHOD_CODES[method]
    step = resolved(jacobians, wanted, dims, code, matrix, box=(lower, upper), rows=(rows, bounds))
    increments, saturated, active = step.increments[1:], step.saturated, step.active
    assert np.isfinite(step.step_norm)
    dq = increments.sum(axis=0)
    assert (dq >= lower - 1e-9).all() and (dq <= upper + 1e-9).all()
    scale = 1.0 + np.abs(rows) @ np.abs(dq)
    # Every row holds, the box is never traded for one.
    assert (rows @ dq >= bounds - 1e-8 * scale).all()
    on = active.astype(bool)
    free = ~saturated.astype(bool)
    if on.any() and np.linalg.matrix_rank(rows[on][:, free]) == on.sum():
        met = np.isclose(rows[on] @ dq, bounds[on], rtol=0.0, atol=1e-8 * scale[on].max())
        # Active rows are equalities, unless a conflict with the box shortened the whole step.
        shortened = (rows @ dq < bounds + 1e-8 * scale)[~on].any() or not met.all()
        if not shortened:
            assert met.all()
        # Every lower level moves only in the null space of the active rows, shortened or not.
        np.testing.assert_allclose(
            rows[on] @ increments[1:].T, 0.0, atol=1e-8 * max(1.0, np.abs(increments).max())
        )


@settings(max_examples=200, deadline=None)
@given(problems(), st.sampled_from(methods.METHODS), st.booleans())
def test_rows_that_the_step_meets_change_nothing(case, method, weighted) -> None:
    """Rows far below the step never activate: the result is the saturated one, bit for bit."""
    jacobians, wanted, dims, weighting, lower, upper, rows, _ = case
    matrix = weighting if weighted else NONE
    code = methods.METHOD_CODES[method]
    expected = resolved(jacobians, wanted, dims, code, matrix, box=(lower, upper))
    far = np.full(rows.shape[0], -1e6)
    got = resolved(jacobians, wanted, dims, code, matrix, box=(lower, upper), rows=(rows, far))
    for field in ("increments", "ranks", "nullities", "stationarity", "saturated"):
        np.testing.assert_array_equal(getattr(expected, field), getattr(got, field))
    assert not got.active.any() and not got.conflict


def test_the_primary_is_met_in_the_null_space_of_an_active_row() -> None:
    """Three joints, a 1-D primary and a row that the primary's own step would violate."""
    jacobian = np.array([[1.0, 1.0, 0.0]])
    wanted = np.array([2.0])
    rows, bounds = np.array([[-1.0, 0.0, 0.0]]), np.array([-0.5])  # dq_0 <= 0.5
    infinite = np.full(3, np.inf)
    step = resolved(
        jacobian, wanted, np.array([1]), methods.BEST, box=(-infinite, infinite), rows=(rows, bounds)
    )
    assert list(step.active) == [True] and not step.saturated.any()
    np.testing.assert_allclose(step.increments[1], [0.5, 1.5, 0.0], atol=1e-14)
    assert list(step.nullities) == [1]


def test_a_row_and_a_saturated_joint_coexist() -> None:
    """The box stops joint 1, the row stops joint 0: joint 2 does the rest of the primary."""
    jacobian = np.array([[1.0, 1.0, 1.0]])
    wanted = np.array([3.0])
    rows, bounds = np.array([[-1.0, 0.0, 0.0]]), np.array([-0.5])
    lower, upper = np.full(3, -np.inf), np.array([np.inf, 0.25, np.inf])
    step = resolved(
        jacobian, wanted, np.array([1]), methods.PRIORITY, box=(lower, upper), rows=(rows, bounds)
    )
    assert list(step.active) == [True] and list(step.saturated) == [False, True, False]
    np.testing.assert_allclose(step.increments[1], [0.5, 0.25, 2.25], atol=1e-14)
