"""redik: redundant-manipulator inverse kinematics with best null-space projection.

An implementation on Pinocchio of Lenarcic, "Effective secondary task
execution of redundant manipulators": a primary task met through the weighted
pseudoinverse, and a secondary task executed in its null space by the best
projection, beside the gradient-projection and task-priority baselines.
"""

from importlib.metadata import PackageNotFoundError, version

from .ellipsoid import Ellipsoid, secondary_ellipsoid
from .errors import (
    ChainError,
    FrameNotFound,
    InvalidInput,
    NumericalError,
    RedikError,
    RedundancyWarning,
    RobotNotFound,
    URDFError,
)
from .ik import IKResult, ik
from .kinematics import Kinematics
from .methods import METHODS
from .robot import Robot, load
from .solve import History, Result, solve
from .step import Stack, Step, step
from .tasks import (
    GravityTorqueTask,
    JointLimitTask,
    ManipulabilityTask,
    PoseTask,
    PositionTask,
    PostureTask,
    StaticTorqueTask,
    Task,
    TaskValue,
)

try:
    __version__ = version("redik")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "METHODS",
    "ChainError",
    "Ellipsoid",
    "FrameNotFound",
    "GravityTorqueTask",
    "History",
    "IKResult",
    "InvalidInput",
    "JointLimitTask",
    "Kinematics",
    "ManipulabilityTask",
    "NumericalError",
    "PoseTask",
    "PositionTask",
    "PostureTask",
    "RedikError",
    "RedundancyWarning",
    "Result",
    "Robot",
    "RobotNotFound",
    "Stack",
    "StaticTorqueTask",
    "Step",
    "Task",
    "TaskValue",
    "URDFError",
    "__version__",
    "ik",
    "load",
    "secondary_ellipsoid",
    "solve",
    "step",
]
