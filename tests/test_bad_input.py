"""Bad input gets a clear error of redik's own, never a Boost.Python error or a NaN."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import redik
from tests.conftest import PAPER_FORCE, PAPER_Q0


def _raises(kind: type[Exception], call, *needles: str) -> redik.RedikError:
    with pytest.raises(kind) as info:
        call()
    assert isinstance(info.value, redik.RedikError)
    message = str(info.value)
    for needle in needles:
        assert needle in message, f"{needle!r} not in {message!r}"
    return info.value


# -- robots and files -------------------------------------------------------


def test_unknown_robot_lists_the_valid_names() -> None:
    error = _raises(redik.RobotNotFound, lambda: redik.load("pandaa"), "pandaa", "panda", "ur5", "kinova")
    assert "panda" in error.valid


def test_missing_urdf_file_names_it(tmp_path: Path) -> None:
    missing = tmp_path / "nothing.urdf"
    _raises(redik.URDFError, lambda: redik.load(missing), "nothing.urdf", "no such file")


MALFORMED = {
    "not_xml": ("<robot name='x'><link name='a'>", "not well-formed XML"),
    "missing_link": (
        "<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/>"
        "<child link='ghost'/><axis xyz='0 0 1'/><limit lower='-1' upper='1' effort='1' velocity='1'/>"
        "</joint></robot>",
        "ghost",
    ),
    "bad_joint_type": (
        "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='telescopic'>"
        "<parent link='a'/><child link='b'/></joint></robot>",
        "allowed values",
    ),
    "not_a_robot": ("<html><body/></html>", "<robot>"),
    "two_parents": (
        "<robot name='x'><link name='a'/><link name='b'/><link name='c'/>"
        "<joint name='j1' type='fixed'><parent link='a'/><child link='c'/></joint>"
        "<joint name='j2' type='fixed'><parent link='b'/><child link='c'/></joint></robot>",
        "child of two joints",
    ),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_malformed_urdf_is_reported_with_its_name_and_problem(tmp_path: Path, case: str) -> None:
    text, problem = MALFORMED[case]
    path = tmp_path / f"{case}.urdf"
    path.write_text(text)
    _raises(redik.URDFError, lambda: redik.load(path), f"{case}.urdf", problem)


def test_unknown_tip_suggests_the_closest_frames() -> None:
    error = _raises(redik.FrameNotFound, lambda: redik.load("panda", tip="panda_hand_tpc"), "panda_hand_tcp")
    assert error.suggestions[0] == "panda_hand_tcp"


def test_base_off_the_path_to_the_tip_is_not_a_serial_chain() -> None:
    _raises(
        redik.ChainError, lambda: redik.load("panda", tip="panda_link3", base="panda_link5"), "serial chain"
    )
    _raises(
        redik.ChainError,
        lambda: redik.load("baxter", tip="left_hand_link", base="right_upper_shoulder"),
        "right_upper_shoulder",
    )
    _raises(
        redik.ChainError,
        lambda: redik.load("panda", tip="panda_link3", base="panda_link3"),
        "no moving joint",
    )
    _raises(redik.ChainError, lambda: redik.load("panda", base="panda_link3"), "needs a tip")


def test_unknown_task_frame_suggests_names(planar: redik.Robot) -> None:
    _raises(redik.FrameNotFound, lambda: redik.PositionTask(planar, "e", [0.0, 0.0], axes="xy"), "ee")
    _raises(redik.FrameNotFound, lambda: planar.frame_id(999), "999")


# -- values ------------------------------------------------------------------


@pytest.fixture
def tasks(planar: redik.Robot):
    return (
        redik.PositionTask(planar, "ee", [1.2, 0.9], axes="xy"),
        redik.StaticTorqueTask(planar, "ee", PAPER_FORCE),
    )


BAD_CONFIGURATIONS = {
    "short": ([0.1, 0.2, 0.3], "shape (4,)"),
    "matrix": (np.zeros((2, 2)), "shape (4,)"),
    "nan": ([0.1, np.nan, 0.3, 0.4], "q[1] is nan"),
    "inf": ([0.1, 0.2, np.inf, 0.4], "q[2] is inf"),
    "text": ("abcd", "finite vector"),
}


@pytest.mark.parametrize("case", sorted(BAD_CONFIGURATIONS))
def test_bad_configurations(tasks, case: str) -> None:
    value, needle = BAD_CONFIGURATIONS[case]
    primary, secondary = tasks
    for call in (
        lambda: redik.step(primary, secondary, value),
        lambda: primary.residual(value),
        lambda: secondary.jacobian(value),
        lambda: primary.robot.frame_placement(value, "ee"),
    ):
        error = _raises(redik.InvalidInput, call, needle)
        assert isinstance(error, ValueError)
    _raises(redik.InvalidInput, lambda: redik.solve(primary, secondary, value), needle.replace("q[", "q0["))


def test_unnormalised_continuous_joint_configuration(kinova: redik.Robot) -> None:
    q = kinova.neutral()
    q[0] = 3.0  # cos of a continuous joint
    _raises(redik.InvalidInput, lambda: kinova.kinematics(q), "unit norm")


def test_unknown_method_lists_the_methods(tasks) -> None:
    _raises(redik.InvalidInput, lambda: redik.step(*tasks, PAPER_Q0, method="newton"), "newton", "'best'",
            "'gradient'", "'priority'")  # fmt: skip


BAD_WEIGHTINGS = {
    "shape": (np.eye(3), "(4, 4)"),
    "not_symmetric": (np.eye(4) + np.triu(np.ones((4, 4)), 1), "not symmetric"),
    "not_positive": (np.diag([1.0, 1.0, -1.0, 1.0]), "not positive definite"),
    "singular": (np.diag([1.0, 1.0, 0.0, 1.0]), "not positive definite"),
    "nan": (np.full((4, 4), np.nan), "finite"),
    "word": ("mass", "'inertia'"),
}


@pytest.mark.parametrize("case", sorted(BAD_WEIGHTINGS))
def test_bad_weightings(tasks, case: str) -> None:
    value, needle = BAD_WEIGHTINGS[case]
    _raises(redik.InvalidInput, lambda: redik.step(*tasks, PAPER_Q0, weighting=value), "weighting", needle)
    _raises(redik.InvalidInput, lambda: redik.secondary_ellipsoid(*tasks, PAPER_Q0, weighting=value), needle)


@pytest.mark.parametrize(
    ("keyword", "value", "needle"),
    [
        ("kp", -1.0, ">= 0"),
        ("kp", float("nan"), "finite"),
        ("kp", "fast", "real number"),
        ("ks", float("inf"), "finite"),
        ("ks", [0.1, 0.2], "shape (1,)"),
        ("damping", -0.1, ">= 0"),
        ("rtol", 0.0, "> 0"),
        ("max_iter", -1, ">= 0"),
        ("max_iter", 2.5, "integer"),
        ("tol", 0.0, "> 0"),
    ],
)
def test_bad_solver_parameters(tasks, keyword: str, value: object, needle: str) -> None:
    _raises(redik.InvalidInput, lambda: redik.solve(*tasks, PAPER_Q0, **{keyword: value}), keyword, needle)


def test_bad_task_arguments(planar: redik.Robot) -> None:
    _raises(
        redik.InvalidInput, lambda: redik.PositionTask(planar, "ee", [1.0, 2.0, 3.0], axes="xy"), "shape (2,)"
    )
    _raises(
        redik.InvalidInput, lambda: redik.PositionTask(planar, "ee", [1.0, np.nan], axes="xy"), "target[1]"
    )
    _raises(redik.InvalidInput, lambda: redik.PositionTask(planar, "ee", [1.0, 2.0], axes="xw"), "axes")
    _raises(redik.InvalidInput, lambda: redik.PositionTask(planar, "ee", [1.0, 2.0], axes="xx"), "distinct")
    _raises(
        redik.InvalidInput, lambda: redik.StaticTorqueTask(planar, "ee", [0.0, 1.0]), "3-force", "6-wrench"
    )
    _raises(redik.InvalidInput, lambda: redik.StaticTorqueTask(planar, "ee", [0.0, np.inf, 0.0]), "force[1]")
    _raises(redik.InvalidInput, lambda: redik.PoseTask(planar, "ee", np.eye(4)), "pinocchio.SE3")
    skewed = pin.SE3(np.diag([1.0, 1.0, 2.0]), np.zeros(3))
    _raises(redik.InvalidInput, lambda: redik.PoseTask(planar, "ee", skewed), "rotation")
    _raises(redik.InvalidInput, lambda: redik.PostureTask(planar, [0.0, 0.0]), "q_ref", "shape (4,)")
    _raises(redik.InvalidInput, lambda: redik.GravityTorqueTask(planar, weight=0.0), "positive")
    _raises(redik.InvalidInput, lambda: redik.GravityTorqueTask(planar, weight=[1.0, 2.0]), "shape (4,)")
    _raises(redik.InvalidInput, lambda: redik.ManipulabilityTask(planar, "ee", rows="xy"), "'linear'")
    _raises(redik.FrameNotFound, lambda: redik.ManipulabilityTask(planar, "eee"), "ee")
    _raises(redik.InvalidInput, lambda: redik.JointCentringTask(planar, weight=-1.0), "positive")
    continuous = redik.load("double_pendulum_continuous")
    _raises(redik.InvalidInput, lambda: redik.JointCentringTask(continuous), "no joint with two finite")
    _raises(redik.InvalidInput, lambda: redik.Stack([redik.JointCentringTask(planar)], limits=1), "limits")


def test_bad_stacks(tasks, panda: redik.Robot) -> None:
    primary, secondary = tasks
    other = redik.GravityTorqueTask(panda)
    _raises(redik.InvalidInput, lambda: redik.step(primary, other, PAPER_Q0), "same Robot")
    _raises(redik.InvalidInput, lambda: redik.step([], PAPER_Q0), "empty")
    _raises(redik.InvalidInput, lambda: redik.step([primary, "posture"], PAPER_Q0), "task 1")
    _raises(redik.InvalidInput, lambda: redik.step(primary, secondary), "configuration")
    _raises(redik.InvalidInput, lambda: redik.step("primary", secondary, PAPER_Q0), "Task")


def test_bad_configuration_arithmetic(planar: redik.Robot) -> None:
    _raises(redik.InvalidInput, lambda: planar.integrate(PAPER_Q0, [0.0, 1.0]), "dq", "shape (4,)")
    _raises(redik.InvalidInput, lambda: planar.difference(PAPER_Q0, [0.0, np.nan, 0, 0]), "q1[1]")


def test_results_are_never_nan_at_singular_configurations(planar: redik.Robot) -> None:
    """Stretched and folded arms: rank(J_P) drops and D grows, the step stays finite."""
    primary = redik.PositionTask(planar, "ee", [3.4, 0.0], axes="xy")
    secondary = redik.StaticTorqueTask(planar, "ee", PAPER_FORCE)
    for q in (np.zeros(4), np.array([0.0, np.pi, 0.0, 0.0]), np.array([0.3, 0.0, np.pi, np.pi])):
        for method in redik.METHODS:
            for weighting in (None, "inertia"):
                st = redik.step(primary, secondary, q, method=method, weighting=weighting)
                assert np.all(np.isfinite(st.dq))
        assert redik.step(primary, secondary, q).redundancy == 3
    ellipsoid = redik.secondary_ellipsoid(primary, secondary, np.zeros(4))
    assert np.all(np.isfinite(ellipsoid.axes))


class _CorruptTask(redik.Task):
    """A user's task with a bug: a zero residual, and a Jacobian row of ``value``."""

    def __init__(self, robot: redik.Robot, value: float) -> None:
        super().__init__(robot, 1)
        self.value = value

    def write(self, kinematics, residual: np.ndarray, jacobian: np.ndarray) -> None:
        residual[0] = 0.0
        jacobian[0] = self.value


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_non_finite_task_values_raise_and_never_converge(planar: redik.Robot, value: float) -> None:
    """The primary is met at q0 and the corrupt level wants nothing, yet nothing may converge."""
    target = planar.frame_placement(PAPER_Q0, "ee").translation[:2]
    primary = redik.PositionTask(planar, "ee", target, axes="xy")
    corrupt = _CorruptTask(planar, value)
    for call in (
        lambda: redik.step(primary, corrupt, PAPER_Q0),
        lambda: redik.step(primary, corrupt, PAPER_Q0, limits=True),
        lambda: redik.solve(primary, corrupt, PAPER_Q0),
        lambda: redik.solve_batch(primary, corrupt, np.array([PAPER_Q0, PAPER_Q0])),
    ):
        _raises(redik.NumericalError, call, "level 1", "_CorruptTask", "NaN or inf")
    _raises(redik.NumericalError, lambda: redik.step(corrupt, primary, PAPER_Q0), "level 0")


