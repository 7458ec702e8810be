"""One step of a stack, compiled: task values in, every level's increment and how it fared out.

[`Resolution`][redik.resolve.kernel.Resolution] holds what stays the same from one step of a stack to the
next, built once by [`Stack`][redik.Stack] from its [`Options`][redik.Options]: the
rows of each level, their weights (the diagonals of the W), the gains kp then
ks, the method, the damping and the rank tolerance, and the weighting A of the
step (A = M(q) is set at every step). [`resolve`][redik.resolve.kernel.resolve] is the one door:

```python
resolved = resolve(resolution, jacobians, residuals, box=None, rows=None, feedforward=None)
```

**The law.** Each level's residuals become the increment it wants, in the
paper's sign convention: the primary ``dp = -kp r_P + f_P``, each lower level
``ds = -ks W s + f``, the negative gradient of its cost ``c = 1/2 s^T W s``,
plus the feed-forward term ``f`` (L,) of a tracking law ([`Controller`][redik.Controller]
gives ``f = -dt dr/dt``). The stack is then resolved by the methods
([`methods`][redik.resolve.methods]), within the ``box`` ([`Box`][redik.resolve.kernel.Box]) by
saturation ([`saturation`][redik.resolve.saturation]), and under the ``rows``
([`Rows`][redik.resolve.kernel.Rows]) by the active set ([`active_set`][redik.resolve.active_set]).

**Outputs** ([`Resolved`][redik.resolve.kernel.Resolved]): ``increments`` (k + 1, nv), the total then
each level's; per level its ``residual_norms``, ``costs``, ``ranks`` (in the
null space of the levels above), ``nullities`` (the redundancy left, D of eq.
(13) first) and ``stationarity``; the ``saturated`` joints and ``active`` rows;
the ``step_norm``; and ``bad_row``, the first input row holding NaN or inf, or
-1. Such an input is never resolved: its increments, norms and step norm are
NaN, so that no solver can take it for converged.

**Stationarity.** ``|Z^T J^T W s|``, the norm of the gradient ``J^T W s`` of a
level's cost projected on an orthonormal basis Z of the null space of the
levels above (the saturated joints excluded); for the primary,
``|J_P^T W r_P|``. Zero at a minimum of the secondary cost on the primary's
manifold, whatever the method and the weighting.
"""

from __future__ import annotations

from .._native.resolve import Box, Resolution, Resolved, Rows, resolve

__all__ = ["Box", "Resolution", "Resolved", "Rows", "resolve"]
