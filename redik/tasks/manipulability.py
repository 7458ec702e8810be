r"""Yoshikawa's manipulability of a frame, as a scalar criterion to maximise."""

from __future__ import annotations

from numpy.typing import ArrayLike

from .. import _native
from ..errors import InvalidInput
from ..model.kinematics import Kinematics
from ..model.robot import Robot
from .base import NativeTask, refuse_mimics

_ROWS = {"full": (0, 6), "linear": (0, 3), "angular": (3, 3)}

#: Added to w in s = 1 / (w + EPSILON): s stays finite at a singular configuration.
EPSILON: float = _native.tasks.ManipulabilityTask.EPSILON


class ManipulabilityTask(NativeTask):
    r"""``s(q) = 1 / (w(q) + eps)``, with the manipulability ``w = sqrt(det(J J^T))`` of a frame.

    ``J`` holds the chosen rows of the frame Jacobian: ``"full"`` (6), or the
    ``"linear"`` or ``"angular"`` velocity rows (3); with world-aligned axes,
    although w does not depend on their orientation. With more rows than
    joints, ``w = sqrt(det(J^T J))``. Either way w is the product of the
    singular values of J: the volume of the manipulability ellipsoid.

    **Maximising a scalar in redik's convention.** A secondary level has a
    residual s whose cost ``c = 1/2 s^T W s`` is *minimised*, and asks for
    ``ds = -ks W s`` per step. Manipulability is to be *maximised*, so the
    residual is its inverse: ``c = 1/(2 w^2)`` falls as w grows, is smooth
    wherever w > 0, and never vanishes. One step asks for ``ds = -ks s``,
    that is, to first order, ``dw = ks w``: a *relative* gain of ks, whatever
    the units of w. This scalar (l = 1) level works with every method: in
    the null space of the primary, best projection and task priority move
    along the projected gradient by exactly what the linearised request needs,
    gradient projection by less. ``eps = 1e-12`` keeps s finite at a singular
    configuration, where the level then asks for almost no motion.

    **Analytic gradient.** With ``A = J J^T``, ``d det A = det A tr(A^-1 dA)``
    and ``dA = dJ J^T + J dJ^T`` give

    $$
    \frac{\partial w}{\partial q_k}
    = w \,\mathrm{tr}\!\Big((J J^T)^{-1} J \frac{\partial J}{\partial q_k}^T\Big)
    = \Big\langle \frac{\partial J}{\partial q_k},\, C \Big\rangle_F,
    \qquad C = w\, (J^+)^T = U \,\mathrm{diag}\Big(\prod_{j \ne i} \sigma_j\Big) V^T,
    $$

    from the SVD ``J = U diag(sigma) V^T`` (Eigen's). The last form is finite
    at a singularity, where ``(J J^T)^-1`` is not. ``dJ/dq_k`` comes from
    Pinocchio's kinematic Hessian ([`Kinematics.jacobian_derivative`][]),
    and ``ds/dq = -(dw/dq) / (w + eps)^2``.
    """

    native: _native.tasks.ManipulabilityTask

    def __init__(
        self, robot: Robot, frame: str | int, rows: str = "full", weight: ArrayLike | None = None
    ) -> None:
        refuse_mimics(robot, "ManipulabilityTask", "the kinematic Hessian")
        self.frame_id = robot.frame_id(frame)
        self.frame = robot.model.frames[self.frame_id].name
        if not isinstance(rows, str) or rows not in _ROWS:
            raise InvalidInput(f"rows must be 'full', 'linear' or 'angular', got {rows!r}")
        self.rows = rows
        super().__init__(robot, 1, weight)
        self.native = self._compile()

    def _compile(self) -> _native.tasks.ManipulabilityTask:
        first, count = _ROWS[self.rows]
        return _native.tasks.ManipulabilityTask(self.robot.native, self.frame_id, first, count, repr(self))

    def manipulability(self, kinematics: Kinematics) -> float:
        """The manipulability w at the configuration of ``kinematics``."""
        return float(self.native.manipulability(kinematics.native))

    def __repr__(self) -> str:
        return f"ManipulabilityTask(frame={self.frame!r}, rows={self.rows!r})"
