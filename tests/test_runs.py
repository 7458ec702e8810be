"""How a problem iterates (redik.solvers.runs): the line search, its stopping rule, and its batches."""

from __future__ import annotations

import json

import numpy as np
import pinocchio as pin
import pytest
from conftest import PAPER_Q0, ROOT

import redik
from redik.experiments.ground_truth import torque_extremum
from redik.experiments.paper import paper_tasks

LIMIT_CYCLES = json.loads((ROOT / "tests" / "data" / "limit_cycles.json").read_text())["cases"]
CRAWLS = json.loads((ROOT / "tests" / "data" / "line_search_crawls.json").read_text())["cases"]


def _problem(robot: redik.Robot, rng: np.random.Generator, kind: str) -> tuple[list[redik.Task], np.ndarray]:
    """A reachable position primary, a secondary of the given kind, and a start near the manifold."""
    tip = robot.tip or "ee"
    on = robot.random_configuration(rng)
    axes = "xy" if robot.name == "planar_4r" else "xyz"
    point = robot.frame_placement(on, tip).translation[["xyz".index(a) for a in axes]]
    hand = redik.PositionTask(robot, tip, point, axes=axes)
    if kind == "torque":
        secondary: redik.Task = redik.StaticTorqueTask(robot, tip, rng.standard_normal(3))
    else:
        secondary = redik.PostureTask(robot, robot.random_configuration(rng))
    start = pin.integrate(robot.model, on, 0.05 * rng.standard_normal(robot.nv))
    return [hand, secondary], start


@pytest.mark.parametrize("robot_name", ["planar", "panda", "ur5", "kinova", "so100"])
@pytest.mark.parametrize("method", redik.METHODS)
def test_the_line_search_lowers_the_cost_and_keeps_the_primary(
    robot_name: str, method: redik.Method, request: pytest.FixtureRequest
) -> None:
    robot = request.getfixturevalue(robot_name)
    rng = np.random.default_rng(5)
    for kind in ("torque", "posture"):
        tasks, start = _problem(robot, rng, kind)
        result = redik.solve(tasks, start, method=method, step_control="line_search", max_iter=200)
        history = result.history
        assert np.all(history.primary <= 1e-10), f"{kind}: the primary left its manifold"
        assert np.all(np.diff(history.cost) < 0.0), f"{kind}: an accepted step did not lower the cost"
        assert result.evaluations >= len(history.q)
        if result.converged:
            kinematics = robot.kinematics(result.q)
            residual, jacobian = tasks[1].evaluate(kinematics)
            gradient = np.linalg.norm(jacobian.T @ (tasks[1].weight * residual))
            assert history.stationarity[-1] <= redik.LineSearch().stationarity * gradient


def test_best_projection_with_the_line_search_reaches_the_paper_minimum() -> None:
    hand, torque = paper_tasks()
    result = redik.solve(hand, torque, PAPER_Q0, method="best", step_control="line_search")
    assert result.converged
    assert np.linalg.norm(torque.residual(result.q)) == pytest.approx(1.2170, abs=5e-5)
    assert result.iterations < 20  # against 94 at the paper's fixed gains


@pytest.mark.parametrize("case", LIMIT_CYCLES, ids=lambda case: f"target{case['target_index']}")
def test_where_the_fixed_gains_circle_the_line_search_converges(case: dict) -> None:
    hand, torque = paper_tasks(case["target"])
    q0 = np.array(case["q0"])
    fixed = redik.solve(hand, torque, q0, method="best", kp=0.5, ks=0.25, max_iter=3000)
    assert not fixed.converged and fixed.history.step[-1] > 1e-6  # still moving: a limit cycle
    searched = redik.solve(hand, torque, q0, method="best", step_control="line_search", max_iter=1000)
    assert searched.converged
    assert np.linalg.norm(hand.residual(searched.q)) <= 1e-10
    minimum = torque_extremum(np.array(case["target"]))
    assert np.linalg.norm(torque.residual(searched.q)) >= minimum.torque_norm - 1e-9


@pytest.mark.parametrize("case", CRAWLS, ids=lambda case: f"target{case['target_index']}")
def test_where_an_undamped_search_crawls_the_adaptive_damping_converges(case: dict) -> None:
    """Far from the base a search without damping crawls to its cap or stalls; the default one converges."""
    hand, torque = paper_tasks(case["target"])
    q0 = np.array(case["q0"])
    settings = {"method": "best", "max_iter": 1000}
    crawling = redik.solve(hand, torque, q0, step_control=redik.LineSearch(adapt=False), **settings)
    assert not crawling.converged
    if case["undamped_end"] == "cap":
        assert crawling.iterations == 1000
        assert crawling.history.cost[-1] < crawling.history.cost[-100]  # still descending, slowly
    else:  # no trial down to alpha = min_step met Armijo's condition
        assert crawling.iterations < 1000
    fixed = redik.solve(hand, torque, q0, step_control=redik.LineSearch(adapt=False), damping=0.1, **settings)
    adaptive = redik.solve(hand, torque, q0, step_control="line_search", **settings)
    minimum = torque_extremum(np.array(case["target"]))
    for damped in (fixed, adaptive):
        assert damped.converged and damped.iterations < 1000
        assert np.linalg.norm(hand.residual(damped.q)) <= 1e-10
        # Converged means stationary on the manifold: the projected gradient vanishes (relative).
        residual, jacobian = torque.residual(damped.q), torque.jacobian(damped.q)
        gradient = np.linalg.norm(jacobian.T @ (torque.weight * residual))
        assert damped.history.stationarity[-1] <= redik.LineSearch().stationarity * gradient
        assert np.all(np.diff(damped.history.cost) < 0.0)
        assert np.linalg.norm(torque.residual(damped.q)) >= minimum.torque_norm - 1e-9


