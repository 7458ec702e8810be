"""Issue 23 (reliability, round 3) on the compiled core: each reproducer, and the behaviour it now has.

The cases that crashed or hung the interpreter run in a fresh one, with a
generous timeout, so that a regression fails the test instead of the suite.
The rest of the issue's cases have their tests beside the code they exercise
(test_bad_input, test_fuzz, test_meshes, test_robot, test_pickle, test_batch,
test_ik_batch, test_collision, test_com, test_trajectory, test_cli).
"""

from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys
import textwrap
import threading
from collections.abc import Callable
from concurrent.futures import Future

import coal
import numpy as np
import pinocchio as pin
import pytest

import redik
from redik.limits.base import Inequalities
from redik.model.collision import CollisionPairs
from redik.trajectory import Linear

TIP = "panda_hand_tcp"
DT = 0.01
Q = np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.6])


def _in_a_fresh_interpreter(code: str) -> subprocess.CompletedProcess[str]:
    """Run ``code``; a hang fails at the timeout, a crash by its exit status.

    In a session of its own, so that a hang is ended with every process it started.
    """
    arguments = [sys.executable, "-c", textwrap.dedent(code)]
    process = subprocess.Popen(
        arguments, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True
    )
    try:
        stdout, stderr = process.communicate(timeout=600)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        stdout, stderr = process.communicate()
        pytest.fail(f"the interpreter hung: {stdout[-2000:]} {stderr[-2000:]}")
    finished = subprocess.CompletedProcess(arguments, process.returncode, stdout, stderr)
    assert finished.returncode == 0, (
        f"the interpreter died ({finished.returncode}): {finished.stderr[-3000:]}"
    )
    return finished


# -- a hang: batches in a forked child ------------------------------------------


def test_batches_in_a_forked_child_after_threaded_batches_give_the_parents_results() -> None:
    """ik_batch in a fork()ed child, after the parent ran ik_batch, never returned (OpenMP's team)."""
    finished = _in_a_fresh_interpreter(
        """
        import os
        import numpy as np
        import redik

        panda = redik.load("panda", tip="panda_hand_tcp")
        rng = np.random.default_rng(0)
        seeds = np.array([panda.random_configuration(rng) for _ in range(80)])  # enough for every thread
        goals = np.array([panda.frame_placement(q, "panda_hand_tcp").translation for q in seeds[::-1]])
        hand = redik.PositionTask(panda, "panda_hand_tcp", goals[0])
        ik = redik.ik_batch(panda, "panda_hand_tcp", goals, rng=1, restarts=0)
        batch = redik.solve_batch(hand, None, seeds, targets=list(goals), max_iter=50)
        child = os.fork()
        if child == 0:
            try:
                again = redik.ik_batch(panda, "panda_hand_tcp", goals, rng=1, restarts=0)
                solved = redik.solve_batch(hand, None, seeds, targets=list(goals), max_iter=50)
                os._exit(0 if np.array_equal(again.q, ik.q) and np.array_equal(solved.q, batch.q) else 3)
            except redik.RedikError:
                os._exit(4)
            except BaseException:
                os._exit(5)
        _, status = os.waitpid(child, 0)
        print("child", os.waitstatus_to_exitcode(status))
        """
    )
    # 0: the same results as the parent's; 4 would be a clear redik error, which the issue allows.
    assert finished.stdout.split()[-1] == "0", finished.stdout + finished.stderr[-2000:]


