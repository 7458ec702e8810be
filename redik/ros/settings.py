"""The node's parameters: their names, defaults and meaning, and `Settings`, their checked values.

This module knows nothing of ROS: `redik.ros.node.ControllerNode`
declares `PARAMETERS` and hands their values to `Settings.parse`,
which refuses a bad value with an `redik.InvalidInput` naming the
parameter. What only the robot can tell (the length of ``posture``, the
frames) is checked when the settings are built on it (`redik.ros.plan`).
"""

from __future__ import annotations

import array
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .. import METHODS, InvalidInput, Method

SECONDARIES = ("none", "posture", "joint_centring", "static_torque", "clearance")
"""The lower-priority goals the node can serve with the redundancy."""
COMMAND_INTERFACES = ("position", "trajectory")
"""``position``: std_msgs/Float64MultiArray; ``trajectory``: trajectory_msgs/JointTrajectory."""
OBSTACLE_TYPES = ("sphere", "box", "capsule", "mesh")


@dataclass(frozen=True)
class Declared:
    """One parameter of the node: its name, default, meaning, and whether it may change while it runs."""

    name: str
    default: Any
    description: str
    read_only: bool = False


PARAMETERS: tuple[Declared, ...] = (
    Declared("robot_description", "", "URDF text; empty: read it from robot_description_topic", True),
    Declared(
        "robot_description_topic",
        "/robot_description",
        "std_msgs/String topic of the URDF (transient local), when robot_description is empty",
        True,
    ),
    Declared("package_dirs", [], "folders that resolve package:// mesh paths (then ROS_PACKAGE_PATH)", True),
    Declared(
        "base", "", "the frame that starts the chain and the frame of targets; empty: the URDF's root", True
    ),
    Declared("tip", "", "the frame that ends the chain: the hand the targets move", True),
    Declared("rate", 200.0, "control rate, Hz", True),
    Declared(
        "command_interface", "position", "position (Float64MultiArray) or trajectory (JointTrajectory)", True
    ),
    Declared("commands_topic", "/forward_position_controller/commands", "where position commands go", True),
    Declared(
        "trajectory_topic", "/joint_trajectory_controller/joint_trajectory", "where trajectories go", True
    ),
    Declared("joint_states_topic", "/joint_states", "sensor_msgs/JointState input", True),
    Declared("status_rate", 10.0, "how often ~/status and ~/markers are published, Hz", True),
    Declared("method", "best", "null-space method: best, gradient or priority"),
    Declared("secondary", "joint_centring", "none, posture, joint_centring, static_torque or clearance"),
    Declared("posture", [], "posture secondary: the reference (nq values); []: the start"),
    Declared("load", [0.0, 0.0, -10.0], "static_torque secondary: the force at the tip, N, base axes"),
    Declared("kp", 50.0, "primary gain, 1/s: the tracking error falls as exp(-kp t)"),
    Declared("ks", 1.0, "secondary gain, 1/s"),
    Declared("damping", 0.0, "damped least squares lambda of every pseudoinverse"),
    Declared("position_limits", True, "keep the joints within the URDF's position limits"),
    Declared("velocity_limits", [], "joint speeds, rad/s or m/s, one or one per joint; []: the URDF's"),
    Declared("acceleration_limits", [], "joint accelerations, one or one per joint; []: none"),
    Declared("obstacle_names", [], "the obstacles, each described by obstacles.NAME.* parameters", True),
    Declared("margin", 0.02, "the clearance every pair keeps, m"),
    Declared("influence", 0.10, "the distance within which pairs are constrained, m"),
    Declared("self_collisions", False, "also keep the robot's links apart (SRDF pairs)"),
    Declared("linear_speed", 0.25, "the speed of the motion to a new target, m/s"),
    Declared("angular_speed", 1.0, "its angular speed, rad/s"),
    Declared("position_tolerance", 0.001, "a target is reached within this distance, m"),
    Declared("orientation_tolerance", 0.01, "and within this angle, rad"),
    Declared("state_timeout", 0.1, "joint states older than this hold the arm, s"),
)
"""Every parameter of the node but the obstacles'."""

OBSTACLE_FIELDS: tuple[Declared, ...] = (
    Declared("type", "", "sphere, box, capsule or mesh"),
    Declared("position", [0.0, 0.0, 0.0], "the centre (a mesh: its frame), m, base frame"),
    Declared("orientation", [0.0, 0.0, 0.0, 1.0], "a quaternion x, y, z, w"),
    Declared("radius", 0.0, "sphere and capsule, m"),
    Declared("size", [0.0, 0.0, 0.0], "box: side lengths along its axes, m"),
    Declared("length", 0.0, "capsule: the length of its segment, along its z axis, m"),
    Declared("mesh", "", "mesh: the file (STL, OBJ, DAE...)"),
    Declared("scale", 1.0, "mesh: a factor for its coordinates"),
)
"""The parameters ``obstacles.NAME.FIELD`` of each obstacle named in ``obstacle_names``."""


