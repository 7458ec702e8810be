"""redik: redundant-manipulator inverse kinematics with best null-space projection.

An implementation on Pinocchio of Lenarcic, "Effective secondary task
execution of redundant manipulators": a primary task met through the weighted
pseudoinverse, and a secondary task executed in its null space by the best
projection, beside the gradient-projection and task-priority baselines.
"""

from typing import TYPE_CHECKING, Any

# pinocchio loads the coal and Boost.Serialization libraries that the compiled core links, by the
# names the core asks for; the core is then checked against the coal it finds (_check_compiled_core).
import pinocchio as _pinocchio  # noqa: F401

_UNBUILT = (
    "In a source tree that was not built, install it with `pip install -e .` from the clone, or, after "
    "`pip install .`, run from another folder than the clone's root (there the clone's redik/ folder, "
    "which has no compiled core, shadows the installed package); after an upgrade of pin or coal, "
    "reinstall redik (pip install --force-reinstall --no-deps redik) so that it is built against them"
)
try:
    from . import _native
except ImportError as _missing:
    raise ImportError(
        f"redik's compiled core (redik._native) cannot be imported from {__path__[0]}: {_missing}. {_UNBUILT}"
    ) from _missing
# An unbuilt source tree has redik/_native/ with the core's stubs only, which Python imports as an
# empty namespace package: no file of its own.
if getattr(_native, "__file__", None) is None:
    raise ImportError(f"redik's compiled core (redik._native) is not built in {__path__[0]}. {_UNBUILT}")


def _check_compiled_core() -> None:
    """Refuse a compiled core built against another coal release than the one installed: it links coal."""
    import coal

    built, installed = _native.COAL_VERSION.split(".")[:2], coal.__version__.split(".")[:2]
    if built != installed:
        raise ImportError(
            f"redik's compiled core was built against coal {_native.COAL_VERSION}, but coal "
            f"{coal.__version__} is installed: reinstall redik (pip install --force-reinstall --no-deps "
            "redik, or pip install -e . in a clone) so that it is built against it"
        )


_check_compiled_core()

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
    JointCentringTask,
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
    "JointCentringTask",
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
