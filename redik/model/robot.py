"""Robots: a Pinocchio model cut to the serial chain between a base and a tip.

[`redik.load`][] ([`redik.model.loading`][]) builds them. A [`Robot`][]
may be used from many threads at once: each thread computes in a kinematics
pass of its own ([`Workspace`][]). It pickles as where it came from ([`Source`][]),
and is loaded again on unpickling (see [`redik.model.loading`][redik.model.loading]).
"""

from __future__ import annotations

import threading
import uuid
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks, _native
from ..errors import FrameNotFound, InvalidInput
from .validation import MAX_DOF

if TYPE_CHECKING:
    from .kinematics import Kinematics


@dataclass(frozen=True)
class Source:
    """Where a robot came from: enough to load it again, which is what a [`Robot`][] pickles as."""

    kind: Literal["file", "text", "example"]
    """A URDF file, URDF text, or an example-robot-data robot."""
    value: str
    """The file's absolute path, the URDF text, or the example-robot-data name."""
    tip: str | None = None
    base: str | None = None
    package_dirs: tuple[str, ...] = ()
    floating_base: bool = False
    """A free-flyer was put under the URDF's root link."""
    digest: str | None = None
    """The SHA-256 of the URDF text read from the file (or example-robot-data's), once loaded: a
    process that loads the robot again refuses a file that no longer holds that text."""


class Workspace(threading.local):
    """One thread's scratch space for a robot: a compiled kinematics pass and state no other thread touches.

    Being a ``threading.local``, each thread that reads an attribute gets its
    own, built on its first access.

    Attributes:
        kinematics: the compiled pass (``redik._native.model.Kinematics``) that
            [`Kinematics`][redik.model.kinematics.Kinematics] computes in; its ``stamp``
            says which configuration it holds.
        cache: what solvers build for this robot and keep (the stacks of
            [`redik.step`][redik.solvers.calls.step]).
    """

    def __init__(self, native: _native.model.Robot) -> None:
        self.kinematics = _native.model.Kinematics(native)
        self.cache: dict[object, Any] = {}


# Every Robot of this process by token, so that unpickling a robot that is alive here returns it.
_LIVE: weakref.WeakValueDictionary[str, Robot] = weakref.WeakValueDictionary()