def test_process_batches_in_a_forked_child_use_a_pool_of_its_own() -> None:
    """The child inherited the parent's pool of worker processes, and solve_batch(workers=2) hung on it."""
    finished = _in_a_fresh_interpreter(
        """
        import os
        import sys
        import numpy as np
        import redik

        planar = redik.load("planar_4r")
        hand = redik.PositionTask(planar, "ee", [1.2, 0.9], axes="xy")
        seeds = np.random.default_rng(0).uniform(-1.0, 1.0, (6, 4))
        batch = redik.solve_batch(hand, None, seeds, workers=2)
        goals = [[0.4, 0.0, 0.5], [0.3, 0.1, 0.6], [0.5, -0.1, 0.4]]
        panda = redik.load("panda", tip="panda_hand_tcp")
        ik = redik.ik_batch(panda, "panda_hand_tcp", goals, rng=1, restarts=0, workers=2)
        child = os.fork()
        if child == 0:
            try:
                solved = redik.solve_batch(hand, None, seeds, workers=2)
                again = redik.ik_batch(panda, "panda_hand_tcp", goals, rng=1, restarts=0, workers=2)
                code = 0 if np.array_equal(solved.q, batch.q) and np.array_equal(again.q, ik.q) else 3
            except redik.RedikError:
                code = 4
            except BaseException:
                code = 5
            sys.exit(code)  # through atexit, which ends the child's own pool
        _, status = os.waitpid(child, 0)
        print("child", os.waitstatus_to_exitcode(status))
        """
    )
    assert finished.stdout.split()[-1] == "0", finished.stdout + finished.stderr[-2000:]


# -- limits that hold from the first update ------------------------------------


def _pose_stack(
    robot: redik.Robot, *limits: redik.Limit, start: np.ndarray = Q
) -> tuple[redik.Stack, pin.SE3]:
    placement = robot.frame_placement(start, TIP)
    hand = redik.PoseTask(robot, TIP, placement)
    return redik.Stack([hand, redik.PostureTask(robot, start)], limits=list(limits)), placement


def test_the_acceleration_limit_holds_on_the_first_update_and_after_reset(panda: redik.Robot) -> None:
    """The first update, and the first after reset(), jumped to 261 rad/s² against a limit of 1."""
    limit = redik.VelocityLimit(panda, DT, acceleration=1.0)
    stack, start = _pose_stack(panda, redik.PositionLimit(panda), limit)
    far = pin.SE3(start.rotation, start.translation + np.array([0.3, 0.0, 0.0]))
    controller = redik.Controller(stack, DT, Linear(start, far, 1.0))
    change = DT * DT * 1.0
    for _ in range(2):  # the first run, then the same after reset()
        q, previous = Q.copy(), np.zeros(panda.nv)
        for index in range(5):
            step = controller.update(q, index * DT)
            assert np.abs(step.dq - previous).max() <= change * (1 + 1e-12), (index, step.dq, previous)
            q, previous = panda.integrate(q, step.dq), step.dq
            if index == 0:
                # The bound acts: the target runs away faster than the joints may accelerate.
                assert np.isclose(np.abs(step.dq).max(), change, rtol=1e-9) and step.saturated.any()
        controller.reset()
    result = redik.track(stack, Linear(start, far, 1.0), Q, DT, duration=0.05)
    changes = np.abs(np.diff(np.vstack([np.zeros(panda.nv), result.dq]), axis=0))
    assert changes.max() <= change * (1 + 1e-12)


def test_a_conflict_of_collision_rows_with_the_acceleration_box_is_reported(
    panda_capsules: redik.Robot,
) -> None:
    """The collision rows shortened the step: the bound broke by 1.91x, reported as no rows and scale 1."""
    robot, q, margin = panda_capsules, np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8]), 0.02
    kinematics = robot.kinematics(q)
    elbow = kinematics.placement(robot.frame_id("panda_link4")).translation
    sphere = redik.Obstacle.sphere(elbow + np.array([0.0, 0.195, 0.0]), 0.05, name="ball")  # 25 mm away
    collisions = redik.Collisions(robot, sphere, margin=margin, self_collisions=False)
    matrix, lower, names = collisions.inequalities(kinematics)
    row = int(np.argmax(lower))
    assert names[row] == ("panda_link4", "ball")
    # Moving towards the ball faster than the row allows, with an acceleration too small to stop in time.
    gradient = matrix[row]
    previous = gradient / (gradient @ gradient) * (lower[row] - 0.003)
    speeds = redik.VelocityLimit(robot, DT, velocity=10.0, acceleration=1.0)
    hand = redik.PositionTask(
        robot, TIP, kinematics.placement(robot.frame_id(TIP)).translation + np.array([0.0, 0.3, 0.0])
    )
    stack = redik.Stack([hand], limits=[collisions, speeds, redik.PositionLimit(robot)])
    step = stack.step(q, previous)
    # The collision guarantee holds.
    landed = robot.kinematics(pin.integrate(robot.model, q, step.dq))
    assert collisions.pairs.signed_distances(landed).min() >= margin
    # The conflict is reported: the row is active, the step shortened, and the bound that gave way named.
    assert ("panda_link4", "ball") in step.active and step.scale < 1.0
    if np.abs(step.dq - previous).max() > 1.0 * DT * DT * (1 + 1e-12):
        assert any("collision rows" in reason or "acceleration" in reason for reason in step.relaxed), step


