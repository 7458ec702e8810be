r"""How one problem iterates: the paper's fixed-gain iteration, or a line search, as a coroutine.

A *run* is a generator. It yields an :class:`Ask` (a configuration to evaluate,
with the whole stack or with the primary alone), receives a :class:`Reply` (the
kernel's outputs there) and returns an :class:`Outcome`. :func:`~redik.solve`
drives one run and :func:`~redik.solve_batch` many, their evaluations resolved
together by one parallel kernel call: both run the same code, so they give the
same results bit for bit.

**Fixed gains** (:func:`fixed_run`), the paper's eq. (35): ``q <- q (+) dq`` with
``dq`` the method's step at the gains kp, ks, until the primary residual and
the step both fall to ``tol``.

**Line search** (:func:`line_search_run`). Along best projection the linearised
secondary cost is a parabola whose minimum is at ks = 1 exactly (the paper's
Fig. 6), but after the true step the best ks is elsewhere (at the paper's q0,
about 4.9), so fixed gains can overshoot into limit cycles. Each iteration here:

1. at q, on the primary's manifold, takes the method's step
   ``dq = dq_P + dq_N``, ``dq_N`` the lower levels' part;
2. tries ``q (+) (dq_P + alpha dq_N)`` for alpha = 1, 1/2, 1/4, ..., each trial
   corrected back onto the manifold by Gauss-Newton steps of the primary alone;
3. accepts the first corrected trial whose true secondary cost
   ``c = 1/2 s^T W s`` satisfies Armijo's condition
   ``c(trial) <= c(q) + armijo alpha dc``, ``dc = (W s)^T J_S dq_N`` the
   directional derivative, with the primary no worse than before (or within tol).

It stops, converged, when the primary is met and the secondary's projected
gradient ``|Z^T J_S^T W s|`` (:data:`~redik.resolve._kernel.STATIONARITY`) is at
most ``stationarity`` times the unprojected ``|J_S^T W s|``: the cost's gradient
points out of the manifold, so no motion that keeps the primary lowers it to
first order. It stops unconverged when ``dq_N`` is no descent direction
(gradient projection's ``N J_S^+ ds`` need not be one: ``J_S N J_S^+`` is an
oblique projector) or when alpha falls below ``min_step``.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from .. import _checks
from ..errors import InvalidInput
from ..resolve._kernel import COST, RESIDUAL_NORM, STATIONARITY


class Ask(NamedTuple):
    """What a run wants evaluated next."""

    q: np.ndarray
    """(nq,) the configuration."""
    primary_only: bool
    """Evaluate the primary alone (the corrector), not the whole stack."""


class Reply(NamedTuple):
    """The kernel's outputs at the asked configuration: views, valid until the run yields again."""

    increments: np.ndarray
    """(k + 1, nv) the total increment, then each level's."""
    summary: np.ndarray
    """(5, k) the kernel's summary (rows named in :mod:`redik.resolve._kernel`)."""
    step_norm: float
    """The norm of the total increment."""
    jacobians: np.ndarray
    """(L, nv) the stacked task Jacobians."""
    residuals: np.ndarray
    """(L,) the stacked task residuals."""


@dataclass(frozen=True)
class Outcome:
    """How a run ended."""

    q: np.ndarray
    """(nq,) the last iterate."""
    converged: bool
    """The run's own convergence test held at ``q``."""
    iterations: int
    """Steps taken (accepted steps, for a line search)."""
    evaluations: int
    """Kinematics evaluations, every trial and corrector step included."""


Run = Generator[Ask, Reply, Outcome]
Record = Callable[[np.ndarray, Reply], None]
"""Called with every iterate and its reply, in order (for the history)."""