class Robot:
    """A kinematic chain with its Pinocchio model and geometry.

    Attributes:
        model: the Pinocchio model; joints outside the chain are locked.
        native: the model as the compiled core holds it.
        workspace: the kinematics pass that [`Kinematics`][redik.model.kinematics.Kinematics]
            fills, one per thread ([`Workspace`][redik.model.robot.Workspace]).
        visual_model, collision_model: Pinocchio geometry, or ``None``.
        name: the example-robot-data name, the URDF file stem or the ``<robot name>``.
        tip, base: the frames that bound the chain (``None`` if not cut).
        urdf_path: the URDF file the model was built from (``None`` for URDF text).
        package_dirs: directories that resolve ``package://`` mesh paths.
        source: where the robot came from, to load it again (``None`` for a
            Robot built from a model: it then pickles its model and geometry).
        lower, upper: joint position limits (nq,), read-only (neither writable nor
            rebindable: the compiled core reads its own copy); ``-inf``/``inf`` where a
            coordinate is unbounded (continuous joints, free-flyer rotations).
        limit_index: (nv,) for each tangent coordinate, the q coordinate whose
            limits bound it, ``-1`` where it is unbounded (see `redik.limits`).
        periodic: (nq,) which coordinates are revolute joints whose range spans
            a full turn, so that turning them by 2 pi changes no frame.
        mimic_joints: names of the joints that follow another (URDF ``<mimic>``).

    Raises:
        InvalidInput: the model is one that [`redik.load`][redik.load] refuses as a
            URDF (see [`check_model`][redik.model.robot.check_model]), or an argument has the wrong type.
    """

    def __init__(
        self,
        model: pin.Model,
        *,
        name: str,
        visual_model: pin.GeometryModel | None = None,
        collision_model: pin.GeometryModel | None = None,
        tip: str | None = None,
        base: str | None = None,
        urdf_path: str | None = None,
        package_dirs: Sequence[str] = (),
        source: Source | None = None,
        token: str | None = None,
    ) -> None:
        if not isinstance(name, str):
            raise InvalidInput(f"name must be a string, got {name!r}")
        check_model(model, name)
        for label, geometry in (("visual_model", visual_model), ("collision_model", collision_model)):
            if not (geometry is None or isinstance(geometry, pin.GeometryModel)):
                raise InvalidInput(
                    f"{label} must be a pinocchio.GeometryModel or None, got {type(geometry).__name__}"
                )
        self.model = model
        self.native = compiled_model(model, name)
        """The model as the compiled core holds it (``redik._native.model.Robot``)."""
        # Plain ints: reading them through the binding costs more than a step's arithmetic.
        self._nq = int(model.nq)
        self._nv = int(model.nv)
        self.workspace = Workspace(self.native)
        self.visual_model = visual_model
        self.collision_model = collision_model
        self.name = name
        self.tip = tip
        self.base = base
        self.urdf_path = urdf_path
        self.package_dirs = tuple(package_dirs)
        self.source = source
        # Read-only, and not rebindable: the compiled core keeps its own copy, which every step reads.
        self._lower = _read_only(self.native.lower)
        self._upper = _read_only(self.native.upper)
        self._limit_index = _read_only(self.native.limit_index.astype(np.int64))
        self._periodic = _read_only(self.native.periodic)
        self.mimic_joints = tuple(model.names[int(j)] for j in model.mimicking_joints)
        self._bounded = np.isfinite(self.lower) & np.isfinite(self.upper)
        self._token = token or uuid.uuid4().hex
        _LIVE[self._token] = self

    @property
    def lower(self) -> np.ndarray:
        """(nq,) the lower joint position limits, read-only; ``-inf`` where unbounded."""
        return self._lower

    @property
    def upper(self) -> np.ndarray:
        """(nq,) the upper joint position limits, read-only; ``inf`` where unbounded."""
        return self._upper

    @property
    def limit_index(self) -> np.ndarray:
        """(nv,) the q coordinate whose limits bound each tangent coordinate, ``-1`` where none."""
        return self._limit_index

    @property
    def periodic(self) -> np.ndarray:
        """(nq,) which coordinates are revolute joints whose range spans a full turn."""
        return self._periodic

    def without_geometry(self) -> Robot:
        """A robot sharing this one's model but no visual or collision geometry.

        It has no [`Source`][redik.model.robot.Source] (loading that again would bring the meshes
        back), so it pickles its model: 23 kB for the Panda rather than 200 bytes.
        """
        return Robot(
            self.model,
            name=self.name,
            tip=self.tip,
            base=self.base,
            urdf_path=self.urdf_path,
            package_dirs=self.package_dirs,
        )

    def __deepcopy__(self, memo: dict[int, object]) -> Robot:
        """An independent robot: its own model and geometry, a token of its own."""
        copy = Robot(
            self.model.copy(),
            name=self.name,
            visual_model=None if self.visual_model is None else self.visual_model.copy(),
            collision_model=None if self.collision_model is None else self.collision_model.copy(),
            tip=self.tip,
            base=self.base,
            urdf_path=self.urdf_path,
            package_dirs=self.package_dirs,
            source=self.source,
        )
        memo[id(self)] = copy
        return copy

    @property
    def token(self) -> str:
        """What identifies this robot in its pickles: unpickled where it lives, they return it."""
        return self._token

    @property
    def nq(self) -> int:
        """Size of a configuration vector q."""
        return self._nq

    @property
    def nv(self) -> int:
        """Size of a tangent vector dq: the number of degrees of freedom."""
        return self._nv

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the model."""
        return [frame.name for frame in self.model.frames]

    @property
    def joint_names(self) -> list[str]:
        """Names of the joints of the chain, base to tip (mimic joints included)."""
        return list(self.model.names)[1:]

    def __repr__(self) -> str:
        chain = f", base={self.base!r}" if self.base else ""
        chain += f", tip={self.tip!r}" if self.tip else ""
        return f"Robot({self.name!r}{chain}, nq={self.nq}, nv={self.nv})"

    def frame_id(self, frame: str | int) -> int:
        """Index of a frame given by name (or already by index)."""
        if isinstance(frame, (int, np.integer)) and not isinstance(frame, bool):
            if 0 <= frame < self.model.nframes:
                return int(frame)
            raise FrameNotFound(frame, self.frame_names)
        if not isinstance(frame, str):
            raise FrameNotFound(frame, self.frame_names)
        return find_frame(self.model, frame)

    def configuration(self, q: ArrayLike, name: str = "q", *, copy: bool = True) -> np.ndarray:
        """Validate a configuration: shape (nq,), finite, unit norms where required.

        Returns a new array, or with ``copy=False`` q itself when it needs no conversion.
        """
        q = _checks.vector(q, self.nq, name, copy=copy)
        # Only (cos, sin) pairs and quaternions have a norm to check, where nq != nv.
        if self._nq != self._nv and not self.native.normalized(q, 1e-6):
            raise InvalidInput(
                f"{name} is not a valid configuration: the (cos, sin) pair of a "
                "continuous joint or the quaternion of a free-flyer must have unit norm"
            )
        return q

    def neutral(self) -> np.ndarray:
        """The neutral configuration (zero angles, identity rotations), shape (nq,)."""
        return self.native.neutral()

    def random_configuration(self, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """A configuration drawn uniformly within the joint limits, shape (nq,).

        Bounded coordinates are uniform between their limits. Unbounded joints
        (continuous, spherical, free-flyer) get a tangent displacement uniform
        in [-pi, pi] per degree of freedom from the neutral configuration.
        """
        generator = _checks.generator(rng)
        tangent = generator.uniform(-np.pi, np.pi, self.nv)
        q = self.native.integrate(self.native.neutral(), tangent)
        bounded = self._bounded
        q[bounded] = generator.uniform(self.lower[bounded], self.upper[bounded])
        return q

    def integrate(self, q: ArrayLike, dq: ArrayLike) -> np.ndarray:
        """The configuration q (+) dq reached by moving along dq (nv,) for unit time."""
        q = self.configuration(q)
        dq = _checks.vector(dq, self.nv, "dq")
        return self.native.integrate(q, dq)

    def difference(self, q0: ArrayLike, q1: ArrayLike) -> np.ndarray:
        """The tangent vector q1 (-) q0, shape (nv,)."""
        q0 = self.configuration(q0, "q0")
        q1 = self.configuration(q1, "q1")
        return self.native.difference(q0, q1)

    def within_limits(self, q: ArrayLike, tol: float = 0.0) -> bool:
        """Whether q respects every position limit, with slack ``tol``."""
        q = self.configuration(q)
        tol = _checks.number(tol, "tol", minimum=0.0)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    def kinematics(self, q: ArrayLike) -> Kinematics:
        """Compute the kinematics at q once, for every task to share."""
        from .kinematics import Kinematics

        return Kinematics(self, self.configuration(q))

    def frame_placement(self, q: ArrayLike, frame: str | int) -> pin.SE3:
        """World placement of a frame at configuration q."""
        return self.kinematics(q).placement(self.frame_id(frame)).copy()


def check_model(model: object, name: str) -> None:
    """Refuse a Pinocchio model that [`redik.load`][redik.load] would refuse as a URDF.

    A URDF passes [`redik.model.validation`][redik.model.validation] before Pinocchio builds its
    model; a model built otherwise meets the same conditions here, for the
    same reasons: without a moving joint the first Jacobian crashes the
    interpreter, a NaN, a shear or a non-unit axis gives placements that are no
    rigid motions, limits the wrong way round or a negative mass give wrong
    numbers without a word, and more than `MAX_DOF`
    degrees of freedom ask for Pinocchio data of many gigabytes.

    Raises:
        InvalidInput: naming the joint or frame and what is wrong with it.
    """
    if not isinstance(model, pin.Model):
        raise InvalidInput(f"a Robot needs a pinocchio.Model, got {type(model).__name__}")
    if model.nv == 0:
        raise InvalidInput(
            f"model {name!r} has no moving joint: a robot needs at least one joint that is not fixed"
        )
    if model.nv > MAX_DOF:
        raise InvalidInput(
            f"model {name!r} has {model.nv} degrees of freedom, more than the {MAX_DOF} redik loads: "
            f"Pinocchio's Data holds (nv, nv, nv) tensors, 64 nv^3 bytes ({64 * model.nv**3 / 1e9:.3g} GB)"
        )
    for joint in range(1, model.njoints):
        label = f"model {name!r}: joint {model.names[joint]!r}"
        _check_placement(model.jointPlacements[joint], f"{label} placement")
        axis = getattr(model.joints[joint].extract(), "axis", None)
        if axis is not None and not abs(float(np.linalg.norm(axis)) - 1.0) <= 1e-9:
            raise InvalidInput(f"{label} has the axis {np.asarray(axis).tolist()}: it must be a unit vector")
        _check_inertia(model.inertias[joint], label)
        _check_limits(model, joint, label)
    for frame in model.frames:
        _check_placement(frame.placement, f"model {name!r}: frame {frame.name!r} placement")


def _check_placement(placement: pin.SE3, name: str) -> None:
    _checks.finite(np.asarray(placement.translation), f"{name} (translation)")
    _checks.rotation(np.asarray(placement.rotation), name)


def _check_inertia(inertia: pin.Inertia, label: str) -> None:
    """The body a joint moves has a finite mass >= 0 and a positive semi-definite inertia, as a URDF link."""
    mass = float(inertia.mass)
    if not mass >= 0.0:
        raise InvalidInput(f"{label} moves a mass of {mass} kg, which is negative or not a number")
    rotational = np.asarray(inertia.inertia)
    _checks.finite(rotational, f"{label} inertia")
    _checks.finite(np.asarray(inertia.lever), f"{label} centre of mass")
    lowest = float(np.linalg.eigvalsh(rotational)[0])
    if lowest < -1e-12 * max(float(np.abs(rotational).max()), 1.0):
        raise InvalidInput(
            f"{label} moves an inertia that is not positive semi-definite "
            f"(its smallest eigenvalue is {lowest:.3g})"
        )


def _check_limits(model: pin.Model, joint: int, label: str) -> None:
    """The joint's position limits are not NaN and lower <= upper; its speed and effort limits are >= 0."""
    positions = slice(model.idx_qs[joint], model.idx_qs[joint] + model.nqs[joint])
    lower, upper = (
        np.asarray(model.lowerPositionLimit)[positions],
        np.asarray(model.upperPositionLimit)[positions],
    )
    if np.isnan(lower).any() or np.isnan(upper).any():
        raise InvalidInput(f"{label} has a position limit that is NaN (lower {lower}, upper {upper})")
    if (lower > upper).any():
        raise InvalidInput(f"{label} has a lower position limit above its upper one ({lower} > {upper})")
    rates = slice(model.idx_vs[joint], model.idx_vs[joint] + model.nvs[joint])
    for kind, values in (("velocity", model.velocityLimit), ("effort", model.effortLimit)):
        limit = np.asarray(values)[rates]
        if not (limit >= 0.0).all():
            raise InvalidInput(f"{label} has the {kind} limit {limit}, which is negative or NaN")


