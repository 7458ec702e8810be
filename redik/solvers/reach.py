r"""The reach phase of IK, compiled: Levenberg-Marquardt on a frame's pose or point, with restarts.

:func:`redik.ik` documents the algorithm. Everything of one solve runs in one
compiled call (``native/reach.hpp``): the trial steps, their kinematics, the
restarts and their random configurations. The kinematics come from one of
two sources, chosen by :func:`frame_kinematics`:

* a compiled chain, when every joint of the robot is revolute or prismatic
  (aligned with an axis or not) or an unbounded revolute joint, which covers
  the serial arms: the frame's placement is the product of the joint
  placements and joint motions along its support, ``oMf = prod_k (M_k
  exp(q_k S_k)) fMj``, and the world-aligned Jacobian column of a revolute
  joint with world axis ``a_k`` at ``o_k`` is ``(a_k x (p_f - o_k), a_k)``,
  ``(a_k, 0)`` for a prismatic one. These are Pinocchio's conventions
  (``LOCAL_WORLD_ALIGNED``), and the tests hold them to Pinocchio's own
  results on every arm of the zoo;
* Pinocchio itself through Python, for any other model (free-flyers,
  spherical or mimic joints): the same loop, each trial calling back into
  :class:`~redik.model.kinematics.Kinematics`.

The restarts draw their configurations from SplitMix64 (Steele, Lea and
Flood, OOPSLA 2014) seeded with one 64-bit integer, so a solve is a
deterministic function of its seed on every platform.
"""

from __future__ import annotations

import weakref
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple, cast

import numpy as np
import pinocchio as pin

from .. import _checks, _native
from ..errors import ChainError
from ..model.kinematics import Kinematics
from ..model.robot import Robot

_REVOLUTE, _PRISMATIC, _REVOLUTE_UNBOUNDED = 0, 1, 2
_AXES = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
# Pinocchio's joint names, by kind: aligned ones end with their axis letter.
_ALIGNED = {"JointModelR": _REVOLUTE, "JointModelP": _PRISMATIC, "JointModelRUB": _REVOLUTE_UNBOUNDED}
_UNALIGNED = {
    "JointModelRevoluteUnaligned": _REVOLUTE,
    "JointModelPrismaticUnaligned": _PRISMATIC,
    "JointModelRevoluteUnboundedUnaligned": _REVOLUTE_UNBOUNDED,
}


def frame_kinematics(robot: Robot, frame_id: int) -> _native.FrameKinematics:
    """The kinematics of one frame as the compiled loop reads it: a chain, or Pinocchio through Python."""
    model = robot.model
    moving = list(model.joints)[1:]
    joints = [_joint(joint) for joint in moving]
    if any(joint is None for joint in joints):
        return _native.PythonKinematics(*_callbacks(robot, frame_id), robot.neutral(), robot.nv)
    support = [int(j) - 1 for j in model.supports[model.frames[frame_id].parentJoint] if j > 0]
    placements = [placement.homogeneous for placement in list(model.jointPlacements)[1:]]
    return _native.Chain(
        kinds=np.array([joint[0] for joint in joints if joint], dtype=np.int64),
        axes=np.array([joint[1] for joint in joints if joint], dtype=float).reshape(-1, 3),
        q_index=np.array([joint.idx_q for joint in moving], dtype=np.int64),
        v_index=np.array([joint.idx_v for joint in moving], dtype=np.int64),
        placements=np.array(placements, dtype=float).reshape(-1, 4, 4),
        support=np.array(support, dtype=np.int64),
        frame=model.frames[frame_id].placement.homogeneous,
        neutral=robot.neutral(),
        nv=robot.nv,
    )


def _joint(joint: pin.JointModel) -> tuple[int, tuple[float, ...]] | None:
    """A joint's kind and unit axis in its own frame, or None for a joint the compiled chain lacks."""
    name = joint.shortname()
    if name in _UNALIGNED:
        axis = np.asarray(joint.extract().axis, dtype=float)
        return _UNALIGNED[name], tuple(axis / np.linalg.norm(axis))
    prefix, letter = name[:-1], name[-1:]
    if prefix in _ALIGNED and letter in _AXES:
        return _ALIGNED[prefix], _AXES[letter]
    return None


_Frame = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
_Integrate = Callable[[np.ndarray, np.ndarray], np.ndarray]