@dataclass(frozen=True)
class LineSearch:
    """Settings of the line search (``solve(..., step_control=LineSearch(...))``).

    Attributes:
        armijo: the sufficient-decrease constant of Armijo's condition.
        shrink: the factor by which a rejected trial's alpha shrinks.
        min_step: the smallest alpha tried; below it the run stops, stalled.
        corrector_iter: Gauss-Newton steps of the primary alone per trial.
        stationarity: the converged run's projected gradient, relative to the
            unprojected one. 1e-7: the cost can be resolved to its rounding
            (1e-16 c) only while the squared relative gradient exceeds it.
    """

    armijo: float = 1e-4
    shrink: float = 0.5
    min_step: float = 1e-8
    corrector_iter: int = 10
    stationarity: float = 1e-7

    def __post_init__(self) -> None:
        for name in ("armijo", "shrink", "min_step", "stationarity"):
            value = _checks.number(getattr(self, name), name, positive=True)
            if not value < 1.0:
                raise InvalidInput(f"{name} must lie in (0, 1), got {value}")
        _checks.count(self.corrector_iter, "corrector_iter", minimum=1)


def fixed_run(
    integrate: Callable[[np.ndarray, np.ndarray], np.ndarray], q0: np.ndarray, max_iter: int, tol: float,
    record: Record | None = None,
) -> Run:  # fmt: skip
    """The paper's iteration, eq. (35), until the primary residual and the step are both at most tol."""
    q = q0
    iterations = 0
    while True:
        reply = yield Ask(q, False)
        if record is not None:
            record(q, reply)
        if reply.summary[RESIDUAL_NORM, 0] <= tol and reply.step_norm <= tol:
            return Outcome(q, True, iterations, iterations + 1)
        if iterations == max_iter:
            return Outcome(q, False, iterations, iterations + 1)
        q = integrate(q, reply.increments[0])
        iterations += 1


def line_search_run(
    integrate: Callable[[np.ndarray, np.ndarray], np.ndarray],
    q0: np.ndarray,
    max_iter: int,
    tol: float,
    secondary_rows: slice,
    weights: np.ndarray,
    settings: LineSearch,
    record: Record | None = None,
) -> Run:
    """The line search of the module docstring; ``secondary_rows`` are the secondary's rows of the stack."""
    evaluations = 0

    def corrected(q: np.ndarray) -> Generator[Ask, Reply, np.ndarray]:
        nonlocal evaluations
        for _ in range(settings.corrector_iter):
            reply = yield Ask(q, True)
            evaluations += 1
            if reply.summary[RESIDUAL_NORM, 0] <= tol:
                break
            q = integrate(q, reply.increments[0])
        return q

    q = yield from corrected(q0)
    reply = yield Ask(q, False)
    evaluations += 1
    iterations = 0
    while True:
        if record is not None:
            record(q, reply)
        primary, cost = reply.summary[RESIDUAL_NORM, 0], reply.summary[COST, 1]
        weighted = weights * reply.residuals[secondary_rows]
        jacobian = reply.jacobians[secondary_rows]
        gradient = float(np.linalg.norm(jacobian.T @ weighted))
        if primary <= tol and reply.summary[STATIONARITY, 1] <= settings.stationarity * gradient:
            return Outcome(q, True, iterations, evaluations)
        if iterations == max_iter:
            return Outcome(q, False, iterations, evaluations)
        dq_primary = reply.increments[1].copy()
        lower = reply.increments[0] - dq_primary
        slope = float(weighted @ (jacobian @ lower))
        if not slope < 0.0:
            return Outcome(q, False, iterations, evaluations)
        alpha = 1.0
        while True:
            trial = yield from corrected(integrate(q, dq_primary + alpha * lower))
            reply = yield Ask(trial, False)
            evaluations += 1
            if (
                reply.summary[RESIDUAL_NORM, 0] <= max(tol, primary)
                and reply.summary[COST, 1] <= cost + settings.armijo * alpha * slope
            ):
                break
            alpha *= settings.shrink
            if alpha < settings.min_step:
                return Outcome(q, False, iterations, evaluations)
        q = trial
        iterations += 1


def integrator(
    model: pin.Model, project: Callable[[np.ndarray], None]
) -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """``q (+) dq`` on the robot's configuration manifold, brought back within the limits (rounding)."""

    def integrate(q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        moved = pin.integrate(model, q, dq)
        project(moved)
        return moved

    return integrate
