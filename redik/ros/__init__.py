"""redik on ROS 2: `ControllerNode` runs redik's controller as a node (``redik ros``).

Needs the ``[ros]`` extra (``pip install "redik[ros]"``: rclpy and the message
packages, as wheels); ``import redik`` never imports this package, and this
package imports rclpy only when `ControllerNode` or
`FakeHardware` is first used. docs/ros.md describes the node.
"""

from __future__ import annotations

import importlib.util
from typing import TYPE_CHECKING, Any

from ..errors import RedikError

if TYPE_CHECKING:
    from .hardware import FakeHardware
    from .node import ControllerNode

__all__ = ["ControllerNode", "FakeHardware", "require"]


def require() -> None:
    """Raise a `redik.RedikError` that says how to install rclpy, if it is missing."""
    if importlib.util.find_spec("rclpy") is None:
        raise RedikError(
            'redik ros needs ROS 2 for Python: pip install "redik[ros]" (rclpy is not installed)'
        )


def __getattr__(name: str) -> Any:
    if name == "ControllerNode":
        require()
        from .node import ControllerNode

        return ControllerNode
    if name == "FakeHardware":
        require()
        from .hardware import FakeHardware

        return FakeHardware
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
