"""NumPy views of the geometry placements and distance results that Pinocchio and coal keep in C++.

A step reads the placement of every body and the results of a coal pass
over many pairs. Through the bindings each is a call (and a new Python
object) per body and per field; these views read the same memory in place,
one array for all. The layouts are checked when the views are made, against
values set and computed through the bindings' own accessors, so that a
Pinocchio or coal that lays its objects out otherwise is refused with a
:class:`~redik.RedikError` rather than misread. A view is valid as long as
the ``GeometryData`` it reads lives: its arrays are never reallocated.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ...errors import RedikError

DISTANCE, NORMAL, POINT1, POINT2 = 0, slice(1, 4), slice(4, 7), slice(7, 10)
"""Columns of a result view: coal's ``min_distance``, ``normal`` and the two nearest points."""
# Where coal 3's DistanceResult keeps min_distance, in doubles from its normal (which the bindings
# expose in place, as they do cached_gjk_guess); the nearest points follow the normal.
_DISTANCE_OFFSET = -1


def geometry_views(model: pin.GeometryModel, data: pin.GeometryData) -> tuple[np.ndarray, np.ndarray]:
    """Read-only views of ``data``: placements (g, 12) and distance results (pairs, 10).

    A placement row is the rotation (column-major) then the translation of
    ``data.oMg``; a result row holds the columns :data:`DISTANCE`,
    :data:`NORMAL`, :data:`POINT1` and :data:`POINT2` of
    ``data.distanceResults``, as the last coal pass left them (a pass over
    some pairs leaves the others' rows as they were).

    The check sets a distinct placement on each object, runs one coal pass
    over every pair and compares both views with the accessors; it leaves
    every placement at the identity.
    """
    placements = data.oMg
    results = data.distanceResults
    placement = _strided([placements[i].rotation for i in range(len(placements))], 0, 12)
    for index in range(len(placements)):
        rotation = pin.utils.rotate("x", 0.1 * index + 0.1) @ pin.utils.rotate("z", 0.2)
        translation = np.array([1.0, 2.0, 3.0]) * (index + 1)
        placements[index] = pin.SE3(rotation, translation)
        if not np.array_equal(placement[index], np.concatenate([rotation.ravel(order="F"), translation])):
            raise _unknown("geometry placements")
    # A window from cached_gjk_guess, the lowest field that the bindings expose in place.
    guesses = [results[i].cached_gjk_guess for i in range(len(results))]
    offsets = {_address(results[i].normal) - _address(guess) for i, guess in enumerate(guesses)}
    start = offsets.pop() // 8 + _DISTANCE_OFFSET if len(offsets) == 1 else -1
    if guesses and (offsets or start < 0):
        raise _unknown("distance results")
    window = _strided(guesses, start, 10)
    pin.computeDistances(model, data)
    for index in range(len(results)):
        result = results[index]
        fields = [result.min_distance, *result.normal, *result.getNearestPoint1(), *result.getNearestPoint2()]
        if not np.array_equal(window[index], fields):
            raise _unknown("distance results")
    for index in range(len(placements)):
        placements[index] = pin.SE3.Identity()
    return placement, window


def _strided(firsts: list[np.ndarray], start: int, width: int) -> np.ndarray:
    """(len(firsts), width) doubles from ``start`` past each array's first element, the rows evenly spaced."""
    if not firsts:
        return np.zeros((0, width))
    addresses = [_address(first) for first in firsts]
    stride = addresses[1] - addresses[0] if len(firsts) > 1 else 0
    if any(address != addresses[0] + index * stride for index, address in enumerate(addresses)):
        raise _unknown("its arrays of geometry objects")
    window = np.lib.stride_tricks.as_strided(
        firsts[0], shape=(len(firsts), start + width), strides=(stride, 8), writeable=False
    )
    return window[:, start:]


def _address(array: np.ndarray) -> int:
    return int(array.__array_interface__["data"][0])


def _unknown(what: str) -> RedikError:
    return RedikError(f"Pinocchio {pin.__version__} and its coal lay out {what} in a way redik does not know")