# -- found in review: inputs that used to leak other exceptions -------------


def test_inertia_weighting_of_a_massless_robot(tmp_path: Path) -> None:
    path = tmp_path / "massless.urdf"
    path.write_text(
        "<robot name='r'><link name='a'/><link name='b'/><link name='c'/>"
        "<joint name='j1' type='revolute'><parent link='a'/><child link='b'/><axis xyz='0 0 1'/>"
        "<limit lower='-3' upper='3' effort='1' velocity='1'/></joint>"
        "<joint name='j2' type='revolute'><parent link='b'/><child link='c'/><origin xyz='1 0 0'/>"
        "<axis xyz='0 0 1'/><limit lower='-3' upper='3' effort='1' velocity='1'/></joint></robot>"
    )
    robot = redik.load(path)
    task = redik.PositionTask(robot, "c", [0.5], axes="x")
    _raises(redik.InvalidInput, lambda: redik.step(task, None, [0.1, 0.2], weighting="inertia"), "mass")
    _raises(
        redik.InvalidInput, lambda: redik.secondary_ellipsoid(task, task, [0.1, 0.2], weighting="inertia")
    )


def _hand(robot: redik.Robot) -> redik.PositionTask:
    return redik.PositionTask(robot, "ee", [1.0, 1.0], axes="xy")


