"""Solvers: one step, an iteration to convergence, many problems at once, and IK."""

from .batch import BatchResult, solve_batch
from .ik import IKResult, ik
from .options import Options
from .solve import History, Result, solve
from .stack import Stack, Step, step

__all__ = [
    "BatchResult",
    "History",
    "IKResult",
    "Options",
    "Result",
    "Stack",
    "Step",
    "ik",
    "solve",
    "solve_batch",
    "step",
]
