"""The rclpy executors that ``redik ros`` spins its nodes with."""

from __future__ import annotations

from typing import Any

EXECUTORS = ("events", "single")
"""The executors ``redik ros`` can spin the node with."""


def executor(kind: str, context: Any) -> Any:
    """rclpy's EventsExecutor (``events``: its waits and dispatch in C++), or its SingleThreadedExecutor."""
    if kind == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor(context=context)
    from rclpy.executors import SingleThreadedExecutor

    return SingleThreadedExecutor(context=context)
