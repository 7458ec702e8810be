"""Batched IK: target by target what separate ik calls give, wherever the work runs; bad input."""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Executor, Future, ThreadPoolExecutor
from typing import Any

import numpy as np
import pinocchio as pin
import pytest

import redik
from redik.solvers.ik_batch import IKBatchResult

TIP = "panda_hand_tcp"

_LAST_ROW_OF_ONES = np.eye(4)[None].copy()
_LAST_ROW_OF_ONES[0, 3] = 1.0


def _problems(robot: redik.Robot, count: int, seed: int) -> tuple[list[pin.SE3], np.ndarray]:
    rng = np.random.default_rng(seed)
    goals = [robot.frame_placement(robot.random_configuration(rng), TIP) for _ in range(count)]
    return goals, np.array([robot.random_configuration(rng) for _ in range(count)])


def _separately(robot: redik.Robot, targets: list, seeds: np.ndarray | None, rng: int) -> IKBatchResult:
    """One ik call per target, in turn, all drawing from one generator."""
    generator = np.random.default_rng(rng)
    return _stacked(
        [
            redik.ik(robot, TIP, target, None if seeds is None else seeds[i], rng=generator)
            for i, target in enumerate(targets)
        ]
    )


def _stacked(singles: list[redik.IKResult]) -> IKBatchResult:
    """Separate results as one batch result, to compare with."""
    rotation = [single.rotation_error for single in singles]
    return IKBatchResult(
        q=np.array([single.q for single in singles]),
        success=np.array([single.success for single in singles]),
        iterations=np.array([single.iterations for single in singles]),
        restarts=np.array([single.restarts for single in singles]),
        position_error=np.array([single.position_error for single in singles]),
        rotation_error=None if rotation[0] is None else np.array(rotation),
    )


def _assert_same(batch: IKBatchResult, expected: IKBatchResult) -> None:
    assert len(batch) == len(expected)
    for name in ("q", "success", "iterations", "restarts", "position_error"):
        np.testing.assert_array_equal(getattr(batch, name), getattr(expected, name), err_msg=name)
    if expected.rotation_error is None:
        assert batch.rotation_error is None
    else:
        assert batch.rotation_error is not None
        np.testing.assert_array_equal(batch.rotation_error, expected.rotation_error)


def test_each_target_gets_what_a_separate_ik_call_gives(panda: redik.Robot) -> None:
    goals, seeds = _problems(panda, 40, 0)
    singles = _separately(panda, goals, seeds, rng=5)
    batch = redik.ik_batch(panda, TIP, goals, seeds, rng=5)
    _assert_same(batch, singles)
    assert batch.success.all() and batch.success_rate == 1.0
    assert batch.restarts.max() >= 1  # some targets needed the restarts, drawn from their own seeds
    assert batch.q.shape == (40, 7) and batch.success.dtype == bool
    # Homogeneous transforms are the same targets; a Generator is consumed as the calls would.
    generator = np.random.default_rng(5)
    again = redik.ik_batch(panda, TIP, np.array([goal.homogeneous for goal in goals]), seeds, rng=generator)
    _assert_same(again, singles)
    assert (
        generator.integers(0, 2**64, dtype=np.uint64)
        == np.random.default_rng(5).integers(0, 2**64, size=41, dtype=np.uint64)[40]
    )


def test_points_and_shared_or_default_seeds(panda: redik.Robot) -> None:
    goals, seeds = _problems(panda, 12, 1)
    points = np.array([goal.translation for goal in goals])
    _assert_same(redik.ik_batch(panda, TIP, points, rng=2), _separately(panda, list(points), None, rng=2))
    shared = np.tile(seeds[0], (12, 1))
    _assert_same(redik.ik_batch(panda, TIP, goals, seeds[0], rng=3), _separately(panda, goals, shared, rng=3))


def test_a_robot_through_pinocchio_gives_the_same_too() -> None:
    robot = redik.load("panda", tip=TIP, floating_base=True)
    rng = np.random.default_rng(6)
    goals = [robot.frame_placement(robot.random_configuration(rng), TIP) for _ in range(4)]
    _assert_same(redik.ik_batch(robot, TIP, goals, rng=7), _separately(robot, goals, None, rng=7))