def live(token: str) -> Robot | None:
    """The robot of this process that carries ``token``, if it is still alive."""
    return _LIVE.get(token)


def compiled_model(model: pin.Model, name: str) -> _native.model.Robot:
    """The compiled core's copy of a model, from ``model.saveToString()``, checked to place every frame alike.

    The text crosses from the Pinocchio that Python imports to the one compiled
    into redik; the two agree on its format when they are of one release, and
    the check (every frame's placement at a random configuration, to 1e-12 m)
    refuses a model that they would read otherwise.

    Raises:
        InvalidInput: the compiled core reads the model otherwise than Pinocchio.
    """
    native = _native.model.Robot(model.saveToString())
    q = pin.randomConfiguration(model, *_finite_box(model))
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    kinematics = _native.model.Kinematics(native)
    kinematics.compute(q)
    for index, placement in enumerate(data.oMf):
        if not np.allclose(kinematics.placement(index), placement.homogeneous, rtol=0.0, atol=1e-12):
            raise InvalidInput(
                f"redik's compiled core (Pinocchio {_native.PINOCCHIO_VERSION}) reads the model of {name!r} "
                f"otherwise than the Pinocchio {pin.__version__} that Python imports (frame "
                f"{model.frames[index].name!r}): reinstall redik against it (pip install --force-reinstall "
                "--no-deps --no-binary redik redik, or pip install -e . in a clone)"
            )
    return native


def _finite_box(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    """Position limits where pin.randomConfiguration can draw: the stored ones, within +-pi."""
    return np.clip(model.lowerPositionLimit, -np.pi, np.pi), np.clip(model.upperPositionLimit, -np.pi, np.pi)


def _read_only(array: np.ndarray) -> np.ndarray:
    array.flags.writeable = False
    return array


# When a link and a joint share a name (common in URDFs), the name means the link.
_FRAME_PREFERENCE = (
    pin.FrameType.BODY,
    pin.FrameType.OP_FRAME,
    pin.FrameType.FIXED_JOINT,
    pin.FrameType.JOINT,
    pin.FrameType.SENSOR,
)


def find_frame(model: pin.Model, name: str) -> int:
    """Index of the frame called ``name``, the link's if several frames share the name."""
    for kind in _FRAME_PREFERENCE:
        if model.existFrame(name, kind):
            return int(model.getFrameId(name, kind))
    raise FrameNotFound(name, [f.name for f in model.frames])
