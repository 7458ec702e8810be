"""Redundancy resolution: matrices in, joint increments out; no Pinocchio inside.

:mod:`~redik.resolve.methods` has one function per equation of the paper,
:mod:`~redik.resolve.saturation` keeps a step within box bounds,
:mod:`~redik.resolve.damped` is the damped least-squares step of IK, and
:mod:`~redik.resolve.linalg` the small compiled linear algebra under them all.
"""

from .methods import METHODS, RTOL, Method

__all__ = ["METHODS", "RTOL", "Method"]