def test_work_units_in_an_executor_or_in_processes_change_nothing(panda: redik.Robot) -> None:
    goals, seeds = _problems(panda, 30, 2)
    local = redik.ik_batch(panda, TIP, goals, seeds, rng=8)
    with ThreadPoolExecutor(3) as executor:
        threaded = redik.ik_batch(panda, TIP, goals, seeds, rng=8, executor=executor)
    _assert_same(threaded, local)
    _assert_same(redik.ik_batch(panda, TIP, goals, seeds, rng=8, workers=2), local)


def test_an_unreachable_target_is_reported_not_raised(panda: redik.Robot) -> None:
    far = pin.SE3(np.eye(3), np.array([3.0, 0.0, 0.5]))
    near = panda.frame_placement(panda.random_configuration(1), TIP)
    batch = redik.ik_batch(panda, TIP, [far, near], restarts=2, rng=0)
    assert batch.success.tolist() == [False, True]
    assert batch.restarts[0] == 2 and 1.5 < batch.position_error[0] < 3.0
    assert all(panda.within_limits(q) for q in batch.q)


@pytest.mark.parametrize(
    ("arguments", "needle"),
    [
        ({"targets": []}, "n >= 1"),
        ({"targets": np.zeros((2, 4))}, "shape"),
        ({"targets": np.zeros((2, 4, 4))}, r"targets\[0\]"),
        ({"targets": [[0.1, np.nan, 0.2]]}, "finite"),
        ({"targets": pin.SE3.Identity()}, "sequence"),
        ({"targets": "poses"}, "targets"),
        ({"targets": [[True, False, True]]}, "bool"),
        ({"targets": [["0.4", "0", "0.5"]]}, "str"),
        ({"targets": np.array([[0.4 + 0j, 0.0, 0.5]])}, "complex"),
        (
            {"targets": _LAST_ROW_OF_ONES},
            r"targets\[0\].*last row is \[1.0, 1.0, 1.0, 1.0\], not \[0, 0, 0, 1\]",
        ),
        ({"q0": np.zeros((3, 7))}, "one per target"),
        ({"q0": np.zeros(3)}, "q0"),
        ({"tol": -1.0}, "tol"),
        ({"restarts": -1}, "restarts"),
        ({"workers": -2}, "workers"),
        ({"rng": -1}, "rng"),
        ({"executor": object()}, "submit"),
    ],
)
def test_bad_arguments(panda: redik.Robot, arguments: dict, needle: str) -> None:
    call = {"targets": [[0.4, 0.0, 0.5], [0.3, 0.1, 0.6]], **arguments}
    with pytest.raises(redik.InvalidInput, match=needle):
        redik.ik_batch(panda, TIP, **call)


def test_a_frame_no_joint_moves_and_a_non_robot_are_rejected(panda: redik.Robot) -> None:
    with pytest.raises(redik.ChainError):
        redik.ik_batch(panda, "panda_link0", [[0.4, 0.0, 0.5]])
    with pytest.raises(redik.FrameNotFound):
        redik.ik_batch(panda, "panda_hand_tpc", [[0.4, 0.0, 0.5]])
    with pytest.raises(redik.InvalidInput, match=r"redik\.Robot"):
        redik.ik_batch(panda.model, TIP, [[0.4, 0.0, 0.5]])


class _Tampering(Executor):
    """Runs each submitted call here, then hands back what ``change`` makes of its result."""

    def __init__(self, change: Callable[[Any], Any]) -> None:
        self._change = change

    def submit(self, fn: Callable[..., Any], /, *args: Any, **kwargs: Any) -> Future[Any]:
        future: Future[Any] = Future()
        future.set_result(self._change(fn(*args, **kwargs)))
        return future


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        (
            lambda solutions: type(solutions)(*(rows[:-1] for rows in solutions)),
            r"shape \(2, 7\), not \(3, 7\)",
        ),
        (lambda solutions: None, "None"),
        (lambda solutions: tuple(solutions), "tuple"),
        (lambda solutions: solutions._replace(q=solutions.q[:, :3]), "q"),
    ],
    ids=["dropped_rows", "none", "a_tuple", "short_q"],
)
def test_what_an_executor_returns_is_checked(panda: redik.Robot, change, needle: str) -> None:
    """Dropped rows gave 8 results for 12 targets; None gave a raw TypeError."""
    goals, seeds = _problems(panda, 12, seed=5)
    with pytest.raises(redik.InvalidInput, match=needle) as info:
        redik.ik_batch(panda, TIP, goals, seeds, rng=1, restarts=0, executor=_Tampering(change))
    assert "executor" in str(info.value) and "work unit" in str(info.value)