def _callbacks(robot: Robot, frame_id: int) -> tuple[_Frame, _Integrate]:
    """The frame's placement and Jacobian at q, and q (+) dq, from Pinocchio.

    They hold the robot weakly: the robot keeps them (in its solver cache),
    through compiled objects whose references the garbage collector cannot see.
    """
    model = robot.model
    owner = weakref.ref(robot)

    def frame(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        kinematics = Kinematics(cast(Robot, owner()), q)
        return kinematics.placement(frame_id).homogeneous, kinematics.jacobian(frame_id)

    def integrate(q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        return np.asarray(pin.integrate(model, q, dq))

    return frame, integrate


@dataclass(frozen=True)
class Attempt:
    """One descent: where it ended and the accepted iterates on the way."""

    q: np.ndarray
    """(nq,) the last accepted iterate."""
    energy: float
    """``E = 1/2 |r|^2`` there."""
    steps: int
    """Trial steps taken (one kinematics pass each)."""
    converged: bool
    """The residual is within tol."""
    iterates: np.ndarray
    """(k, nq) the accepted iterates, the start first."""
    norms: np.ndarray
    """(k,) their residual norms |r|."""


class Solved(NamedTuple):
    """A whole reach phase: the attempt it kept, what it cost, and the exact errors where it ends.

    A named tuple rather than a dataclass: it is built once per solve, where a
    microsecond counts.
    """

    q: np.ndarray
    """(nq,) the converged attempt's last iterate, or that of the attempt with the lowest E."""
    converged: bool
    """That attempt met the target within tol."""
    iterates: np.ndarray
    """(k, nq) its accepted iterates, its start first."""
    norms: np.ndarray
    """(k,) their residual norms |r|."""
    iterations: int
    """Trial steps of all attempts."""
    restarts: int
    """Restarts used."""
    position_error: float
    """|p(q) - p_target| in metres."""
    rotation_error: float
    """The rotation angle between the frame and the target in radians (0 for a point)."""


class Solutions(NamedTuple):
    """Many reach phases (:meth:`Reach.solve_batch`): one row per problem, as :class:`Solved` has it."""

    q: np.ndarray
    """(n, nq)"""
    converged: np.ndarray
    """(n,) bool"""
    iterations: np.ndarray
    """(n,)"""
    restarts: np.ndarray
    """(n,)"""
    position_error: np.ndarray
    """(n,) m"""
    rotation_error: np.ndarray
    """(n,) rad, zeros for points"""


class Reach:
    """Levenberg-Marquardt on the pose or the position of one frame, within the joint limits.

    Built once per robot, frame and tolerance (:func:`cached_reach`). Each
    call takes its target as ``T^{-1}`` flattened (16,) for a pose, or as the
    point (3,).

    Raises:
        ChainError: no joint of the robot moves the frame.
    """

    def __init__(self, robot: Robot, frame_id: int, tol: float) -> None:
        frame = robot.model.frames[frame_id]
        if frame.parentJoint == 0:
            raise ChainError(
                f"no joint of {robot.name!r} moves frame {frame.name!r}: it is fixed to the base, "
                "so it cannot be placed; choose a frame on the chain"
            )
        self.robot = robot
        self.frame_id = frame_id
        self.tol = tol
        # Full-turn joints are wrapped by whole turns instead of being stopped at a limit.
        index = robot.limit_index.copy()
        index[(index >= 0) & robot.periodic[np.maximum(index, 0)]] = -1
        self.kinematics = frame_kinematics(robot, frame_id)
        self._native = _native.Reach(self.kinematics, robot.lower, robot.upper, index, robot.periodic, tol)

    def descend(
        self,
        q: np.ndarray,
        target: np.ndarray,
        max_iter: int,
        clearance: _native.PythonClearance | None = None,
    ) -> Attempt:
        """One attempt from q (within the limits): until converged, stuck or ``max_iter`` trial steps.

        With a ``clearance`` (the collision limits of :func:`redik.ik`), a trial
        is accepted only if it also keeps the obstacles at their margins.
        """
        return Attempt(*self._native.descend(q, target, max_iter, clearance))

    def solve(
        self,
        q: np.ndarray,
        target: np.ndarray,
        max_iter: int,
        restarts: int,
        seed: int,
        clearance: _native.PythonClearance | None = None,
    ) -> Solved:
        """Bring q within the limits and descend from it, then from random configurations drawn from ``seed``.

        Stops at the first attempt that converges, or after ``restarts``
        restarts with the attempt of lowest E. With a ``clearance``, trials are
        accepted as in :meth:`descend` and restarts start only where it is
        clear; if none of 100 draws is, the restarts end.
        """
        return Solved._make(self._native.solve(q, target, max_iter, restarts, seed, clearance))

    def errors(self, q: np.ndarray, target: np.ndarray) -> tuple[float, float]:
        """The exact position error (m) and rotation angle error (rad, 0 for a point) at q."""
        return self._native.errors(q, target)

    def solve_batch(
        self,
        starts: np.ndarray,
        targets: np.ndarray,
        max_iter: int,
        restarts: int,
        seeds: np.ndarray,
        threads: int = 0,
    ) -> Solutions:
        """:meth:`solve` for each row of ``starts`` (n, nq), ``targets`` (n, 16) or (n, 3) and ``seeds`` (n,).

        The solves share out over ``threads`` threads without the GIL (``0``:
        as many as :func:`redik.resolve._kernel.set_threads` allows) when the
        kinematics are compiled, and run in turn otherwise; no iterates are
        kept. Each row is what :meth:`solve` gives for it.
        """
        return Solutions._make(self._native.solve_batch(starts, targets, max_iter, restarts, seeds, threads))


def cached_reach(robot: Robot, frame: str | int, tol: float) -> Reach:
    """The :class:`Reach` of a robot's frame at ``tol``, built on first use and kept with the robot.

    The key holds the types of ``frame`` and ``tol`` beside their values, so
    that ``tol=True`` never finds the Reach of ``tol=1``; an unhashable one
    gets a new Reach, whose checks raise.

    Raises:
        FrameNotFound: ``frame`` is not a frame of the robot.
        ChainError: no joint of the robot moves it.
        InvalidInput: ``tol`` is not a positive number.
    """
    key = (Reach, frame, type(frame), tol, type(tol))
    cache = robot.workspace.cache
    try:
        found = cache.get(key)
    except TypeError:
        return Reach(robot, robot.frame_id(frame), _checks.number(tol, "tol", positive=True))
    if found is None:
        found = cache[key] = Reach(robot, robot.frame_id(frame), _checks.number(tol, "tol", positive=True))
    return found
