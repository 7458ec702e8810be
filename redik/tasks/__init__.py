"""Tasks: functions of the configuration with analytic Jacobians."""

from .base import Task, TaskValue
from .pose import PoseTask
from .position import PositionTask
from .posture import PostureTask
from .torque import GravityTorqueTask, StaticTorqueTask

__all__ = [
    "GravityTorqueTask",
    "PoseTask",
    "PositionTask",
    "PostureTask",
    "StaticTorqueTask",
    "Task",
    "TaskValue",
]
