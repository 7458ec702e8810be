"""Loading robots: a URDF file, URDF text or an example-robot-data name, cut to a chain.

[`load`][] tells the three kinds of source apart; [`load_string`][] takes
URDF text only (ROS's ``robot_description``). Every URDF passes
[`redik.model.validation.validate`][redik.model.validation.validate] before Pinocchio parses it, and what
Pinocchio's C++ parser prints goes into the error when it fails. ``<mimic>``
joints become Pinocchio mimic joints. Robots pickle as their [`Source`][redik.model.robot.Source]
(registered with `copyreg` here), and [`restore`][redik.model.loading.restore] loads them again.
"""

from __future__ import annotations

import contextlib
import copyreg
import dataclasses
import functools
import hashlib
import os
import sys
import tempfile
import threading
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np
import pinocchio as pin

from ..errors import ChainError, InvalidInput, RobotNotFound, URDFError
from .robot import Robot, Source, find_frame, live
from .validation import Description, Mimic, validate

_T = TypeVar("_T")

#: How errors name a URDF given as text.
TEXT = "<URDF text>"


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
    """Load a robot from a URDF file, URDF text, or by name.

    Args:
        source: one of
            - URDF text, as ROS's ``robot_description`` holds it (a string
              that starts with ``<``);
            - a path to a URDF file: taken as a path when it ends in ``.urdf``
              or names an existing file (a folder never is);
            - the name of a robot shipped with redik (``"planar_4r"``) or of
              an example-robot-data robot (``"panda"``).
        tip: frame at the end of the chain. With ``tip`` (and ``base``) the
            model is cut to the serial chain between them; every other joint
            is locked at the robot's reference configuration.
        base: frame at the start of the chain (default: the model's root).
            Joints above it are locked, so it stays fixed in the world.
        package_dirs: a list of extra directories to resolve ``package://`` meshes.
        floating_base: put a free-flyer joint (``root_joint``, 7 coordinates,
            6 degrees of freedom) under the URDF's root link, for a legged or
            mobile robot. Robots of example-robot-data that have one (Talos,
            the quadrupeds) keep it without asking.

    Raises:
        InvalidInput: ``source`` is empty or not a string or path, or
            ``floating_base=True`` on a robot that already has one.
        RobotNotFound: ``source`` is neither a file nor a known robot name.
        URDFError: the file is missing, malformed, or fails validation
            ([`redik.model.validation`][redik.model.validation]).
        FrameNotFound: ``tip`` or ``base`` is not a frame of the robot.
        ChainError: ``base`` and ``tip`` do not bound a serial chain.
    """
    if isinstance(source, str) and source.lstrip().startswith("<"):
        return load_string(source, tip, base, package_dirs=package_dirs, floating_base=floating_base)
    if not isinstance(source, (str, os.PathLike)):
        raise InvalidInput(f"source must be a URDF path, URDF text or a robot name, got {source!r}")
    text = os.fspath(source)
    if not isinstance(text, str):
        raise InvalidInput(f"source must be a URDF path, URDF text or a robot name, got {source!r}")
    if not text.strip():
        raise InvalidInput("source is empty: give a URDF path, URDF text or a robot name such as 'panda'")
    cut = _source_arguments(tip, base, package_dirs, floating_base)
    path = Path(text)
    bundled = bundled_robots()
    if path.suffix.lower() == ".urdf" or path.is_file():
        return build(Source("file", os.path.abspath(path), *cut))
    if text in bundled:
        return build(Source("file", os.fspath(bundled[text]), *cut))
    if text in _example_robot_names():
        return build(Source("example", text, *cut))
    folder = (
        " (a folder of that name exists, but a folder is never taken for a URDF)" if path.is_dir() else ""
    )
    raise RobotNotFound(text, [*bundled, *_example_robot_names()], folder)