def defaults() -> dict[str, Any]:
    """Every parameter of `PARAMETERS` at its default value, by name."""
    return {item.name: item.default for item in PARAMETERS}


def obstacle_parameter(name: str, field: str) -> str:
    """The parameter name of one field of an obstacle."""
    return f"obstacles.{name}.{field}"


@dataclass(frozen=True)
class ObstacleSpec:
    """One obstacle as the parameters describe it, in the base frame."""

    name: str
    type: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]
    """A unit quaternion (x, y, z, w)."""
    radius: float
    size: tuple[float, float, float]
    length: float
    mesh: str
    scale: float


@dataclass(frozen=True)
class Settings:
    """The node's parameters, checked: see `PARAMETERS` for what each means."""

    robot_description: str
    robot_description_topic: str
    package_dirs: tuple[str, ...]
    base: str
    tip: str
    rate: float
    command_interface: str
    commands_topic: str
    trajectory_topic: str
    joint_states_topic: str
    status_rate: float
    method: Method
    secondary: str
    posture: tuple[float, ...]
    load: tuple[float, float, float]
    kp: float
    ks: float
    damping: float
    position_limits: bool
    velocity_limits: tuple[float, ...]
    acceleration_limits: tuple[float, ...]
    obstacles: tuple[ObstacleSpec, ...]
    margin: float
    influence: float
    self_collisions: bool
    linear_speed: float
    angular_speed: float
    position_tolerance: float
    orientation_tolerance: float
    state_timeout: float

    @property
    def dt(self) -> float:
        """The control period, s."""
        return 1.0 / self.rate

    @classmethod
    def parse(cls, values: Mapping[str, Any]) -> Settings:
        """Check every parameter's value; ``values`` maps the names of `PARAMETERS` and of the obstacles.

        Raises:
            InvalidInput: a value of the wrong type or out of range, named by its parameter.
        """
        text = {name: _text(values[name], name) for name in _TEXTS}
        rate = _number(values["rate"], "rate", positive=True)
        kp = _number(values["kp"], "kp", minimum=0.0)
        ks = _number(values["ks"], "ks", minimum=0.0)
        for gain, value in (("kp", kp), ("ks", ks)):
            if value / rate > 1.0:
                raise InvalidInput(
                    f"{gain}={value:g} 1/s is more than the rate ({rate:g} Hz): a period would correct "
                    f"more than the whole error; give {gain} <= rate"
                )
        margin = _number(values["margin"], "margin", minimum=0.0)
        influence = _number(values["influence"], "influence", positive=True)
        if not influence > margin:
            raise InvalidInput(f"influence ({influence:g} m) must be greater than margin ({margin:g} m)")
        names = _names(values["obstacle_names"])
        settings = cls(
            **text,
            package_dirs=tuple(_texts(values["package_dirs"], "package_dirs")),
            rate=rate,
            status_rate=_number(values["status_rate"], "status_rate", positive=True),
            method=_choice(values["method"], "method", METHODS),  # type: ignore[arg-type]
            secondary=_choice(values["secondary"], "secondary", SECONDARIES),
            posture=_numbers(values["posture"], "posture"),
            load=_triple(values["load"], "load"),
            kp=kp,
            ks=ks,
            damping=_number(values["damping"], "damping", minimum=0.0),
            position_limits=_flag(values["position_limits"], "position_limits"),
            velocity_limits=_limits(values["velocity_limits"], "velocity_limits"),
            acceleration_limits=_limits(values["acceleration_limits"], "acceleration_limits"),
            obstacles=tuple(_obstacle(name, values) for name in names),
            margin=margin,
            influence=influence,
            self_collisions=_flag(values["self_collisions"], "self_collisions"),
            linear_speed=_number(values["linear_speed"], "linear_speed", positive=True),
            angular_speed=_number(values["angular_speed"], "angular_speed", positive=True),
            position_tolerance=_number(values["position_tolerance"], "position_tolerance", positive=True),
            orientation_tolerance=_number(
                values["orientation_tolerance"], "orientation_tolerance", positive=True
            ),
            state_timeout=_number(values["state_timeout"], "state_timeout", positive=True),
        )
        if not settings.tip:
            raise InvalidInput("tip is empty: name the frame that ends the chain, such as panda_hand_tcp")
        if settings.command_interface not in COMMAND_INTERFACES:
            raise InvalidInput(
                f"command_interface must be one of {', '.join(COMMAND_INTERFACES)}, "
                f"got {settings.command_interface!r}"
            )
        if settings.secondary == "clearance" and not (settings.obstacles or settings.self_collisions):
            raise InvalidInput(
                "secondary=clearance needs obstacles (obstacle_names) or self_collisions=true: "
                "there is nothing to keep clear of"
            )
        return settings


