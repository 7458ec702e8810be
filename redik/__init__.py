"""redik: redundant-manipulator inverse kinematics with best null-space projection.

An implementation on Pinocchio of Lenarcic, "Effective secondary task
execution of redundant manipulators": a primary task met through the weighted
pseudoinverse, and a secondary task executed in its null space by the best
projection, beside the gradient-projection and task-priority baselines.
"""

from typing import TYPE_CHECKING, Any

try:
    from . import _native  # noqa: F401  (checked first, for the error below)
except ImportError as _missing:
    raise ImportError(
        f"redik's compiled kernels (redik._native) are missing from {__path__[0]}: this is the redik/ "
        "folder of a source tree that was not built. Install it with `pip install -e .` from the clone, "
        "or run from another folder after `pip install .`"
    ) from _missing

from . import trajectory
from .ellipsoid import Ellipsoid, secondary_ellipsoid
from .errors import (
    ChainError,
    CollisionError,
    FrameNotFound,
    InvalidInput,
    NumericalError,
    RedikError,
    RedundancyWarning,
    RobotNotFound,
    URDFError,
    ViewerError,
)
from .limits import Collisions, Limit, PositionLimit, VelocityLimit
from .model import Kinematics, Robot, load, load_string, zoo
from .model.collision import Obstacle
from .plotting import plot_tracking
from .resolve import METHODS, Method
from .solvers import (
    BatchResult,
    Controller,
    History,
    IKBatchResult,
    IKResult,
    LineSearch,
    Options,
    Result,
    Stack,
    Step,
    TrackResult,
    ik,
    ik_batch,
    solve,
    solve_batch,
    step,
    track,
)
from .tasks import (
    ClearanceTask,
    ComTask,
    ContactTask,
    GravityTorqueTask,
    JointLimitTask,
    ManipulabilityTask,
    PoseTask,
    PositionTask,
    PostureTask,
    RelativePoseTask,
    StaticTorqueTask,
    Task,
    TaskValue,
)

if TYPE_CHECKING:
    from .viewer.viewer import Viewer

__all__ = [
    "METHODS",
    "BatchResult",
    "ChainError",
    "ClearanceTask",
    "CollisionError",
    "Collisions",
    "ComTask",
    "ContactTask",
    "Controller",
    "Ellipsoid",
    "FrameNotFound",
    "GravityTorqueTask",
    "History",
    "IKBatchResult",
    "IKResult",
    "InvalidInput",
    "JointLimitTask",
    "Kinematics",
    "Limit",
    "LineSearch",
    "ManipulabilityTask",
    "Method",
    "NumericalError",
    "Obstacle",
    "Options",
    "PoseTask",
    "PositionLimit",
    "PositionTask",
    "PostureTask",
    "RedikError",
    "RedundancyWarning",
    "RelativePoseTask",
    "Result",
    "Robot",
    "RobotNotFound",
    "Stack",
    "StaticTorqueTask",
    "Step",
    "Task",
    "TaskValue",
    "TrackResult",
    "URDFError",
    "VelocityLimit",
    "Viewer",
    "ViewerError",
    "__version__",
    "ik",
    "ik_batch",
    "load",
    "load_string",
    "plot_tracking",
    "secondary_ellipsoid",
    "solve",
    "solve_batch",
    "step",
    "track",
    "trajectory",
    "zoo",
]


def __getattr__(name: str) -> Any:
    # The viewer brings meshcat, ZeroMQ and tornado, which the core never needs: load it on first use.
    if name == "Viewer":
        from .viewer.viewer import Viewer

        return Viewer
    # importlib.metadata costs a tenth of the import of redik: read the version only when asked.
    if name == "__version__":
        from importlib.metadata import PackageNotFoundError, version

        try:
            return version("redik")
        except PackageNotFoundError:  # running from a source tree that is not installed
            return "0+unknown"
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