def load_string(
    text: str,
    tip: str | None = None,
    base: str | None = None,
    *,
    package_dirs: Sequence[str | os.PathLike[str]] = (),
    floating_base: bool = False,
) -> Robot:
    """Load a robot from URDF text, such as ROS's ``robot_description`` parameter.

    ``package://`` mesh paths resolve in ``package_dirs``. The other arguments
    and the errors are those of [`load`][redik.model.loading.load].
    """
    if not isinstance(text, str):
        raise InvalidInput(f"text must be URDF text (a string), got {type(text).__name__}")
    return build(Source("text", text, *_source_arguments(tip, base, package_dirs, floating_base)))


def _source_arguments(
    tip: object, base: object, package_dirs: object, floating_base: object
) -> tuple[str | None, str | None, tuple[str, ...], bool]:
    """The ``tip``, ``base``, ``package_dirs`` and ``floating_base`` of a [`Source`][], checked."""
    if not (tip is None or isinstance(tip, str)):
        raise InvalidInput(f"tip must be a frame name (a string), got {tip!r}")
    if not (base is None or isinstance(base, str)):
        raise InvalidInput(f"base must be a frame name (a string), got {base!r}")
    if isinstance(package_dirs, (str, bytes, os.PathLike)) or not isinstance(package_dirs, Sequence):
        raise InvalidInput(f"package_dirs must be a list of directories, got {package_dirs!r}")
    folders = []
    for position, folder in enumerate(package_dirs):
        path = os.fspath(folder) if isinstance(folder, (str, os.PathLike)) else None
        if not isinstance(path, str):
            raise InvalidInput(f"package_dirs[{position}] must be a directory path, got {folder!r}")
        folders.append(path)
    if not isinstance(floating_base, bool):
        raise InvalidInput(f"floating_base must be True or False, got {floating_base!r}")
    return tip, base, tuple(folders), floating_base


# Only one thread may point file descriptor 2 elsewhere at a time, and unpickling
# in two threads must not build one robot twice.
_STDERR = threading.Lock()
_RESTORE = threading.Lock()


def restore(token: str, source: Source) -> Robot:
    """Unpickle a robot: the live one with this token, or a new one loaded from ``source``."""
    with _RESTORE:
        return live(token) or build(source, token)


def _from_state(token: str, state: dict[str, Any]) -> Robot:
    """Unpickle a robot without a [`Source`][]: the live one, or one built from its model and geometry."""
    return live(token) or Robot(token=token, **state)


def _reduce(robot: Robot) -> tuple[Callable[..., Robot], tuple[object, ...]]:
    """How a Robot pickles: as its source (a few hundred bytes), with the token that makes it one robot.

    The source of a file holds the digest of the text it was built from, so
    that a process loading it again refuses a file changed since
    ([`build`][redik.model.loading.build]): it would have built another robot than the one in memory.

    A Robot built from a Pinocchio model has no source: it pickles its model and geometry.
    """
    if robot.source is not None:
        return restore, (robot.token, robot.source)
    state = {
        "model": robot.model,
        "name": robot.name,
        "visual_model": robot.visual_model,
        "collision_model": robot.collision_model,
        "tip": robot.tip,
        "base": robot.base,
        "urdf_path": robot.urdf_path,
        "package_dirs": robot.package_dirs,
    }
    return _from_state, (robot.token, state)


# Registered here, where robots are built, so that redik.model.robot need not know how.
copyreg.pickle(Robot, _reduce)


