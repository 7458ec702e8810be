"""The robot zoo: every serial arm of example-robot-data, with the frames that bound it.

``load_arm("panda")`` is ``load("panda", tip="panda_hand_tcp")``; the table
`ARMS` names the chain of each arm, from its ``base`` (``None``: the
robot's root) to the ``tip`` that IK places. Mobile manipulators and
humanoid upper bodies are cut to one arm: every other joint (torso, head,
wheels, the other arm, fingers) is locked at the robot's reference posture.

Left out: duplicates of an arm listed here (``ur*_gripper``, ``tiago_no_hand``,
``tiago_dual``, and the z1 and Kinova arms carried by ``b1_z1`` and
``anymal_kinova``), the three-joint ``finger_edu`` and the planar two-joint
pendulums, which cannot reach a 6-D pose, and the limbs of legged robots and
humanoids.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InvalidInput, closest
from .loading import load
from .robot import Robot


@dataclass(frozen=True)
class Arm:
    """One serial arm: an example-robot-data robot cut to the chain from ``base`` to ``tip``."""

    robot: str
    """The example-robot-data name."""
    tip: str
    """The frame that IK places: a tool or flange frame."""
    base: str | None = None
    """The frame the chain starts from; ``None`` for the robot's root."""

    def load(self) -> Robot:
        """The robot, cut to this arm."""
        return load(self.robot, tip=self.tip, base=self.base)


#: Name -> arm, in the order of the README table.
ARMS: dict[str, Arm] = {
    "panda": Arm("panda", "panda_hand_tcp"),
    "ur3": Arm("ur3", "tool0"),
    "ur5": Arm("ur5", "tool0"),
    "ur10": Arm("ur10", "tool0"),
    "ur3_limited": Arm("ur3_limited", "tool0"),
    "ur5_limited": Arm("ur5_limited", "tool0"),
    "ur10_limited": Arm("ur10_limited", "tool0"),
    "kinova": Arm("kinova", "j2s6s200_end_effector"),
    "xarm7": Arm("xarm7", "link_eef"),
    "z1": Arm("z1", "gripperStator"),
    "talos_arm": Arm("talos_arm", "gripper_left_base_link"),
    "baxter_left": Arm("baxter", "left_gripper"),
    "baxter_right": Arm("baxter", "right_gripper"),
    "tiago": Arm("tiago", "arm_tool_link", base="torso_lift_link"),
    "tiago_pro": Arm("tiago_pro", "arm_left_tool_link", base="torso_lift_link"),
    "pr2_left": Arm("pr2", "l_gripper_tool_frame", base="torso_lift_link"),
    "bravo7": Arm("bravo7_no_ee", "contact_point"),
    "so100": Arm("so100", "gripper", base="base"),
    "so101": Arm("so101", "gripper_frame_link", base="base_link"),
}


def load_arm(name: str) -> Robot:
    """Load an arm of the zoo by its name in `ARMS`.

    Raises:
        InvalidInput: ``name`` is not in `ARMS` (the error lists the closest names).
    """
    if name not in ARMS:
        raise InvalidInput(
            f"the zoo has no arm {name!r}; closest names: {', '.join(closest(name, ARMS))}. "
            f"All arms: {', '.join(ARMS)}"
        )
    return ARMS[name].load()