@pytest.mark.parametrize("posture", [False, True], ids=["one_task", "with_a_posture_task"])
def test_a_start_outside_the_position_limits_keeps_the_speed_limit_and_names_the_bound(
    panda: redik.Robot, posture: bool
) -> None:
    """The Panda's neutral() is outside its limits: the first step went 3.2x v dt, 23x with another task."""
    q = panda.neutral()
    assert not panda.within_limits(q)  # panda_joint4's range is [-3.07, -0.07]; neutral() has 0
    speeds = redik.VelocityLimit(panda, DT)
    hand = redik.PoseTask(panda, TIP, panda.frame_placement(Q, TIP))
    tasks: list[redik.Task] = [hand, redik.PostureTask(panda, Q)] if posture else [hand]
    stack = redik.Stack(tasks, limits=[redik.PositionLimit(panda), speeds])
    previous = np.zeros(panda.nv)
    for index in range(3):
        step = stack.step(q, previous)
        assert np.all(np.abs(step.dq) <= speeds.velocity * DT * (1 + 1e-12)), (
            index,
            step.dq / (speeds.velocity * DT),
        )
        if index == 0:
            assert "position limit of panda_joint4" in step.relaxed, step.relaxed
            assert (np.abs(step.dq) / (speeds.velocity * DT)).max() > 0.999  # the speed limit acts
        q, previous = panda.integrate(q, step.dq), step.dq


@pytest.mark.parametrize("damping", [1e154, 1e200, 1e300])
def test_huge_damping_neither_wanders_nor_says_converged(panda: redik.Robot, damping: float) -> None:
    """From about 1e154 (λ² overflows) the step was large and wrong: solve wandered 11 rad, converged=True."""
    hand = redik.PoseTask(panda, TIP, panda.frame_placement(Q, TIP))
    start = Q + 0.3
    try:
        result = redik.solve(hand, None, start, damping=damping, max_iter=50)
    except redik.RedikError as error:
        assert "damping" in str(error)
        return
    assert not result.converged
    assert np.abs(result.q - start).max() < 1e-3  # so damped that it barely moves


# -- a user's Limit is checked ---------------------------------------------------


