"""The meshcat browser view: robots, ghosts, animations, targets, loads and ellipsoids.

Importing this package is cheap; [`Viewer`][redik.viewer.viewer.Viewer] (and meshcat with it) loads
on first use, so that ``import redik`` and ``redik --help`` stay fast.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .viewer import Viewer

__all__ = ["Viewer"]


def __getattr__(name: str) -> Any:
    if name == "Viewer":
        from .viewer import Viewer

        return Viewer
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
