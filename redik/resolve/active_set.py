r"""Inequality rows on the step, resolved above every task by an active set that keeps the methods exact.

A limit that is not a box on dq (the velocity damper of
[`Collisions`][redik.Collisions]) gives linear rows ``G dq >= h`` (r, nv). They are
hard constraints: met first, the tasks resolved in what they leave. An
active set does this with the null-space methods unchanged:

1. Resolve the stack (saturated at the box, [`saturation`][redik.resolve.saturation]).
2. If the step leaves the box, saturate the most critical joint (SNS) and go
   back to 1; else if it violates a row, make the most violated one (the
   largest distance ``(h_i - G_i dq) / |G_i|`` from dq to its half-space, in
   joint space) an *equality* ``G_i dq = h_i`` of a new top level, above the
   primary, and go back to 1.
3. Stop when the step meets the box and every row (a row counts as violated
   when it misses its bound by more than ``1e-12 (|h_i| + sum_j |G_ij dq_j|)``,
   the rounding of its terms); a joint or a row, once
   added, stays, so this takes at most ``nv + r`` rounds.
4. Where the box and the rows conflict (a violated row whose free joints
   are all saturated), shorten the step towards the point ``p0`` of the box
   nearest to no motion (0 itself when the box holds it): the largest
   fraction s with ``p0 + s (dq - p0)`` meeting every row stays within the box.
   Where ``p0`` violates a row too (an acceleration bound that keeps a joint
   moving towards an obstacle, say), shorten towards no motion instead, which
   meets every row with ``h <= 0``: the rows win over the box, and the step
   says so in [`redik.Step.relaxed`][redik.solvers.step.Step.relaxed]. (SNS's task scaling, kept for this
   case only; [`redik.Step.scale`][redik.solvers.step.Step.scale] gives the fraction.)

Under the active rows $G_a$, with the weighting A,

$$
dq_C = G_{aA}^+ h_a, \qquad Z = \text{null}(G_a), \qquad
dq_P = Z x, \quad x = (J_P Z)^+_{Z^T A Z} (dp - J_P dq_C),
$$

the primary's weighted pseudoinverse (eq. (3)) taken within Z, in the metric
that A induces there: since $dq_C$ is A-orthogonal to Z, this is the
A-shortest step that meets the rows and then the primary as well as it
can. The lower levels then go through the chosen method (eqs. (16), (28),
(29)) in the null space of $[G_a; J_P]$, exactly as without rows.
$dq_C$ is counted in the primary's increment (as saturated joints
are), so that every lower level still moves only in the null space of the
levels above. Without rows the step is the one of
`saturate`, bit for bit.

Why an active set and not a QP: the rows are few (the pairs within the
influence distance, a handful at a time) and rarely active, and the step
with the active rows as equalities is the null-space step of the paper's
methods, whose secondary motion best projection maximises. A QP would
replace those methods by its own weighted compromise. Rows are not removed
once active within a step, so the result can keep a row at its bound that a
QP would release; each step starts afresh.
"""

from __future__ import annotations

__all__: list[str] = []