@pytest.mark.parametrize(
    "call",
    [
        lambda r: redik.PositionTask("planar", "ee", [0.0, 0.0], axes="xy"),
        lambda r: redik.StaticTorqueTask(r, "ee", ["a", "b", "c"]),
        lambda r: redik.StaticTorqueTask(r, "ee", 5.0),
        lambda r: redik.ManipulabilityTask(r, "ee", rows=["linear"]),
        lambda r: redik.Stack(None),
        lambda r: r.within_limits(r.neutral(), tol="a"),
        lambda r: r.random_configuration(rng="seed"),
        lambda r: redik.ik(r, "ee", [1.0, 0.5, 0.0], rng=-1),
        lambda r: r.configuration(np.array([np.inf, -np.inf, 0.0, 0.0])),
        lambda r: redik.load(None),
        lambda r: redik.load("panda", tip=5),
        lambda r: redik.solve_batch(
            redik.PositionTask(r, "ee", [1.0, 1.0], axes="xy"), None, [[0, 0, 0, 0], [0]]
        ),
        lambda r: redik.secondary_ellipsoid("primary", "secondary", r.neutral()),
        lambda r: redik.secondary_ellipsoid(
            redik.PositionTask(r, "ee", [1.0, 1.0], axes="xy"),
            redik.GravityTorqueTask(r),
            r.neutral(),
            rtol=-1.0,
        ),
    ],
)
def test_bad_values_get_redik_errors(planar: redik.Robot, call) -> None:
    _raises(redik.InvalidInput, lambda: call(planar))