class _Hostile(redik.Limit):
    """A limit written in Python that answers wrongly in one way."""

    def __init__(self, robot: redik.Robot, answer: str) -> None:
        super().__init__(robot)
        self.answer = answer

    def bound(
        self, kinematics: redik.Kinematics, lower: np.ndarray, upper: np.ndarray, previous: np.ndarray
    ) -> None:
        if self.answer == "nan_box":
            lower[2] = np.nan
        elif self.answer == "empty_box":
            lower[2], upper[2] = 0.1, -0.1
        elif self.answer == "infinite_box":
            lower[2] = np.inf

    def inequalities(self, kinematics: redik.Kinematics) -> Inequalities | None:
        nv = self.robot.nv
        rows = {
            "nan_rows": (np.full((1, nv), np.nan), np.zeros(1), [("a", "b")]),
            "inf_lower": (np.ones((1, nv)), np.array([np.inf]), [("a", "b")]),
            "wide_rows": (np.ones((1, nv + 1)), np.zeros(1), [("a", "b")]),
            "short_lower": (np.ones((2, nv)), np.zeros(3), [("a", "b")] * 2),
            "no_names": (np.ones((1, nv)), np.zeros(1), []),
            "deep_matrix": (np.ones((1, 1, nv)), np.zeros(1), [("a", "b")]),
            "names_not_pairs": (np.ones((1, nv)), np.zeros(1), [1]),
            "names_of_three": (np.ones((1, nv)), np.zeros(1), [("a", "b", "c")]),
        }.get(self.answer)
        if self.answer == "not_rows":
            return (1, 2)  # type: ignore[return-value]
        return None if rows is None else Inequalities(*rows)

    def admit(self, kinematics: redik.Kinematics, dq: np.ndarray, landing: object) -> float:
        fractions: dict[str, object] = {
            "admit_nan": np.nan, "admit_inf": np.inf, "admit_2": 2.0, "admit_-1": -1.0, "admit_none": None,
        }  # fmt: skip
        return fractions.get(self.answer, 1.0)  # type: ignore[return-value]


@pytest.mark.parametrize(
    ("answer", "needles"),
    [
        ("nan_box", ["bound", "joint coordinate 2", "empty or NaN", "non-empty interval"]),
        ("empty_box", ["bound", "joint coordinate 2", "empty or NaN", "non-empty interval"]),
        ("infinite_box", ["bound", "joint coordinate 2", "[inf, inf]", "non-empty interval"]),
        ("admit_nan", ["admit", "fraction in [0, 1]", "nan"]),
        ("admit_inf", ["admit", "fraction in [0, 1]", "inf"]),
        ("admit_2", ["admit", "fraction in [0, 1]", "2"]),
        ("admit_-1", ["admit", "fraction in [0, 1]", "-1"]),
        ("admit_none", ["admit", "fraction in [0, 1]", "None"]),
        ("nan_rows", ["inequalities", "NaN or inf"]),
        ("inf_lower", ["inequalities", "NaN or inf"]),
        ("wide_rows", ["inequalities", "matrix (r, nv)", "got matrix (1, 8)"]),
        ("short_lower", ["inequalities", "lower (r,)", "lower (3,)"]),
        ("no_names", ["inequalities", "r names", "0 names"]),
        ("not_rows", ["inequalities", "Inequalities(matrix, lower, names)"]),
        ("deep_matrix", ["inequalities matrix", "(r, nv)", "(1, 1, 7)"]),
        ("names_not_pairs", ["inequalities names", "(body, body) pairs of strings", "[1]"]),
        ("names_of_three", ["inequalities names", "(body, body) pairs of strings", "('a', 'b', 'c')"]),
    ],
)
def test_what_a_users_limit_answers_is_checked_and_the_limit_named(
    panda: redik.Robot, answer: str, needles: list[str]
) -> None:
    """The step took a NaN or empty box, admit() of NaN, inf, 2 or -1 (which reversed it) and NaN rows.

    Rows of the wrong shape gave a raw ValueError, names that are no pairs of strings a raw
    TypeError or C++'s std::bad_cast, and a box of [inf, inf] was taken.
    """
    limit = _Hostile(panda, answer)
    hand = redik.PoseTask(panda, TIP, panda.frame_placement(Q + 0.1, TIP))
    stack = redik.Stack([hand], limits=[limit])
    for run in (lambda: stack.step(Q), lambda: redik.solve(hand, None, Q, limits=[limit], max_iter=3)):
        with pytest.raises((redik.InvalidInput, redik.NumericalError)) as info:
            run()
        assert "_Hostile('panda')" in str(info.value)
        for needle in needles:
            assert needle in str(info.value), str(info.value)


# -- limit state cannot be edited behind the step's back -------------------------


