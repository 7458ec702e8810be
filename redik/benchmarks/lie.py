"""``python -m redik.benchmarks.lie``: the fused pose residual and Jacobian against Pinocchio's own calls.

:class:`~redik.PoseTask` computes ``log6(T^{-1} M)`` and ``Jlog6(T^{-1} M) J_local``
in one compiled call (:func:`redik.model.lie.pose_error`) from the world-aligned
frame Jacobian that a torque task on the same frame shares. Pinocchio gives the
same through ``SE3`` products, ``log6``, ``Jlog6`` and ``getFrameJacobian``: this
times both on the Panda, interleaved, and checks they agree.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pinocchio as pin

from ..model import lie
from ..model.loading import load
from .timing import measure


def pose_error_times(rounds: int = 15) -> dict[str, float]:
    """Median µs of the fused call and of Pinocchio's calls, their ratio, and their largest difference."""
    robot = load("panda", tip="panda_hand_tcp")
    q = robot.random_configuration(rng=0)
    frame = robot.frame_id("panda_hand_tcp")
    target_inverse = robot.frame_placement(robot.random_configuration(rng=1), frame).inverse()
    kinematics = robot.kinematics(q)
    placement, jacobian_world = kinematics.placement(frame), kinematics.jacobian(frame)
    model, data = robot.model, robot.workspace.data
    inverse_h, placement_h = target_inverse.homogeneous, placement.homogeneous
    residual, jacobian = np.empty(6), np.empty((6, robot.nv))

    def fused() -> None:
        lie.pose_error(inverse_h, placement_h, jacobian_world, residual, jacobian)

    def pinocchio() -> tuple[np.ndarray, np.ndarray]:
        error = target_inverse * placement
        local = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL)
        return pin.log6(error).vector, pin.Jlog6(error) @ local

    expected_residual, expected_jacobian = pinocchio()
    fused()
    difference = max(np.abs(residual - expected_residual).max(), np.abs(jacobian - expected_jacobian).max())
    times = measure({"fused": fused, "pinocchio": pinocchio}, rounds=rounds)
    return {
        "fused_us": times["fused"].median,
        "pinocchio_us": times["pinocchio"].median,
        "ratio": times["pinocchio"].median / times["fused"].median,
        "largest_difference": float(difference),
    }


def main(argv: Sequence[str] | None = None) -> int:
    """Print the figures."""
    figures = pose_error_times()
    print(
        f"pose residual and Jacobian on the Panda: fused {figures['fused_us']:.2f} us, "
        f"Pinocchio's calls {figures['pinocchio_us']:.2f} us ({figures['ratio']:.1f}x), "
        f"largest difference {figures['largest_difference']:.1e}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