def test_batch_seeds_are_checked_like_solve_seeds(kinova: redik.Robot) -> None:
    task = redik.PositionTask(kinova, "j2s6s200_end_effector", [0.3, 0.2, 0.5])
    seeds = np.array([kinova.neutral(), kinova.neutral()])
    seeds[1, 0] = 3.0  # the cos of a continuous joint
    _raises(redik.InvalidInput, lambda: redik.solve_batch(task, None, seeds), "q0[1]", "unit norm")


def test_a_closed_viewer_refuses_to_draw(planar: redik.Robot) -> None:
    viewer = redik.Viewer(planar)
    viewer.close()
    _raises(redik.ViewerError, lambda: viewer.show(planar.neutral()), "closed")
    _raises(redik.ViewerError, lambda: viewer.static_html(), "closed")


def test_a_directory_is_not_a_urdf(tmp_path: Path) -> None:
    folder = tmp_path / "robot.urdf"
    folder.mkdir()
    _raises(redik.URDFError, lambda: redik.load(folder), "directory")


# -- tracking ---------------------------------------------------------------


def _tracking(panda: redik.Robot):
    q = np.array([0.0, -0.4, 0.0, -2.2, 0.0, 1.8, 0.8])
    hand = redik.PositionTask(panda, "panda_hand_tcp", panda.frame_placement(q, "panda_hand_tcp").translation)
    torque = redik.StaticTorqueTask(panda, "panda_hand_tcp", [0.0, 0.0, -20.0])
    return redik.Stack([hand, torque]), hand, torque, q


