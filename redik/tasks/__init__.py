"""Tasks: functions of the configuration with analytic Jacobians."""

from .base import Task, TaskValue
from .clearance import ClearanceTask
from .joint_limits import JointLimitTask
from .manipulability import ManipulabilityTask
from .pose import PoseTask
from .position import PositionTask
from .posture import PostureTask
from .torque import GravityTorqueTask, StaticTorqueTask

__all__ = [
    "ClearanceTask",
    "GravityTorqueTask",
    "JointLimitTask",
    "ManipulabilityTask",
    "PoseTask",
    "PositionTask",
    "PostureTask",
    "StaticTorqueTask",
    "Task",
    "TaskValue",
]
