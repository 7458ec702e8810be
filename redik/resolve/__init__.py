"""Redundancy resolution: matrices in, joint increments out; no Pinocchio inside.

[`methods`][redik.resolve.methods] has one function per equation of the paper,
[`saturation`][redik.resolve.saturation] keeps a step within box bounds,
[`damped`][redik.resolve.damped] is the damped least-squares step of IK, and
[`linalg`][redik.resolve.linalg] the small compiled linear algebra under them all.
"""

from .methods import METHODS, RTOL, Method

__all__ = ["METHODS", "RTOL", "Method"]