@pytest.mark.parametrize(
    ("sample", "needles"),
    [
        (lambda t: ([0.3, np.nan, 0.5], np.zeros(3)), ["PositionTask", "t=0.25", "target[1] is nan"]),
        (
            lambda t: ([0.3, 0.5], np.zeros(3)),
            ["t=0.25", "target must be a finite vector of shape (3,)", "(2,)"],
        ),
        (lambda t: (pin.SE3.Identity(), np.zeros(6)), ["target must be a finite vector of shape (3,)"]),
        (lambda t: ([0.3, 0.0, 0.5], [0.0, np.inf, 0.0]), ["t=0.25", "velocity[1] is inf"]),
        (
            lambda t: ([0.3, 0.0, 0.5], np.zeros(6)),
            ["velocity must be a finite vector of shape (3,)", "(6,)"],
        ),
        (lambda t: [0.3, 0.0, 0.5], ["must return (target, velocity)"]),
        (lambda t: None, ["must return (target, velocity)"]),
    ],
)
def test_a_bad_trajectory_sample_is_named_with_its_time(
    panda: redik.Robot, sample, needles: list[str]
) -> None:
    stack, _, _, q = _tracking(panda)
    controller = redik.Controller(stack, 1e-3, sample)
    _raises(redik.InvalidInput, lambda: controller.update(q, 0.25), *needles)


