"""redik: redundant-manipulator inverse kinematics with best null-space projection.

An implementation on Pinocchio of Lenarcic, "Effective secondary task
execution of redundant manipulators": a primary task met through the weighted
pseudoinverse, and a secondary task executed in its null space by the best
projection, beside the gradient-projection and task-priority baselines.
"""

from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

from .batch import BatchResult, solve_batch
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
    ViewerError,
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

if TYPE_CHECKING:
    from .viewer.viewer import Viewer

try:
    __version__ = version("redik")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0+unknown"

__all__ = [
    "METHODS",
    "BatchResult",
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
    "Viewer",
    "ViewerError",
    "__version__",
    "ik",
    "load",
    "secondary_ellipsoid",
    "solve",
    "solve_batch",
    "step",
]


def __getattr__(name: str) -> Any:
    # The viewer brings meshcat, ZeroMQ and tornado, which the core never needs: load it on first use.
    if name == "Viewer":
        from .viewer.viewer import Viewer

        return Viewer
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
