r"""Saturation in the null space: the joint increment kept within box bounds, every task still exact.

SNS (Flacco, De Luca and Khatib, ICRA 2012), without its task scaling. The
bounds come from the limits (`redik.limits`): position limits turned into
bounds on dq at the current q, velocity and acceleration limits, or all of
them intersected. Given a box ([`resolve`][redik.resolve.kernel.resolve]'s
``box``), a step:

1. resolves the whole stack;
2. while the total increment takes a joint out of its bounds, fixes the most
   critical joint ([`most_critical`][]: the largest excess relative to its
   increment, so a joint that cannot move at all comes first) at its bound,
   removes its column from every level and moves its fixed motion into the
   wanted increments, ``d <- d - J[:, i] dq_i``, then resolves again with the
   joints left. At most n rounds; infinite bounds never saturate.

Every method then only moves the free joints: best projection, gradient and
task priority all return minimum-norm solutions, which vanish on the zeroed
columns. With a weighting A, the saturated joint's row and column of A are
replaced by those of I, so the A-projections do not couple it back. The fixed
motion is counted in the primary's increment (it is part of the particular
solution), so every lower level still moves only in the null space of the
levels above; the nullities do not count the saturated joints, and
[`redik.Step.saturated`][redik.solvers.step.Step.saturated] names them.
"""

from __future__ import annotations

from .._native.resolve import most_critical

__all__ = ["most_critical"]
