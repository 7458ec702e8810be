"""Robots: a Pinocchio model cut to the serial chain between a base and a tip.

:func:`load` accepts a URDF file or the name of an example-robot-data robot.
URDF files are checked with yourdfpy before Pinocchio builds them, so a
malformed file is reported by name with what is wrong in it.
"""

from __future__ import annotations

import contextlib
import io
import os
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..errors import ChainError, FrameNotFound, InvalidInput, RobotNotFound, URDFError

if TYPE_CHECKING:
    from .kinematics import Kinematics

# Pinocchio stores "no limit" as the largest double; anything this big is unbounded.
_UNBOUNDED = 1e300


class Robot:
    """A kinematic chain with its Pinocchio model, data and geometry.

    Attributes:
        model: the Pinocchio model; joints outside the chain are locked.
        data: the Pinocchio data that :class:`~redik.kinematics.Kinematics`
            fills; one per robot, shared by every task of that robot.
        visual_model, collision_model: Pinocchio geometry, or ``None``.
        name: the example-robot-data name or the URDF file stem.
        tip, base: the frames that bound the chain (``None`` if not cut).
        urdf_path: the URDF the model was built from.
        package_dirs: directories that resolve ``package://`` mesh paths.
        lower, upper: joint position limits (nq,); ``-inf``/``inf`` where a
            coordinate is unbounded (continuous joints, free-flyer rotations).
        limit_index: (nv,) for each tangent coordinate, the q coordinate whose
            limits bound it, ``-1`` where it is unbounded (see :mod:`redik.limits`).
        periodic: (nq,) which coordinates are revolute joints whose range spans
            a full turn, so that turning them by 2 pi changes no frame.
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
    ) -> None:
        self.model = model
        # Plain ints: reading them through the binding costs more than a step's arithmetic.
        self._nq = int(model.nq)
        self._nv = int(model.nv)
        self.data = model.createData()
        # Dynamics (gravity, inertia) run on their own data so that they never
        # overwrite the Jacobians the kinematics pass left in ``data``.
        self.dynamics_data = model.createData()
        self.visual_model = visual_model
        self.collision_model = collision_model
        self.name = name
        self.tip = tip
        self.base = base
        self.urdf_path = urdf_path
        self.package_dirs = tuple(package_dirs)
        self.lower, self.upper = _position_limits(model)
        self.limit_index = _limit_index(model, self.lower, self.upper)
        self.periodic = _periodic_mask(model, self.lower, self.upper)
        self._bounded = np.isfinite(self.lower) & np.isfinite(self.upper)
        # The Kinematics object whose configuration ``data`` currently holds.
        self.current: Kinematics | None = None
        self.solver_cache: OrderedDict[tuple[object, ...], Any] = OrderedDict()
        """Solver state built for this robot (the stacks of :func:`redik.step`), which goes with it."""

    def __getstate__(self) -> dict[str, object]:
        # Pinocchio data is scratch space: rebuilt on unpickling rather than shipped.
        state = self.__dict__.copy()
        for scratch in ("data", "dynamics_data", "current", "solver_cache"):
            state.pop(scratch)
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self.data = self.model.createData()
        self.dynamics_data = self.model.createData()
        self.current = None
        self.solver_cache = OrderedDict()

    def without_geometry(self) -> Robot:
        """A copy sharing this robot's model but no visual or collision geometry.

        What worker processes need: the kinematics, without the meshes that
        would make it hundreds of megabytes to pickle.
        """
        clone = Robot.__new__(Robot)
        clone.__setstate__({**self.__getstate__(), "visual_model": None, "collision_model": None})
        return clone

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
        """Names of the moving joints of the chain, base to tip."""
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
        return _find_frame(self.model, frame)

    def configuration(self, q: ArrayLike, name: str = "q", *, copy: bool = True) -> np.ndarray:
        """Validate a configuration: shape (nq,), finite, unit norms where required.

        Returns a new array, or with ``copy=False`` q itself when it needs no conversion.
        """
        q = _checks.vector(q, self.nq, name, copy=copy)
        # Only (cos, sin) pairs and quaternions have a norm to check, where nq != nv.
        if self._nq != self._nv and not pin.isNormalized(self.model, q, 1e-6):
            raise InvalidInput(
                f"{name} is not a valid configuration: the (cos, sin) pair of a "
                "continuous joint or the quaternion of a free-flyer must have unit norm"
            )
        return q

    def neutral(self) -> np.ndarray:
        """The neutral configuration (zero angles, identity rotations), shape (nq,)."""
        return np.array(pin.neutral(self.model))

    def random_configuration(self, rng: np.random.Generator | int | None = None) -> np.ndarray:
        """A configuration drawn uniformly within the joint limits, shape (nq,).

        Bounded coordinates are uniform between their limits. Unbounded joints
        (continuous, spherical, free-flyer) get a tangent displacement uniform
        in [-pi, pi] per degree of freedom from the neutral configuration.
        """
        generator = _checks.generator(rng)
        tangent = generator.uniform(-np.pi, np.pi, self.nv)
        q = np.array(pin.integrate(self.model, pin.neutral(self.model), tangent))
        bounded = self._bounded
        q[bounded] = generator.uniform(self.lower[bounded], self.upper[bounded])
        return q

    def integrate(self, q: ArrayLike, dq: ArrayLike) -> np.ndarray:
        """The configuration q (+) dq reached by moving along dq (nv,) for unit time."""
        q = self.configuration(q)
        dq = _checks.vector(dq, self.nv, "dq")
        return np.array(pin.integrate(self.model, q, dq))

    def difference(self, q0: ArrayLike, q1: ArrayLike) -> np.ndarray:
        """The tangent vector q1 (-) q0, shape (nv,)."""
        q0 = self.configuration(q0, "q0")
        q1 = self.configuration(q1, "q1")
        return np.array(pin.difference(self.model, q0, q1))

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


def _position_limits(model: pin.Model) -> tuple[np.ndarray, np.ndarray]:
    lower = np.array(model.lowerPositionLimit, dtype=float)
    upper = np.array(model.upperPositionLimit, dtype=float)
    for joint in model.joints[1:]:
        if joint.nq != joint.nv:
            # (cos, sin) pairs and quaternions: their stored limits only bound
            # the representation, not the motion.
            start = joint.idx_q
            lower[start : start + joint.nq] = -np.inf
            upper[start : start + joint.nq] = np.inf
    lower[lower <= -_UNBOUNDED] = -np.inf
    upper[upper >= _UNBOUNDED] = np.inf
    return lower, upper


def _limit_index(model: pin.Model, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """For each tangent coordinate, the q coordinate whose limits bound it, or -1.

    Returns an integer array (nv,). Entry ``v`` is ``-1`` when the joint has no
    position limit on that coordinate (continuous and free-flyer joints, or an
    infinite limit), so the step along it is unbounded.
    """
    index = np.full(model.nv, -1, dtype=np.int64)
    for joint in model.joints[1:]:
        if joint.nq != joint.nv:
            continue
        for offset in range(joint.nv):
            coordinate = joint.idx_q + offset
            if np.isfinite(lower[coordinate]) or np.isfinite(upper[coordinate]):
                index[joint.idx_v + offset] = coordinate
    return index


_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}


def _periodic_mask(model: pin.Model, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """Which q coordinates (nq,) are revolute joints whose range spans a full turn or more.

    Such a joint reaches every angle, and the forward kinematics does not
    change when it turns by 2 pi: its limits constrain the representation of
    the angle, not the arm's motion. :func:`redik.limits.position.wrap` exploits this.
    """
    mask = np.zeros(model.nq, dtype=np.bool_)
    for joint in model.joints[1:]:
        if joint.shortname() in _REVOLUTE:
            i = joint.idx_q
            mask[i] = bool(upper[i] - lower[i] >= 2.0 * np.pi)
    return mask


def bundled_robots() -> dict[str, Path]:
    """URDF files shipped with redik (the ``robots/`` folder), by name."""
    from importlib.resources import files

    folder = files("redik").joinpath("robots")
    return {
        entry.name[: -len(".urdf")]: Path(str(entry))
        for entry in folder.iterdir()
        if entry.name.endswith(".urdf")
    }


def _example_robot_names() -> list[str]:
    from example_robot_data.robots_loader import ROBOTS

    return sorted(ROBOTS)


def load(
    source: str | os.PathLike[str],
    tip: str | None = None,
    base: str | None = None,
    *,
    package_dirs: Sequence[str | os.PathLike[str]] = (),
    floating_base: bool = False,
) -> Robot:
    """Load a robot from a URDF file or by example-robot-data name.

    Args:
        source: path to a ``.urdf`` file, the name of a robot shipped with
            redik (``"planar_4r"``), or an example-robot-data name (``"panda"``).
        tip: frame at the end of the chain. With ``tip`` (and ``base``) the
            model is cut to the serial chain between them; every other joint
            is locked at the robot's reference configuration.
        base: frame at the start of the chain (default: the model's root).
            Joints above it are locked, so it stays fixed in the world.
        package_dirs: extra directories to resolve ``package://`` meshes.
        floating_base: put a free-flyer joint (``root_joint``, 7 coordinates,
            6 degrees of freedom) under the URDF's root link, for a legged or
            mobile robot. Robots of example-robot-data that have one (Talos,
            the quadrupeds) keep it without asking.

    Raises:
        InvalidInput: ``floating_base=True`` on a robot that already has one.
        RobotNotFound: ``source`` is neither a file nor a known robot name.
        URDFError: the file is missing or malformed.
        FrameNotFound: ``tip`` or ``base`` is not a frame of the robot.
        ChainError: ``base`` and ``tip`` do not bound a serial chain.
    """
    if not isinstance(source, (str, os.PathLike)):
        raise InvalidInput(f"source must be a URDF path or a robot name, got {source!r}")
    for role, frame in (("tip", tip), ("base", base)):
        if frame is not None and not isinstance(frame, str):
            raise InvalidInput(f"{role} must be a frame name (a string), got {frame!r}")
    if not isinstance(floating_base, bool):
        raise InvalidInput(f"floating_base must be True or False, got {floating_base!r}")
    text = os.fspath(source)
    path = Path(text)
    dirs = [os.fspath(d) for d in package_dirs]
    bundled = bundled_robots()
    if text in bundled and not path.exists():
        path = bundled[text]
    if path.suffix.lower() in {".urdf", ".xml"} or path.exists():
        model, visual, collision, reference, urdf_path = _from_urdf(path, dirs, floating_base)
        name = path.stem
    elif text in _example_robot_names():
        model, visual, collision, reference, urdf_path, dirs = _from_example_robot_data(text, floating_base)
        name = text
    else:
        raise RobotNotFound(text, [*bundled, *_example_robot_names()])
    if tip is not None or base is not None:
        model, visual, collision = _cut_chain(model, visual, collision, reference, tip, base)
    return Robot(
        model,
        name=name,
        visual_model=visual,
        collision_model=collision,
        tip=tip,
        base=base,
        urdf_path=urdf_path,
        package_dirs=dirs,
    )


def _from_urdf(
    path: Path, package_dirs: list[str], floating_base: bool = False
) -> tuple[pin.Model, pin.GeometryModel | None, pin.GeometryModel | None, np.ndarray, str]:
    where = os.fspath(path)
    _validate_urdf(path)
    try:
        with contextlib.redirect_stderr(io.StringIO()):
            if floating_base:
                model = pin.buildModelFromUrdf(where, pin.JointModelFreeFlyer())
            else:
                model = pin.buildModelFromUrdf(where)
    except Exception as exc:  # Boost.Python raises plain RuntimeError/ValueError.
        raise URDFError(where, f"Pinocchio cannot build a model from it ({exc})") from exc
    if floating_base:
        # A URDF whose root joint is "floating" would now stand on two free-flyers.
        _refuse_second_free_flyer(model, path.stem)
    dirs = [*package_dirs, os.fspath(path.parent)]
    visual = _geometry(model, where, pin.GeometryType.VISUAL, dirs)
    collision = _geometry(model, where, pin.GeometryType.COLLISION, dirs)
    return model, visual, collision, np.array(pin.neutral(model)), where


def _refuse_second_free_flyer(model: pin.Model, name: str) -> None:
    """Raise if a joint under the free-flyer just added (joint 1) is a free-flyer from the URDF."""
    for joint in range(2, model.njoints):
        if model.parents[joint] == 1 and model.joints[joint].shortname() == "JointModelFreeFlyer":
            raise InvalidInput(
                f"{name!r} already stands on a free-flyer ({model.names[joint]!r}): "
                "load it without floating_base=True"
            )


def _validate_urdf(path: Path) -> None:
    """Check a URDF before Pinocchio sees it: XML, then yourdfpy, then the link tree."""
    import xml.etree.ElementTree as ElementTree

    import yourdfpy

    where = os.fspath(path)
    if not path.is_file():
        raise URDFError(where, "is a directory, not a URDF file" if path.is_dir() else "no such file")
    try:
        root = ElementTree.parse(where).getroot()
    except ElementTree.ParseError as exc:
        raise URDFError(where, f"not well-formed XML ({exc})") from exc
    if root.tag != "robot":
        raise URDFError(where, f"the root element is <{root.tag}>, a URDF needs <robot>")
    try:
        urdf = yourdfpy.URDF.load(where, build_scene_graph=False, load_meshes=False)
    except Exception as exc:  # yourdfpy raises lxml, KeyError, ValueError...: report any.
        raise URDFError(where, f"not a valid URDF ({type(exc).__name__}: {exc})") from exc
    if not urdf.validate():
        problems = "; ".join(str(error) for error in urdf.errors) or "yourdfpy rejected it"
        raise URDFError(where, f"invalid URDF: {problems}")
    links = [link.name for link in urdf.robot.links]
    if not links:
        raise URDFError(where, "it defines no link")
    if len(set(links)) != len(links):
        raise URDFError(where, "two links share a name")
    parent_of: dict[str, str] = {}
    for joint in urdf.robot.joints:
        for role, link in (("parent", joint.parent), ("child", joint.child)):
            if link not in links:
                raise URDFError(where, f"joint {joint.name!r} has {role} link {link!r}, which is not defined")
        if joint.child in parent_of:
            raise URDFError(
                where, f"link {joint.child!r} is the child of two joints: the links do not form a tree"
            )
        parent_of[joint.child] = joint.name
    roots = [link for link in links if link not in parent_of]
    if len(roots) != 1:
        raise URDFError(where, f"the links must form one tree with one root, found roots {roots}")


def _geometry(
    model: pin.Model, path: str, kind: pin.GeometryType, dirs: list[str]
) -> pin.GeometryModel | None:
    # Geometry only matters to the viewer: a missing mesh must not stop the kinematics.
    try:
        return pin.buildGeomFromUrdf(model, path, kind, package_dirs=dirs)
    except Exception:  # Boost.Python: missing mesh files, unknown shapes.
        return None


def _from_example_robot_data(
    name: str, floating_base: bool = False
) -> tuple[pin.Model, pin.GeometryModel, pin.GeometryModel, np.ndarray, str, list[str]]:
    from example_robot_data.robots_loader import ROBOTS

    kind = ROBOTS[name]
    if floating_base and kind.free_flyer:
        raise InvalidInput(
            f"{name!r} already stands on a free-flyer (root_joint): load it without floating_base=True"
        )
    # The loaders build their robots on a free-flyer when their class says so.
    loader = type(kind.__name__, (kind,), {"free_flyer": True})() if floating_base else kind()
    wrapper = loader.robot
    reference = np.array(getattr(wrapper, "q0", pin.neutral(wrapper.model)))
    package_dirs = [os.fspath(Path(loader.model_path).resolve())]
    return (
        wrapper.model,
        wrapper.visual_model,
        wrapper.collision_model,
        reference,
        os.fspath(Path(loader.df_path).resolve()),
        package_dirs,
    )


# When a link and a joint share a name (common in URDFs), the name means the link.
_FRAME_PREFERENCE = (
    pin.FrameType.BODY,
    pin.FrameType.OP_FRAME,
    pin.FrameType.FIXED_JOINT,
    pin.FrameType.JOINT,
    pin.FrameType.SENSOR,
)


def _find_frame(model: pin.Model, name: str) -> int:
    """Index of the frame called ``name``, the link's if several frames share the name."""
    for kind in _FRAME_PREFERENCE:
        if model.existFrame(name, kind):
            return int(model.getFrameId(name, kind))
    raise FrameNotFound(name, [f.name for f in model.frames])


def _unique_joint_names(model: pin.Model) -> pin.Model:
    """A copy of the model whose joints no longer share a name with a link.

    Pinocchio 4.1's ``buildReducedModel`` looks frames up by name alone, and
    a locked joint becomes a frame named after the joint, so it fails when a
    joint and a link are both called, say, ``"gripper"`` (as in so100). Such a
    joint, and its joint frame, become ``"gripper_joint"``; the link keeps its name.
    """
    links = {frame.name for frame in model.frames if frame.type != pin.FrameType.JOINT}
    clashes = [j for j in range(1, model.njoints) if model.names[j] in links]
    if not clashes:
        return model
    model = model.copy()
    for joint in clashes:
        name = model.names[joint]
        for index, frame in enumerate(model.frames):
            if frame.name == name and frame.type == pin.FrameType.JOINT:
                renamed = frame.copy()
                renamed.name = f"{name}_joint"
                model.frames[index] = renamed
        model.names[joint] = f"{name}_joint"
    return model


def _frame_joint(model: pin.Model, frame: str) -> int:
    return int(model.frames[_find_frame(model, frame)].parentJoint)


def _cut_chain(
    model: pin.Model,
    visual: pin.GeometryModel | None,
    collision: pin.GeometryModel | None,
    reference: np.ndarray,
    tip: str | None,
    base: str | None,
) -> tuple[pin.Model, pin.GeometryModel | None, pin.GeometryModel | None]:
    if tip is None:
        raise ChainError(f"base={base!r} needs a tip: the chain runs from base to tip")
    tip_joint = _frame_joint(model, tip)
    path = []
    joint = tip_joint
    while joint != 0:
        path.append(joint)
        joint = int(model.parents[joint])
    if base is not None:
        base_joint = _frame_joint(model, base)
        if base_joint != 0 and base_joint not in path:
            raise ChainError(
                f"base {base!r} is not between the root and tip {tip!r}: the path "
                "from one to the other is not a serial chain"
            )
        path = path[: path.index(base_joint)] if base_joint != 0 else path
    if not path:
        raise ChainError(f"no moving joint lies between base {base!r} and tip {tip!r}")
    keep = set(path)
    locked = [j for j in range(1, model.njoints) if j not in keep]
    if not locked:
        return model, visual, collision
    model = _unique_joint_names(model)
    geometries = [g for g in (visual, collision) if g is not None]
    try:
        if not geometries:
            return pin.buildReducedModel(model, locked, reference), None, None
        reduced, reduced_geometries = pin.buildReducedModel(model, geometries, locked, reference)
    except Exception as exc:  # Boost.Python raises plain ValueError/RuntimeError.
        raise ChainError(f"Pinocchio cannot lock the joints outside the chain to {tip!r}: {exc}") from exc
    reduced_geometries = list(reduced_geometries)
    reduced_visual = reduced_geometries.pop(0) if visual is not None else None
    reduced_collision = reduced_geometries.pop(0) if collision is not None else None
    return reduced, reduced_visual, reduced_collision
