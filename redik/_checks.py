"""Input validation shared by the public API.

Each helper returns a clean float64 array or number, or raises
[`InvalidInput`][redik.errors.InvalidInput] naming the argument, what was expected and
what was given.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
from numpy.typing import ArrayLike

from .errors import InvalidInput

_FLOAT = np.dtype(np.float64)

# How far R^T R may be from I before a rotation is called non-rigid: far above
# the rounding of a product of rotations, far below any real shear or scaling.
_ORTHONORMAL = 1e-9


def real_array(value: object, name: str, expected: str) -> np.ndarray:
    """``value`` as a new float64 array, refusing what converts only by accident.

    numpy turns ``True`` into 1.0, ``"1.5"`` into 1.5 and drops the imaginary
    part of a complex number; each of these is an error here. ``expected``
    says what ``name`` should be, for the message.
    """
    if isinstance(value, (list, tuple)) or not hasattr(value, "__array__"):
        try:
            items = np.array(value, dtype=object)
        except ValueError as exc:  # ragged nesting numpy cannot even hold
            raise InvalidInput(f"{name} must be {expected}, got {value!r}") from exc
        for item in items.flat:
            if isinstance(item, (bool, np.bool_)) or not isinstance(item, numbers.Real):
                raise InvalidInput(
                    f"{name} must be {expected}; {value!r} holds {item!r}, "
                    f"a {type(item).__name__}, not a real number"
                )
        return items.astype(np.float64)
    array = np.asarray(value)
    if array.dtype.kind not in "iuf":
        raise InvalidInput(f"{name} must be {expected}; it is an array of {array.dtype}, not of real numbers")
    return array.astype(np.float64)


def vector(value: ArrayLike, size: int, name: str, *, copy: bool = True) -> np.ndarray:
    """A finite float vector of shape ``(size,)``; a new array unless ``copy`` is False and value is one."""
    # The common case, on every solver step, skips the conversion machinery; a
    # plain sum screens for NaN and inf (numpy's own reductions cost more here).
    if type(value) is np.ndarray and value.dtype is _FLOAT and value.shape == (size,):
        try:
            screened = math.isfinite(math.fsum(value.tolist()))
        except (OverflowError, ValueError):  # inf - inf, or a sum beyond the largest double
            screened = False
        if screened:
            return value.copy() if copy else value
    array = real_array(value, name, f"a finite vector of shape ({size},)")
    if array.shape != (size,):
        raise InvalidInput(f"{name} must be a finite vector of shape ({size},), got shape {array.shape}")
    finite(array, name)
    return array


def point(value: ArrayLike, name: str) -> np.ndarray:
    """A finite float vector of any non-zero size."""
    array = real_array(value, name, "a finite vector")
    if array.ndim != 1 or array.size == 0:
        raise InvalidInput(f"{name} must be a finite vector, got shape {array.shape}")
    finite(array, name)
    return array


def matrix(value: ArrayLike, shape: tuple[int, int], name: str) -> np.ndarray:
    """A finite float matrix of the given shape."""
    expected = f"a finite array of shape {shape}"
    array = real_array(value, name, expected)
    if array.shape != shape:
        raise InvalidInput(f"{name} must be {expected}, got shape {array.shape}")
    finite(array, name)
    return array


def finite(array: np.ndarray, name: str) -> None:
    """Raise if ``array`` holds NaN or infinity, pointing at the first bad entry."""
    bad = ~np.isfinite(array)
    if bad.any():
        index = tuple(int(i) for i in np.argwhere(bad)[0])
        where = index[0] if len(index) == 1 else index
        raise InvalidInput(f"{name} must be finite, but {name}[{where}] is {array[index]}")


def rotation(matrix: np.ndarray, name: str) -> None:
    """Raise unless ``matrix`` (3, 3) is a rotation: finite, orthonormal (to 1e-9), determinant +1."""
    finite(matrix, f"{name} (rotation)")
    shear = float(np.abs(matrix.T @ matrix - np.eye(3)).max())
    determinant = float(np.linalg.det(matrix))
    if shear > _ORTHONORMAL or determinant < 0.0:
        raise InvalidInput(
            f"{name} is not rigid: its rotation must be orthonormal with determinant +1 "
            f"(|R^T R - I| = {shear:.1e}, det R = {determinant:.3f})"
        )


def number(value: object, name: str, *, minimum: float | None = None, positive: bool = False) -> float:
    """A finite real number, optionally bounded below."""
    if type(value) is not float and (isinstance(value, bool) or not isinstance(value, numbers.Real)):
        raise InvalidInput(f"{name} must be a real number, got {value!r}")
    result = float(value)
    if not math.isfinite(result):
        raise InvalidInput(f"{name} must be finite, got {result}")
    if positive and not result > 0.0:
        raise InvalidInput(f"{name} must be > 0, got {result}")
    if minimum is not None and result < minimum:
        raise InvalidInput(f"{name} must be >= {minimum}, got {result}")
    return result


def count(value: object, name: str, *, minimum: int = 0) -> int:
    """A non-negative integer (an iteration count, a number of restarts)."""
    # type() first: the ABC check costs more than the rest of a call.
    if type(value) is not int and (isinstance(value, bool) or not isinstance(value, numbers.Integral)):
        raise InvalidInput(f"{name} must be an integer, got {value!r}")
    if value < minimum:
        raise InvalidInput(f"{name} must be >= {minimum}, got {value}")
    return int(value)


_SEEDS = (int, np.integer, np.random.Generator, np.random.BitGenerator, np.random.SeedSequence)


def seed(rng: object, name: str = "rng") -> None:
    """Check that ``rng`` can seed a numpy Generator: ``None``, an integer or a generator."""
    if not (rng is None or (isinstance(rng, _SEEDS) and not isinstance(rng, bool))) or (
        isinstance(rng, (int, np.integer)) and rng < 0
    ):
        raise InvalidInput(
            f"{name} must be None, a non-negative integer seed or a numpy Generator, got {rng!r}"
        )


def generator(rng: object, name: str = "rng") -> np.random.Generator:
    """A numpy random Generator from ``None``, a seed or a Generator (see `seed`)."""
    seed(rng, name)
    return np.random.default_rng(rng)  # type: ignore[arg-type]


def weights(value: ArrayLike | None, dim: int, name: str = "weight") -> np.ndarray:
    """Positive diagonal task weights: ``None`` (all ones), a scalar, or ``(dim,)``."""
    if value is None:
        return np.ones(dim)
    array = real_array(value, name, f"a positive scalar or a vector of shape ({dim},)")
    if array.ndim == 0:
        array = np.full(dim, float(array))
    if array.shape != (dim,):
        raise InvalidInput(
            f"{name} must be a positive scalar or a vector of shape ({dim},), got shape {array.shape}"
        )
    finite(array, name)
    if np.any(array <= 0.0):
        raise InvalidInput(f"{name} must be positive, got {array}")
    return array


def spd_matrix(value: ArrayLike, size: int, name: str) -> np.ndarray:
    """A symmetric positive definite ``(size, size)`` matrix."""
    array = matrix(value, (size, size), name)
    scale = max(float(np.abs(array).max()), np.finfo(float).tiny)
    if np.abs(array - array.T).max() > 1e-10 * scale:
        raise InvalidInput(f"{name} must be symmetric positive definite; it is not symmetric")
    try:
        np.linalg.cholesky(array)
    except np.linalg.LinAlgError as exc:
        raise InvalidInput(
            f"{name} must be symmetric positive definite; it is not positive definite"
        ) from exc
    return 0.5 * (array + array.T)


def axis_indices(axes: str) -> np.ndarray:
    """Rows 0, 1, 2 of world x, y, z named by ``axes`` (distinct letters, such as ``"xy"``)."""
    if (
        not isinstance(axes, str)
        or not axes
        or any(a not in "xyz" for a in axes)
        or len(set(axes)) != len(axes)
    ):
        raise InvalidInput(f"axes must be distinct letters among 'x', 'y', 'z' (such as 'xy'), got {axes!r}")
    return np.array(["xyz".index(a) for a in axes])
