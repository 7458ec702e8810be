"""Tasks: functions of the configuration with analytic Jacobians."""

from .base import Task, TaskValue
from .clearance import ClearanceTask
from .com import ComTask
from .contact import ContactTask
from .joint_centring import JointCentringTask, JointLimitTask
from .manipulability import ManipulabilityTask
from .pose import PoseTask
from .position import PositionTask
from .posture import PostureTask
from .relative import RelativePoseTask
from .torque import GravityTorqueTask, StaticTorqueTask

__all__ = [
    "ClearanceTask",
    "ComTask",
    "ContactTask",
    "GravityTorqueTask",
    "JointCentringTask",
    "JointLimitTask",
    "ManipulabilityTask",
    "PoseTask",
    "PositionTask",
    "PostureTask",
    "RelativePoseTask",
    "StaticTorqueTask",
    "Task",
    "TaskValue",
]
