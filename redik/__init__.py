"""redik: redundant-manipulator inverse kinematics with best null-space projection.

An implementation on Pinocchio of Lenarcic, "Effective secondary task
execution of redundant manipulators": a primary task met through the weighted
pseudoinverse, and a secondary task executed in its null space by the best
projection, beside the gradient-projection and task-priority baselines.
"""

from importlib.metadata import PackageNotFoundError, version
from typing import TYPE_CHECKING, Any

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
from .limits import Limit, PositionLimit, VelocityLimit
from .model import Kinematics, Robot, load, load_string, zoo
from .resolve import METHODS, Method
from .solvers import (
    BatchResult,
    History,
    IKResult,
    Options,
    Result,
    Stack,
    Step,
    ik,
    solve,
    solve_batch,
    step,
)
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
    "Limit",
    "ManipulabilityTask",
    "Method",
    "NumericalError",
    "Options",
    "PoseTask",
    "PositionLimit",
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
    "VelocityLimit",
    "Viewer",
    "ViewerError",
    "__version__",
    "ik",
    "load",
    "load_string",
    "secondary_ellipsoid",
    "solve",
    "solve_batch",
    "step",
    "zoo",
]


def __getattr__(name: str) -> Any:
    # The viewer brings meshcat, ZeroMQ and tornado, which the core never needs: load it on first use.
    if name == "Viewer":
        from .viewer.viewer import Viewer

        return Viewer
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