def test_limit_state_is_read_only_or_read_afresh(panda: redik.Robot) -> None:
    """robot.lower/upper were writable; the step ignored later edits of VelocityLimit.dt and .velocity."""
    for name in ("lower", "upper", "limit_index", "periodic"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(panda, name)[0] = 0
        with pytest.raises(AttributeError):
            setattr(panda, name, np.zeros(panda.nq))
    speeds = redik.VelocityLimit(panda, DT, velocity=0.5, acceleration=2.0)
    for name in ("dt", "velocity", "acceleration"):
        with pytest.raises(AttributeError):
            setattr(speeds, name, 1.0)
    hand = redik.PoseTask(panda, TIP, panda.frame_placement(Q + 0.2, TIP))
    stack = redik.Stack([hand], limits=[speeds])
    before = stack.step(Q).dq
    speeds.velocity[:] = 100.0  # a copy: the limit is read afresh, and unchanged
    assert np.array_equal(speeds.velocity, np.full(panda.nv, 0.5))
    np.testing.assert_array_equal(stack.step(Q).dq, before)
    collisions = redik.Collisions(panda, redik.Obstacle.sphere([0.3, 0.0, 0.5], 0.1))
    for name in ("margin", "influence", "xi", "allow_start_in_collision", "pairs"):
        with pytest.raises(AttributeError):
            setattr(collisions, name, 0.5)


# -- a Controller shared by threads ---------------------------------------------


def test_a_controller_shared_by_eight_threads_gives_the_serial_steps(panda: redik.Robot) -> None:
    """Eight threads on one Controller gave steps up to 6.3 rad off."""
    stack, start = _pose_stack(panda, redik.PositionLimit(panda), redik.VelocityLimit(panda, DT))
    far = pin.SE3(start.rotation, start.translation + np.array([0.2, -0.1, 0.1]))
    controller = redik.Controller(stack, DT, Linear(start, far, 1.0))
    rng = np.random.default_rng(3)
    calls = [(panda.random_configuration(rng), 0.1 * (i % 10)) for i in range(8)]
    serial = [controller.update(q, t).dq for q, t in calls]
    barrier = threading.Barrier(8)
    failures: list[str] = []

    def hammer(index: int) -> None:
        barrier.wait()
        q, t = calls[index]
        for _ in range(30):
            dq = controller.update(q, t).dq
            if not np.array_equal(dq, serial[index]):
                failures.append(f"thread {index}: {dq} != {serial[index]}")
                return

    threads = [threading.Thread(target=hammer, args=(i,)) for i in range(8)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert not failures, failures[:2]


def test_a_controller_reset_while_threads_update_through_python_callbacks_does_not_deadlock() -> None:
    """reset() waited for the controller's turn with the GIL held; an update held the turn, waiting for it."""
    finished = _in_a_fresh_interpreter(
        """
        import threading
        import numpy as np
        import redik

        panda = redik.load("panda", tip="panda_hand_tcp")
        q = np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.6])
        point = panda.frame_placement(q, "panda_hand_tcp").translation
        hand = redik.PositionTask(panda, "panda_hand_tcp", point)
        stack = redik.Stack([hand], limits=[redik.VelocityLimit(panda, 0.01, acceleration=5.0)])
        controller = redik.Controller(stack, 0.01, lambda t: (point + [0.1 * t, 0, 0], np.array([0.1, 0, 0])))

        def update():
            for index in range(500):
                controller.update(q, index * 0.01)

        def reset():
            for _ in range(500):
                controller.reset()

        threads = [threading.Thread(target=work) for work in (update, reset) * 4]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
        print("done")
        """
    )
    assert finished.stdout.split()[-1] == "done"


# -- what an executor returns ----------------------------------------------------


class _Tampering:
    """An executor that runs each work item here and changes its result."""

    def __init__(self, change: Callable[[object], object]) -> None:
        self._change = change

    def submit(self, fn: Callable[..., object], /, *args: object, **kwargs: object) -> Future[object]:
        future: Future[object] = Future()
        future.set_result(self._change(fn(*args, **kwargs)))
        return future


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        (lambda part: None, "is NoneType, not the BatchResult"),
        (lambda part: (part.q,), "is tuple, not the BatchResult"),
        (lambda part: dataclasses.replace(part, q=part.q[:-1]), r"has q of shape \(1, 4\), not \(2, 4\)"),
        (lambda part: dataclasses.replace(part, converged=part.converged[:0]), "has converged of shape"),
    ],
    ids=["none", "a_tuple", "dropped_rows", "no_flags"],
)
def test_what_an_executor_returns_to_solve_batch_is_checked(
    planar: redik.Robot, change: Callable[[object], object], needle: str
) -> None:
    """As ik_batch's (test_ik_batch): None gave a raw AttributeError, dropped rows fewer results."""
    hand = redik.PositionTask(planar, "ee", [1.2, 0.9], axes="xy")
    seeds = np.random.default_rng(0).uniform(-1.0, 1.0, (6, 4))
    honest = redik.solve_batch(hand, None, seeds, workers=2, executor=_Tampering(lambda part: part))
    np.testing.assert_array_equal(honest.q, redik.solve_batch(hand, None, seeds).q)
    with pytest.raises(redik.InvalidInput, match=needle) as info:
        redik.solve_batch(hand, None, seeds, workers=2, executor=_Tampering(change))
    assert "the executor's result for chunk 0 (problems 0 to 1)" in str(info.value)