_TEXTS = (
    "robot_description",
    "robot_description_topic",
    "base",
    "tip",
    "command_interface",
    "commands_topic",
    "trajectory_topic",
    "joint_states_topic",
)


def _number(value: object, name: str, *, minimum: float | None = None, positive: bool = False) -> float:
    """A finite number (an integer will do: a parameter file may write 200 for 200.0)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InvalidInput(f"{name} must be a finite number, got {value!r}")
    if positive and not value > 0.0:
        raise InvalidInput(f"{name} must be positive, got {value:g}")
    if minimum is not None and value < minimum:
        raise InvalidInput(f"{name} must be at least {minimum:g}, got {value:g}")
    return float(value)


def _text(value: object, name: str) -> str:
    if not isinstance(value, str):
        raise InvalidInput(f"{name} must be a string, got {value!r}")
    return value


def _texts(value: object, name: str) -> list[str]:
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise InvalidInput(f"{name} must be a list of strings, got {value!r}")
    return [_text(item, f"{name}[{index}]") for index, item in enumerate(value)]


def _names(value: object) -> list[str]:
    names = _texts(value, "obstacle_names")
    for name in names:
        if not name.replace("_", "").isalnum():
            raise InvalidInput(
                f"obstacle_names: {name!r} is not a parameter name: use letters, digits and underscores"
            )
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise InvalidInput(f"obstacle_names names {repeated[0]!r} twice")
    return names


def _flag(value: object, name: str) -> bool:
    if not isinstance(value, bool):
        raise InvalidInput(f"{name} must be true or false, got {value!r}")
    return value


def _choice(value: object, name: str, choices: Sequence[str]) -> str:
    if value not in choices:
        raise InvalidInput(f"{name} must be one of {', '.join(choices)}, got {value!r}")
    return str(value)


def _numbers(value: object, name: str) -> tuple[float, ...]:
    """A list of finite numbers (ROS gives arrays as lists or ``array.array``)."""
    if isinstance(value, array.array):
        value = value.tolist()
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise InvalidInput(f"{name} must be a list of numbers, got {value!r}")
    return tuple(_number(item, f"{name}[{index}]") for index, item in enumerate(value))


def _limits(value: object, name: str) -> tuple[float, ...]:
    limits = _numbers(value, name)
    for index, limit in enumerate(limits):
        if not limit > 0.0:
            raise InvalidInput(f"{name}[{index}] must be positive, got {limit:g}")
    return limits


def _triple(value: object, name: str) -> tuple[float, float, float]:
    numbers = _numbers(value, name)
    if len(numbers) != 3:
        raise InvalidInput(f"{name} must have 3 values (x, y, z), got {len(numbers)}")
    return numbers[0], numbers[1], numbers[2]


def _obstacle(name: str, values: Mapping[str, Any]) -> ObstacleSpec:
    def field(key: str) -> Any:
        return values[obstacle_parameter(name, key)]

    where = obstacle_parameter(name, "")
    kind = _choice(field("type"), where + "type", OBSTACLE_TYPES)
    orientation = _numbers(field("orientation"), where + "orientation")
    if len(orientation) != 4:
        raise InvalidInput(
            f"{where}orientation must be a quaternion x, y, z, w, got {len(orientation)} values"
        )
    norm = math.sqrt(sum(value * value for value in orientation))
    if not norm > 0.0:
        raise InvalidInput(
            f"{where}orientation is the zero quaternion: give a rotation, such as [0, 0, 0, 1]"
        )
    unit = tuple(value / norm for value in orientation)
    spec = ObstacleSpec(
        name=name,
        type=kind,
        position=_triple(field("position"), where + "position"),
        orientation=(unit[0], unit[1], unit[2], unit[3]),
        radius=_number(field("radius"), where + "radius", minimum=0.0),
        size=_triple(field("size"), where + "size"),
        length=_number(field("length"), where + "length", minimum=0.0),
        mesh=_text(field("mesh"), where + "mesh"),
        scale=_number(field("scale"), where + "scale", positive=True),
    )
    needs = {"sphere": ("radius",), "box": ("size",), "capsule": ("radius", "length"), "mesh": ("mesh",)}[
        kind
    ]
    for key in needs:
        given = getattr(spec, key)
        if not (any(given) if isinstance(given, tuple) else given):
            raise InvalidInput(f"{where}{key} must be given for a {kind}")
    return spec