def build(source: Source, token: str | None = None) -> Robot:
    """Load the robot that ``source`` describes (for [`load`][] and [`restore`][])."""
    dirs = list(source.package_dirs)
    urdf_path: str | None
    digest = None
    if source.kind == "example":
        model, visual, collision, reference, urdf_path, dirs, description, digest = _from_example_robot_data(
            source.value, source.floating_base, source.digest
        )
        name = source.value
    else:
        urdf_path = source.value if source.kind == "file" else None
        if source.kind == "file":
            text, digest = _read_as_loaded(Path(source.value), source.digest)
        else:
            text = source.value
        description = validate(text, urdf_path or TEXT, 6 if source.floating_base else 0)
        root = (pin.JointModelFreeFlyer(),) if source.floating_base else ()
        model = _pinocchio(
            functools.partial(pin.buildModelFromXML, description.text, *root),
            urdf_path or TEXT,
            "build a model from it",
        )
        name = Path(urdf_path).stem if urdf_path is not None else description.name or "robot"
        if source.floating_base:
            # A URDF whose root joint is "floating" would now stand on two free-flyers.
            _refuse_second_free_flyer(model, name)
        if urdf_path is not None:
            dirs.append(os.fspath(Path(urdf_path).parent))
        visual = _geometry(model, description.text, pin.GeometryType.VISUAL, dirs)
        collision = _geometry(model, description.text, pin.GeometryType.COLLISION, dirs)
        reference = np.array(pin.neutral(model))
    # Some loaders of example-robot-data lock joints of their own (talos_legs): their mimics are gone.
    mimics = tuple(
        mimic
        for mimic in (() if description is None else description.mimics)
        if model.existJointName(mimic.joint) and model.existJointName(mimic.directing)
    )
    if source.tip is not None or source.base is not None:
        _follow_mimics(model, reference, mimics)
        model, visual, collision, mimics = _cut_chain(
            model, visual, collision, reference, mimics, source.tip, source.base
        )
    if mimics:
        model = _with_mimics(model, mimics, urdf_path or TEXT)
    return Robot(
        model,
        name=name,
        visual_model=visual,
        collision_model=collision,
        tip=source.tip,
        base=source.base,
        urdf_path=urdf_path,
        package_dirs=dirs,
        source=dataclasses.replace(source, digest=digest),
        token=token,
    )


def _read_as_loaded(path: Path, digest: str | None) -> tuple[str, str]:
    """The URDF text of a file and its SHA-256, refusing a text other than ``digest`` (if given).

    Raises:
        URDFError: the file cannot be read, or it changed since the robot with ``digest`` was loaded.
    """
    text = _read(path)
    now = hashlib.sha256(text.encode("utf-8")).hexdigest()
    if digest is not None and now != digest:
        raise URDFError(
            os.fspath(path),
            f"changed since the robot was loaded from it (SHA-256 {now[:12]}..., not {digest[:12]}...): "
            "it would give another robot than the one in memory. Load the robot again from the file "
            "as it is now, or restore the file",
        )
    return text, now


def _read(path: Path) -> str:
    where = os.fspath(path)
    try:
        return path.read_bytes().decode("utf-8")
    except IsADirectoryError as exc:
        raise URDFError(where, "is a directory, not a URDF file") from exc
    except FileNotFoundError as exc:
        raise URDFError(where, "no such file") from exc
    except UnicodeDecodeError as exc:
        raise URDFError(where, f"not UTF-8 text ({exc})") from exc
    except OSError as exc:
        raise URDFError(where, f"cannot be read ({exc.strerror})") from exc


class _Output:
    text = ""


@contextlib.contextmanager
def _captured_stderr(output: _Output) -> Iterator[None]:
    """Collect what is written to file descriptor 2 meanwhile into ``output.text``.

    Pinocchio's parser reports the reason of a failure on the C++ side's
    stderr, which Python's ``contextlib.redirect_stderr`` never sees; this
    points the descriptor itself at a temporary file.
    """
    with _STDERR, tempfile.TemporaryFile() as sink:
        sys.stderr.flush()
        try:
            saved = os.dup(2)
        except OSError:  # no descriptor 2 in this process: nothing to capture
            yield
            return
        os.dup2(sink.fileno(), 2)
        try:
            yield
        finally:
            sys.stderr.flush()
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            output.text = sink.read().decode("utf-8", errors="replace").strip()