def test_bad_periods_times_and_trajectories(panda: redik.Robot) -> None:
    from redik.trajectory import Circle

    stack, hand, torque, q = _tracking(panda)
    circle = Circle(hand.target, 0.1, 1.0, duration=1.0)
    for dt in (0.0, -1e-3, np.nan, "1"):
        _raises(redik.InvalidInput, lambda dt=dt: redik.Controller(stack, dt, circle), "dt must be")
        _raises(redik.InvalidInput, lambda dt=dt: redik.track(stack, circle, q, dt), "dt must be")
    controller = redik.Controller(stack, 1e-3, circle)
    _raises(
        redik.InvalidInput,
        lambda: controller.update(q, 1.5),
        "t=1.5 is outside the span [0.0, 1.0] of this Circle",
    )
    _raises(redik.InvalidInput, lambda: controller.update(q, np.nan), "t must be finite")
    _raises(
        redik.InvalidInput,
        lambda: redik.track(stack, circle, q, 1e-3, duration=1.0, start_time=0.5),
        "updates from t=0.5 to t=1.499 leave the span [0.0, 1.0]",
    )
    _raises(
        redik.InvalidInput,
        lambda: redik.track(stack, circle, q, 0.1, duration=0.05),
        "shorter than one period",
    )
    _raises(
        redik.InvalidInput,
        lambda: redik.Controller(stack, 1e-3, {torque: circle}),
        "StaticTorqueTask",
        "no target",
    )
    other = redik.PositionTask(panda, "panda_link4", [0.0, 0.0, 0.0])
    _raises(
        redik.InvalidInput, lambda: redik.Controller(stack, 1e-3, {other: circle}), "not a task of the stack"
    )
    _raises(
        redik.InvalidInput,
        lambda: redik.Controller(stack, 1e-3, [1.0, 2.0]),
        "callable t -> (target, velocity)",
    )
    _raises(redik.InvalidInput, lambda: redik.Controller([hand, torque], 1e-3, circle), "needs a redik.Stack")
    limited = redik.Stack([hand, torque], limits=[redik.VelocityLimit(panda, 0.01)])
    _raises(redik.InvalidInput, lambda: redik.Controller(limited, 1e-3, circle), "dt=0.01", "dt=0.001")


@pytest.mark.parametrize("dt", [1e-320, 1e-300, 1e-17])
def test_a_period_too_short_for_the_duration_is_refused_by_name(panda: redik.Robot, dt: float) -> None:
    """numpy said "Maximum allowed size exceeded" (a ValueError), or asked for 711 PiB (a MemoryError)."""
    from redik.trajectory import Circle

    stack, hand, _, q = _tracking(panda)
    circle = Circle(hand.target, 0.1, 1.0, duration=1.0)
    _raises(redik.InvalidInput, lambda: redik.track(stack, circle, q, dt), "updates", f"dt={dt}", "at most")


# -- options ----------------------------------------------------------------


def test_an_unknown_option_lists_the_options() -> None:
    """The dataclass raised "got an unexpected keyword argument 'bogus'" (a TypeError)."""
    _raises(redik.InvalidInput, lambda: redik.Options(bogus=1), "unknown option 'bogus'", "kp, ks")
    _raises(redik.InvalidInput, lambda: redik.Options().replace(bogus=1), "unknown option 'bogus'")
    _raises(redik.InvalidInput, lambda: redik.Options("best", 1.0, 1.0, None, 0.0, 1e-10, False, 3), "8")


@pytest.mark.parametrize(
    ("ks", "expected"),
    [
        (np.array([1.0, 0.5]), (1.0, 0.5)),
        (np.array(0.5), 0.5),
        (np.float64(0.25), 0.25),
        ([np.float32(1.0), 2], (1.0, 2.0)),
    ],
)
def test_numpy_gains_are_gains(ks: object, expected: object) -> None:
    """np.array([1.0, 0.5]) was refused as "not a real number >= 0 or one per lower level"."""
    options = redik.Options(ks=ks)
    assert options.ks == expected and type(options.ks) is type(expected)


@pytest.mark.parametrize(
    "ks", [np.array([[1.0, 0.5]]), np.array([1.0, -0.5]), np.array([True, False]), np.array(["1"])]
)
def test_numpy_gains_are_checked_as_lists_are(ks: np.ndarray) -> None:
    _raises(redik.InvalidInput, lambda: redik.Options(ks=ks), "ks")