# -- crashes, run where a segfault cannot take the suite with it ------------------


def test_a_robot_built_from_a_model_without_a_moving_joint_is_refused_in_a_live_interpreter() -> None:
    """redik.Robot(model) with nq=0 ran none of load's checks and crashed at the first task evaluation."""
    finished = _in_a_fresh_interpreter(
        """
        import numpy as np
        import pinocchio as pin
        import redik

        model = pin.Model()
        model.addFrame(pin.Frame("tip", 0, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
        try:
            robot = redik.Robot(model, name="empty")
            task = redik.PositionTask(robot, "tip", [0.0, 0.0, 0.0])
            redik.solve(task, None, np.zeros(0))
        except redik.InvalidInput as error:
            print("refused:", error)
        """
    )
    assert "refused:" in finished.stdout and "no moving joint" in finished.stdout, finished.stdout


# -- coal's tolerance ----------------------------------------------------------


def test_coals_tolerance_is_documented_in_the_collision_guarantee() -> None:
    guarantee = redik.limits.collision.__doc__ or ""
    assert "coal's tolerance" in guarantee and "7.2e-7 m" in guarantee and "a micron" in guarantee


def test_overlapping_ellipsoids_give_depths_and_no_numerical_error(panda_capsules: redik.Robot) -> None:
    """At redik's GJK tolerance of 1e-12, EPA failed on overlapping ellipsoids: a spurious NumericalError."""
    robot = panda_capsules
    q = np.array([0.0, 0.3, 0.0, -1.8, 0.0, 2.0, 0.8])
    kinematics = robot.kinematics(q)
    geometry = robot.collision_model.copy()
    for item in geometry.geometryObjects:
        item.geometry = coal.Ellipsoid(0.06, 0.05, 0.08)
    elbow = kinematics.placement(robot.frame_id("panda_link4")).translation
    rng = np.random.default_rng(0)
    overlaps = 0
    for _ in range(40):
        pose = pin.SE3(pin.rpy.rpyToMatrix(*rng.uniform(-3, 3, 3)), elbow + 0.05 * rng.normal(size=3))
        ellipsoid = redik.Obstacle(coal.Ellipsoid(*rng.uniform(0.03, 0.12, 3)), pose)
        pairs = CollisionPairs(robot, ellipsoid, self_collisions=False, geometry=geometry)
        distances = pairs.signed_distances(kinematics)
        assert np.isfinite(distances).all() and distances.min() > -0.5
        overlaps += int((distances < 0).any())
    assert overlaps > 10  # the case is exercised
