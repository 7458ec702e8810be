"""The record of one step: the joint increment, its split between the levels, and the limits that acted."""

from __future__ import annotations

import numpy as np

from .. import _native


class Step:
    """One step of a [`Stack`][redik.Stack], copied out of the compiled core's result.

    Its arrays are read-only views of the step's record, made on access: a step copies
    nothing out of the compiled core.
    """

    __slots__ = ("_result",)

    def __init__(self, result: _native.solvers.StepResult) -> None:
        self._result = result  # the compiled core's own copy: its arrays are read-only views of it

    @property
    def active(self) -> tuple[tuple[str, str], ...]:
        """The inequality rows that the step met as equalities, by the names of their two bodies.

        For [`Collisions`][redik.Collisions], the pairs held at their velocity
        damper's bound ([`redik.resolve.active_set`][redik.resolve.active_set]); empty
        without such limits, or when no row was reached.
        """
        return tuple(self._result.active)

    @property
    def relaxed(self) -> tuple[str, ...]:
        """The bounds that the limits could not hold at this step, by name (empty: all held).

        A joint that started outside its position limits (it moves back at the
        pace the other limits allow), an acceleration bound that the position
        or speed limits overrule, a box that collision rows overrule
        ([`redik.resolve.active_set`][redik.resolve.active_set]).
        """
        return tuple(self._result.relaxed)

    @property
    def scale(self) -> float:
        """The fraction of the resolved step that the limits admitted (1: all of it).

        See [`redik.limits.Limit.admit`][redik.limits.base.Limit.admit] and
        [`redik.resolve.active_set`][]; every increment here is already shortened by it.
        """
        return float(self._result.scale)

    @property
    def dq(self) -> np.ndarray:
        """(nv,) the whole increment, dq_primary + dq_secondary."""
        return self._result.increments[0]

    @property
    def levels(self) -> np.ndarray:
        """(k, nv) the increment of each level, primary first."""
        return self._result.increments[1:]

    @property
    def dq_primary(self) -> np.ndarray:
        """(nv,) the particular solution J_PA^+ dp."""
        return self._result.increments[1]

    @property
    def dq_secondary(self) -> np.ndarray:
        """(nv,) everything the lower levels add, all in the null space of J_P."""
        return self._result.increments[2:].sum(axis=0)

    @property
    def redundancy(self) -> int:
        """D = nv - rank(J_P), the degree of redundancy left by the primary, eq. (13)."""
        return int(self._result.nullities[0])

    @property
    def ranks(self) -> tuple[int, ...]:
        """Numerical rank of each level's Jacobian in the null space of the levels above."""
        return tuple(int(rank) for rank in self._result.ranks)

    @property
    def residual_norms(self) -> np.ndarray:
        """(k,) each level's residual norm ``|r|`` at the step's configuration."""
        return self._result.residual_norms

    @property
    def costs(self) -> np.ndarray:
        """(k,) each level's cost ``1/2 r^T W r`` at the step's configuration."""
        return self._result.costs

    @property
    def stationarity(self) -> np.ndarray:
        """(k,) each level's projected gradient norm ``|Z^T J^T W s|`` ([`redik.resolve.kernel`][]).

        Zero for a lower level that has reached a stationary point of its cost
        on what the levels above leave free; for the primary, ``|J_P^T W r_P|``.
        """
        return self._result.stationarity

    @property
    def saturated(self) -> np.ndarray:
        """(nv,) bool: the joints that the saturation fixed at a bound of dq (all False without limits).

        A saturated joint's increment is its bound, and it is not redundancy:
        [`redundancy`][redik.solvers.step.Step.redundancy] does not count it.
        """
        return self._result.saturated

    def __repr__(self) -> str:
        return (
            f"Step(dq={self.dq.tolist()}, redundancy={self.redundancy}, ranks={self.ranks}, "
            f"saturated={np.flatnonzero(self._result.saturated).tolist()}, active={list(self.active)}, "
            f"scale={self.scale}, relaxed={list(self.relaxed)})"
        )