def _pinocchio(call: Callable[[], _T], where: str, action: str) -> _T:
    """Run a Pinocchio parser call; its exceptions, and the errors it prints, become a URDFError.

    urdfdom, inside Pinocchio, prints some errors and carries on: a link whose
    ``<inertial>`` it cannot parse gets no mass, and the model still builds.
    """
    output = _Output()
    try:
        with _captured_stderr(output):
            result = call()
    except Exception as exc:  # Boost.Python raises plain RuntimeError/ValueError.
        printed = f"; it printed: {_messages(output.text)}" if output.text else ""
        raise URDFError(where, f"Pinocchio cannot {action} ({exc}){printed}") from exc
    if "Error" in output.text:
        raise URDFError(where, f"Pinocchio's URDF parser reports: {_messages(output.text)}")
    if output.text:  # a warning of a parse that succeeded: pass it on
        print(output.text, file=sys.stderr)
    return result


def _messages(printed: str) -> str:
    """urdfdom's messages on one line, without the C++ source locations it adds."""
    lines = (line.strip() for line in printed.splitlines())
    return "; ".join(
        line.removeprefix("Error:").strip() for line in lines if line and not line.startswith("at line ")
    )


def _geometry(
    model: pin.Model, text: str, kind: pin.GeometryType, dirs: list[str]
) -> pin.GeometryModel | None:
    # Geometry only matters to the viewer: a missing mesh must not stop the kinematics.
    try:
        return pin.buildGeomFromUrdfString(model, text, kind, package_dirs=dirs)
    except Exception:  # Boost.Python: missing mesh files, unknown shapes.
        return None


def _refuse_second_free_flyer(model: pin.Model, name: str) -> None:
    """Raise if a joint under the free-flyer just added (joint 1) is a free-flyer from the URDF."""
    for joint in range(2, model.njoints):
        if model.parents[joint] == 1 and model.joints[joint].shortname() == "JointModelFreeFlyer":
            raise InvalidInput(
                f"{name!r} already stands on a free-flyer ({model.names[joint]!r}): "
                "load it without floating_base=True"
            )


def _from_example_robot_data(
    name: str, floating_base: bool, digest: str | None
) -> tuple[
    pin.Model,
    pin.GeometryModel,
    pin.GeometryModel,
    np.ndarray,
    str,
    list[str],
    Description | None,
    str | None,
]:
    """What the example-robot-data loader builds, its URDF checked; ``digest``: as `_read_as_loaded`."""
    from example_robot_data.robots_loader import ROBOTS

    kind = ROBOTS[name]
    if floating_base and kind.free_flyer:
        raise InvalidInput(
            f"{name!r} already stands on a free-flyer (root_joint): load it without floating_base=True"
        )
    # The loaders build their robots on a free-flyer when their class says so.
    if floating_base:
        kind = type(kind.__name__, (kind,), {"free_flyer": True})
    loader = _pinocchio(kind, name, "load this example-robot-data robot")
    wrapper = loader.robot
    reference = np.array(getattr(wrapper, "q0", pin.neutral(wrapper.model)))
    urdf_path = os.fspath(Path(loader.df_path).resolve())
    # Its URDF passes the same checks as any other, which also read its <mimic> joints.
    root_dof = 6 if loader.free_flyer else 0
    description, now = None, None
    if urdf_path.endswith(".urdf"):
        text, now = _read_as_loaded(Path(urdf_path), digest)
        description = validate(text, urdf_path, root_dof)
    return (
        wrapper.model,
        wrapper.visual_model,
        wrapper.collision_model,
        reference,
        urdf_path,
        [os.fspath(Path(loader.model_path).resolve())],
        description,
        now,
    )


def _follow_mimics(model: pin.Model, reference: np.ndarray, mimics: Sequence[Mimic]) -> None:
    """Put each mimic joint where its directing joint puts it in the reference configuration, in place.

    The joints that a cut locks stay at the reference configuration: a
    locked mimic joint must stay where it follows its locked directing joint.
    """
    for mimic in mimics:
        joint = model.joints[model.getJointId(mimic.joint)]
        directing = model.joints[model.getJointId(mimic.directing)]
        reference[joint.idx_q] = mimic.multiplier * reference[directing.idx_q] + mimic.offset