def test_the_adaptive_damping_is_no_damping_where_full_steps_hold() -> None:
    """Near the base full steps hold: the adaptive search takes the undamped search's steps, bit for bit."""
    hand, torque = paper_tasks()
    undamped = redik.solve(hand, torque, PAPER_Q0, step_control=redik.LineSearch(adapt=False))
    adaptive = redik.solve(hand, torque, PAPER_Q0, step_control="line_search")
    assert adaptive.converged and undamped.converged
    steps = min(len(adaptive.history.q), len(undamped.history.q))
    # The first steps agree while mu is 0; the runs may part once a step is shortened.
    np.testing.assert_array_equal(adaptive.history.q[:2], undamped.history.q[:2])
    assert steps >= 2
    assert np.linalg.norm(torque.residual(adaptive.q)) == pytest.approx(
        np.linalg.norm(torque.residual(undamped.q)), abs=1e-9
    )


def test_adapt_must_be_a_bool() -> None:
    with pytest.raises(redik.InvalidInput, match="adapt must be True or False"):
        redik.LineSearch(adapt="yes")  # type: ignore[arg-type]


def test_gradient_projection_stops_where_its_direction_climbs() -> None:
    """Eq. (28)'s N J_S^+ ds is no descent direction in general: the line search stops there."""
    hand, torque = paper_tasks()
    result = redik.solve(hand, torque, PAPER_Q0, method="gradient", step_control="line_search")
    assert not result.converged
    direction = redik.step(hand, torque, result.q, method="gradient").dq_secondary
    kinematics = hand.robot.kinematics(result.q)
    residual, jacobian = torque.evaluate(kinematics)
    assert residual @ (jacobian @ direction) >= 0.0


@pytest.mark.parametrize("step_control", ["fixed", "line_search"])
def test_a_batch_gives_each_problem_what_solve_gives_it(step_control: str) -> None:
    hand, torque = paper_tasks()
    rng = np.random.default_rng(2)
    seeds = rng.uniform(-np.pi, np.pi, (6, 4))
    targets = [np.array([1.2, 0.9]), np.array([-0.5, 1.7]), np.array([2.0, -1.0])] * 2
    batch = redik.solve_batch(
        hand, torque, seeds, targets=targets, step_control=step_control, kp=0.5, ks=0.25, max_iter=300
    )
    for b, (seed, target) in enumerate(zip(seeds, targets, strict=True)):
        task, load = paper_tasks(target)
        single = redik.solve(task, load, seed, step_control=step_control, kp=0.5, ks=0.25, max_iter=300)
        np.testing.assert_array_equal(batch.q[b], single.q)
        assert (batch.converged[b], batch.iterations[b], batch.evaluations[b]) == (
            single.converged,
            single.iterations,
            single.evaluations,
        )


def test_several_starts_keep_the_best_run() -> None:
    hand, torque = paper_tasks([-1.9, 0.15])
    result = redik.solve(hand, torque, PAPER_Q0, step_control="line_search", starts=5, rng=3)
    robot = hand.robot
    generator = np.random.default_rng(3)
    seeds = [PAPER_Q0, *(robot.random_configuration(generator) for _ in range(4))]
    singles = [redik.solve(hand, torque, seed, step_control="line_search") for seed in seeds]
    met = [s for s in singles if s.history.primary[-1] <= 1e-10]
    best = min(met, key=lambda s: (not s.converged, s.history.cost[-1]))
    np.testing.assert_array_equal(result.q, best.q)
    assert result.history.cost[-1] == min(s.history.cost[-1] for s in met if s.converged == best.converged)


def test_bad_step_controls_are_refused() -> None:
    hand, torque = paper_tasks()
    with pytest.raises(redik.InvalidInput, match="step_control"):
        redik.solve(hand, torque, PAPER_Q0, step_control="newton")  # type: ignore[arg-type]
    with pytest.raises(redik.InvalidInput, match="shrink"):
        redik.LineSearch(shrink=1.5)
    with pytest.raises(redik.InvalidInput, match="starts"):
        redik.solve(hand, torque, PAPER_Q0, starts=0)
