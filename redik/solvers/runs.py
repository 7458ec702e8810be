r"""How one problem iterates: the paper's fixed-gain iteration, or a line search, compiled.

A *run* takes one problem from its start to its end in the compiled core
(``native/solvers/runs.cpp``), every step a compiled step of the stack, with no
Python per iteration for the built-in tasks and limits and with the GIL
released. :func:`~redik.solve` runs one and :func:`~redik.solve_batch` many,
shared out over threads (``native/solvers/batch.cpp``): both run the same code,
so they give the same results bit for bit.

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
   corrected back onto the manifold by Gauss-Newton steps of the primary alone
   (the primary resolved at gain 1 under the stack's limits);
3. accepts the first corrected trial whose true secondary cost
   ``c = 1/2 s^T W s`` satisfies Armijo's condition
   ``c(trial) <= c(q) + armijo alpha dc``, ``dc = (W s)^T J_S dq_N`` the
   directional derivative, with the primary no worse than before (or within tol).

It stops, converged, when the primary is met and the secondary's projected
gradient ``|Z^T J_S^T W s|`` (``Resolved.stationarity``) is at
most ``stationarity`` times the unprojected ``|J_S^T W s|``: the cost's gradient
points out of the manifold, so no motion that keeps the primary lowers it to
first order. It stops unconverged when ``dq_N`` is no descent direction
(gradient projection's ``N J_S^+ ds`` need not be one: ``J_S N J_S^+`` is an
oblique projector) or when alpha falls below ``min_step`` (with the damping
adapting: once it has reached its largest value).

Where ``J_S Z`` is nearly singular the Gauss-Newton step is many radians long,
and a search that kept it would halve it far down at every iteration: the run
would crawl. So the step's damping (of every level's pseudoinverse) adapts, as in
Levenberg-Marquardt:
lambda = mu |J_S|_F, with mu falling (x 1/4, to 0 below 1e-3) after a step
accepted in full and rising (x 4, from at least 1e-3) after a shortened one,
and rising x 16 when no trial is accepted at all, before the run gives up
(mu at most 1e3). The damped step vanishes where the projected gradient does,
so the damping moves no fixed point; it bends the direction towards the
projected gradient where ``J_S Z`` is ill-conditioned, and is gone again where
full steps hold. The stack's own ``damping`` stays the floor of lambda, and the
corrector keeps it; ``LineSearch(adapt=False)`` keeps it throughout instead.
The workspace study (``redik paper``, ``workspace_line_search.png``) compares the
adaptive search with undamped and ``damping=0.1`` fixed ones.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import _checks, _native
from ..errors import InvalidInput


@dataclass(frozen=True)
class LineSearch:
    """Settings of the line search (``solve(..., step_control=LineSearch(...))``).

    Attributes:
        armijo: the sufficient-decrease constant of Armijo's condition.
        shrink: the factor by which a rejected trial's alpha shrinks.
        min_step: the smallest alpha tried; below it the run stops, stalled.
        corrector_iter: Gauss-Newton steps of the primary alone per trial.
        stationarity: the converged run's projected gradient, relative to the
            unprojected one. 1e-6: a first-order decrease of the cost still
            possible there is about 1e-12 of it, near what rounding resolves
            once the corrector's error is counted.
        adapt: whether the step's damping adapts to the search (see the
            module's docstring); ``False`` keeps the stack's ``damping``
            throughout.
    """

    armijo: float = 1e-4
    shrink: float = 0.5
    min_step: float = 1e-8
    corrector_iter: int = 10
    stationarity: float = 1e-6
    adapt: bool = True

    def __post_init__(self) -> None:
        for name in ("armijo", "shrink", "min_step", "stationarity"):
            value = _checks.number(getattr(self, name), name, positive=True)
            if not value < 1.0:
                raise InvalidInput(f"{name} must lie in (0, 1), got {value}")
        _checks.count(self.corrector_iter, "corrector_iter", minimum=1)
        if not isinstance(self.adapt, (bool, np.bool_)):
            raise InvalidInput(f"adapt must be True or False, got {self.adapt!r}")


def run_settings(
    max_iter: int, tol: float, control: LineSearch | None, *, record: bool
) -> _native.solvers.RunSettings:
    """What the compiled run reads: the budget, the tolerance, the line search (None: fixed gains)."""
    settings = _native.solvers.RunSettings()
    settings.max_iter = max_iter
    settings.tol = tol
    settings.record = record
    settings.line_search = control is not None
    if control is not None:
        search = settings.search
        search.armijo = control.armijo
        search.shrink = control.shrink
        search.min_step = control.min_step
        search.corrector_iter = control.corrector_iter
        search.stationarity = control.stationarity
        search.adapt = control.adapt
    return settings
