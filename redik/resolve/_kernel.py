"""The per-iteration kernel of every solver: task residuals in, joint increments and a summary out.

One compiled call per iteration (and one per batch of iterations), so that a
step crosses from Python into compiled code once. A :class:`Workspace` is built
once per :class:`~redik.Stack` (or per batch) with everything that stays the
same from one iteration to the next, and owns the output buffers; its
:meth:`~Workspace.iterate` takes only what changes at each configuration::

    workspace = Workspace(dims, weights, gains, method, weighted, damping, rtol, limited, nv, count=1)
    step_norm = workspace.iterate(jacobians, residuals, weighting, lower, upper)

**One iteration.** The residuals (L,) of the k levels (``dims`` (k,) rows
each) become wanted increments in the paper's sign convention: the primary
gets ``dp = -kp r_P`` and each lower level ``ds = -ks W s``, the negative
gradient of its cost ``c = 1/2 s^T W s`` (``gains`` (k,) holds kp then the
ks, ``weights`` (L,) the diagonals of the W). The stack is then resolved by
:func:`~redik.resolve.methods.resolve` or, when ``limited``, within
``lower <= dq <= upper`` (nv,) by :func:`~redik.resolve.saturation.saturate`
(otherwise the bounds are not read). ``weighting`` is A (nv, nv), or (0, 0)
when not ``weighted``.

**Outputs**, views of the workspace's buffers with a leading problem axis of
size ``count``, overwritten by the next call:

* ``increments`` (count, k + 1, nv): the total increment, then each level's;
* ``summary`` (count, 5, k): rows :data:`RESIDUAL_NORM`, :data:`COST`,
  :data:`RANK`, :data:`NULLITY` and :data:`STATIONARITY`, one column per level;
* ``saturated`` (count, nv): the joints that the saturation fixed at a bound;
* ``step_norms`` (count,): the norm of the total increment, NaN if any
  increment is not finite (what :meth:`~Workspace.iterate` also returns);
* ``bad_rows`` (count,): the first row of the residuals and Jacobians that
  holds NaN or inf, or -1. Such an input is never resolved: its increments,
  summary and step norm are NaN, so that no solver can take it for converged.

**Batches.** ``iterate_batch`` takes the same arrays with a leading axis
(count, ...) and an ``active`` (count,) mask, and runs the active problems in
parallel threads without the GIL (:func:`set_threads` sets how many). Each
problem goes through the very same compiled iteration, so a batch gives bit for
bit the results of the single path.
"""

from __future__ import annotations

from .. import _native

Workspace = _native.Workspace

RESIDUAL_NORM = 0
"""Summary row: the norm of each level's residual."""
COST = 1
"""Summary row: each level's cost 1/2 s^T W s."""
RANK = 2
"""Summary row: the rank of each level's Jacobian in the null space of the levels above."""
NULLITY = 3
"""Summary row: the redundancy left after each level (row 0 is D, eq. (13))."""
STATIONARITY = 4
r"""Summary row: how far each level is from a stationary point of its cost within what it may move.

``|Z^T J^T W s|``, the norm of the gradient ``J^T W s`` of the level's cost ``1/2 s^T W s``
projected on an orthonormal basis Z of the null space of the levels above (the joints the
saturation fixed excluded); for the primary, ``|J_P^T W r_P|``. Zero at a minimum of the
secondary cost on the primary's manifold, whatever the method and the weighting."""
SUMMARY_ROWS = 5


def set_threads(threads: int) -> None:
    """Run batches on at most ``threads`` threads (default: one per core)."""
    _native.set_threads(threads)