def _with_mimics(model: pin.Model, mimics: Sequence[Mimic], where: str) -> pin.Model:
    """Turn joints of a model built without ``<mimic>`` into Pinocchio mimic joints.

    A mimic joint loses its coordinate: ``q[joint] = multiplier q[directing] +
    offset``. Its own limits then bound the directing joint.
    """
    for mimic in mimics:
        joint, directing = model.getJointId(mimic.joint), model.getJointId(mimic.directing)
        if joint < directing:
            raise URDFError(
                where,
                f"joint {mimic.joint!r} mimics {mimic.directing!r}, which comes after it in the kinematic "
                f"tree: Pinocchio {pin.__version__} cannot model that. Cut the chain with tip= so "
                "that both are locked, or remove the <mimic>",
            )
        model = _pinocchio(
            functools.partial(
                pin.transformJointIntoMimic, model, directing, joint, mimic.multiplier, mimic.offset
            ),
            where,
            f"make joint {mimic.joint!r} mimic {mimic.directing!r}",
        )
    lower, upper = np.array(model.lowerPositionLimit), np.array(model.upperPositionLimit)
    for mimic in mimics:
        if mimic.multiplier == 0.0:  # the mimic stays at its offset, whatever the directing joint does
            continue
        coordinate = model.joints[model.getJointId(mimic.directing)].idx_q
        ends = sorted((limit - mimic.offset) / mimic.multiplier for limit in (mimic.lower, mimic.upper))
        lower[coordinate] = max(lower[coordinate], ends[0])
        upper[coordinate] = min(upper[coordinate], ends[1])
        if lower[coordinate] > upper[coordinate]:
            raise URDFError(
                where,
                f"joint {mimic.joint!r} mimics {mimic.directing!r}, but no position of {mimic.directing!r} "
                f"keeps {mimic.joint!r} within its limits",
            )
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper
    return model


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
    return int(model.frames[find_frame(model, frame)].parentJoint)


def _cut_chain(
    model: pin.Model,
    visual: pin.GeometryModel | None,
    collision: pin.GeometryModel | None,
    reference: np.ndarray,
    mimics: Sequence[Mimic],
    tip: str | None,
    base: str | None,
) -> tuple[pin.Model, pin.GeometryModel | None, pin.GeometryModel | None, tuple[Mimic, ...]]:
    """Lock every joint off the chain from ``base`` to ``tip``; also return the mimics that still move.

    A mimic joint moves with its directing joint: it stays, even off the
    chain, when its directing joint does, and it is locked when that is.
    """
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
    followers = {model.getJointId(mimic.joint): mimic for mimic in mimics}
    keep = {j for j in path if j not in followers}
    moving = [mimic for mimic in mimics if model.getJointId(mimic.directing) in keep]
    keep |= {model.getJointId(mimic.joint) for mimic in moving}
    if not keep:
        raise ChainError(f"no moving joint lies between base {base!r} and tip {tip!r}")
    locked = [j for j in range(1, model.njoints) if j not in keep]
    if not locked:
        return model, visual, collision, tuple(moving)
    model = _unique_joint_names(model)
    geometries = [g for g in (visual, collision) if g is not None]
    try:
        if not geometries:
            return pin.buildReducedModel(model, locked, reference), None, None, tuple(moving)
        reduced, reduced_geometries = pin.buildReducedModel(model, geometries, locked, reference)
    except Exception as exc:  # Boost.Python raises plain ValueError/RuntimeError.
        raise ChainError(f"Pinocchio cannot lock the joints outside the chain to {tip!r}: {exc}") from exc
    reduced_geometries = list(reduced_geometries)
    reduced_visual = reduced_geometries.pop(0) if visual is not None else None
    reduced_collision = reduced_geometries.pop(0) if collision is not None else None
    return reduced, reduced_visual, reduced_collision, tuple(moving)
