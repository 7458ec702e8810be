"""Solvers: one step, an iteration to convergence, many problems at once, IK, and tracking in time."""

from . import pickling  # noqa: F401  (registers how a Stack and a Controller pickle)
from .batch import BatchResult, solve_batch
from .calls import step
from .ik import IKResult, ik
from .ik_batch import IKBatchResult, ik_batch
from .options import Options
from .runs import LineSearch
from .solve import History, Result, solve
from .stack import Stack
from .step import Step
from .track import Controller, TrackResult, track

__all__ = [
    "BatchResult",
    "Controller",
    "History",
    "IKBatchResult",
    "IKResult",
    "LineSearch",
    "Options",
    "Result",
    "Stack",
    "Step",
    "TrackResult",
    "ik",
    "ik_batch",
    "solve",
    "solve_batch",
    "step",
    "track",
]
