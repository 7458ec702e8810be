"""The workspace study and its ground truth, which must be right independently of the methods."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import redik
from redik.experiments import ground_truth, workspace
from redik.experiments.paper import FIG3, angular_distance, paper_tasks, run, torque_minimum

# Targets across the disc: the centre, inside, near the rim, on the axes, and the paper's p0.
TARGETS = np.array([[0.05, 0.0], [1.2, 0.9], [-1.94, -0.96], [0.0, 2.1], [-2.9, 1.1], [3.2, -0.4]])


def _sampled(target: np.ndarray, rng: np.random.Generator, count: int = 400_000) -> np.ndarray:
    """|tau| at random points of the self-motion manifold, every chart and branch."""
    values = []
    for pair in (0, 1, 2):
        q, feasible = ground_truth.self_motion(target, rng.uniform(-np.pi, np.pi, (count, 2)), pair)
        norms = np.linalg.norm(ground_truth.static_torques(q, (0.0, 1.0)), axis=-1)
        values.append(norms[feasible])
    return np.concatenate(values)


def test_planar_kinematics_agree_with_pinocchio(planar: redik.Robot) -> None:
    torque = redik.StaticTorqueTask(planar, "ee", force=[0.3, -1.7, 0.0])
    for q in np.random.default_rng(0).uniform(-4.0, 4.0, (20, 4)):
        tip = ground_truth.joint_positions(q)[-1]
        np.testing.assert_allclose(tip, planar.frame_placement(q, "ee").translation[:2], atol=1e-12)
        np.testing.assert_allclose(
            ground_truth.static_torques(q, (0.3, -1.7)), torque.residual(q), atol=1e-12
        )


@pytest.mark.parametrize("pair", [0, 1, 2])
def test_every_chart_lands_on_the_target(planar: redik.Robot, pair: int) -> None:
    target = np.array([0.7, -1.6])
    free = np.random.default_rng(pair).uniform(-np.pi, np.pi, (300, 2))
    q, feasible = ground_truth.self_motion(target, free, pair)
    assert feasible.mean() > 0.2
    for configuration in q[feasible][:50]:
        np.testing.assert_allclose(
            planar.frame_placement(configuration, "ee").translation[:2], target, atol=1e-12
        )
    elbows = q[..., pair + 1]
    assert np.all(elbows[feasible[:, 0], 0] >= 0.0) and np.all(elbows[feasible[:, 1], 1] <= 0.0)


@pytest.mark.parametrize("target", TARGETS, ids=lambda t: f"({t[0]:g},{t[1]:g})")
def test_extrema_are_never_beaten_by_dense_sampling(target: np.ndarray) -> None:
    samples = _sampled(target, np.random.default_rng(1))
    minimum = ground_truth.torque_extremum(target)
    maximum = ground_truth.torque_extremum(target, maximum=True)
    assert samples.min() >= minimum.torque_norm - 1e-12
    assert samples.max() <= maximum.torque_norm + 1e-12
    # ... and sampling comes close to them: the extrema are attained, not bounds.
    assert samples.min() <= minimum.torque_norm * 1.01
    assert samples.max() >= maximum.torque_norm * 0.99
    for extremum in (minimum, maximum):
        np.testing.assert_allclose(ground_truth.joint_positions(extremum.q)[-1], target, atol=1e-12)
        norm = np.linalg.norm(ground_truth.static_torques(extremum.q, (0.0, 1.0)))
        assert norm == pytest.approx(extremum.torque_norm, rel=1e-14)


def test_the_minimum_at_p0_is_where_best_projection_converges() -> None:
    truth = torque_minimum()
    result = run(FIG3[0], truth.q).result
    assert result.converged
    _, torque = paper_tasks()
    assert np.linalg.norm(torque.residual(result.q)) == pytest.approx(truth.torque_norm, abs=1e-12)
    np.testing.assert_allclose(ground_truth.wrap(result.q - truth.q), 0.0, atol=1e-6)


def test_the_fixed_point_diagnostic_predicts_where_runs_settle() -> None:
    hand, torque = paper_tasks()
    best, gradient = workspace.PAPER_GAINS[0], workspace.PAPER_GAINS[1]
    truth = torque_minimum()
    # At p0 the minimum is a stable fixed point of (a) (the paper's run converges there) and no
    # fixed point of (b) at all.
    assert workspace.fixed_point_radius(hand, torque, truth.q, best) < 1.0
    assert np.isnan(workspace.fixed_point_radius(hand, torque, truth.q, gradient))
    # At this target the minimum is an unstable fixed point of (a): a run started a hair from
    # it does not stay.
    target = np.array([-1.9, 0.15])
    hand.target = target
    unstable = ground_truth.torque_extremum(target)
    assert workspace.fixed_point_radius(hand, torque, unstable.q, best) > 1.0
    start = unstable.q + 1e-7
    result = redik.solve(hand, torque, start, method="best", kp=best.kp, ks=best.ks, max_iter=2000)
    assert angular_distance(result.q, unstable.q) > 1e-3


def test_an_unreachable_target_is_refused() -> None:
    with pytest.raises(redik.InvalidInput, match="outside the reachable annulus"):
        ground_truth.torque_extremum([3.0, 2.0])
    with pytest.raises(redik.InvalidInput, match="finite planar point"):
        ground_truth.torque_extremum([np.nan, 0.0])


def test_reach_and_spread_targets() -> None:
    assert ground_truth.reach() == (0.0, pytest.approx(3.4))
    assert ground_truth.reach((1.0, 3.0, 0.5, 0.5)) == (pytest.approx(1.0), pytest.approx(5.0))
    targets = workspace.spread_targets(200)
    radii = np.hypot(*targets.T)
    assert targets.shape == (200, 2)
    assert radii.min() > 0.0 and radii.max() <= 0.98 * 3.4
    inner = np.hypot(*workspace.spread_targets(50, links=(1.0, 3.0, 0.5, 0.5)).T)
    assert inner.min() >= 1.0 + 0.02 * 5.0 and inner.max() <= 0.98 * 5.0
    # Evenly spread: every quarter of the disc by area holds a quarter of the targets.
    quarter = np.histogram(radii**2, bins=np.linspace(radii.min() ** 2, radii.max() ** 2, 5))[0]
    assert np.all(np.abs(quarter - 50) <= 1)
    # ... and so does every quadrant, up to the pattern's discreteness.
    quadrants = np.histogram2d(*targets.T, bins=[[-4, 0, 4], [-4, 0, 4]])[0]
    assert np.all(np.abs(quadrants - 50) <= 5)


@pytest.fixture(scope="module")
def small_study() -> workspace.WorkspaceStudy:
    setting = workspace.WorkspaceSetting(targets=6, starts=2, max_iter=3000, chunk=2)
    with ThreadPoolExecutor(max_workers=1) as executor:
        return workspace.run_study(setting, executor=executor, progress=False)


def test_the_study_runs_on_any_executor_and_keeps_target_order(small_study: workspace.WorkspaceStudy) -> None:
    runs = small_study.runs
    assert runs.indices.tolist() == list(range(6))
    assert runs.torque_norm.shape == (len(workspace.PAPER_GAINS), 6, 2)
    # Each target's ground truth is where that target is: its minimiser reaches it.
    for index, target in enumerate(small_study.targets):
        np.testing.assert_allclose(ground_truth.joint_positions(runs.minimiser[index])[-1], target, atol=1e-9)


def test_no_run_ends_below_the_ground_truth(small_study: workspace.WorkspaceStudy) -> None:
    for gains in range(len(workspace.PAPER_GAINS)):
        ratio = small_study.cost_ratio(gains)
        on_manifold = small_study.runs.primary_error[gains] <= workspace.PRIMARY_TOLERANCE
        assert on_manifold.any()
        assert np.all(ratio[on_manifold] >= 1.0 - 1e-9)
        assert np.all(np.isinf(ratio[~on_manifold]))


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="finding: (a) at kp = 0.5, ks = 0.25 converges from 68.5 % of the starts of the full study; "
    "at 32.5 % of its targets the global minimum is an unstable fixed point of (a) and runs circle",
)
def test_a_converges_in_a_modest_number_of_iterations_across_the_workspace(
    small_study: workspace.WorkspaceStudy,
) -> None:
    # "It was also observed that the convergence was assured in a relatively modest number of iterations."
    assert small_study.setting.gains[0] == workspace.Gains("best", 0.5, 0.25)
    assert small_study.runs.converged[0].all()
    assert np.all(small_study.runs.iterations[0] <= 1000)


def test_statistics_follow_their_definitions(small_study: workspace.WorkspaceStudy) -> None:
    for index, stats in enumerate(small_study.statistics()):
        found = small_study.cost_ratio(index) <= 1.01
        assert stats.global_rate == pytest.approx(found.mean())
        assert stats.median_iterations == np.median(small_study.runs.iterations[index])
        assert stats.median_cost_ratio == np.median(small_study.cost_ratio(index))
        assert stats.target_rate >= stats.global_rate - 1e-12
        assert set(stats.as_dict()) >= {"global_rate", "median_iterations", "median_cost_ratio"}


def test_study_refuses_an_empty_setting() -> None:
    with pytest.raises(redik.InvalidInput, match="targets, starts and chunk"):
        workspace.run_study(workspace.WorkspaceSetting(targets=0), progress=False)


def test_the_progress_bar_weighs_the_far_targets_at_fixed_gains_only() -> None:
    fixed = workspace.expected_costs(workspace.FULL)
    radius = np.linalg.norm(workspace.spread_targets(workspace.FULL.targets, workspace.FULL.margin), axis=1)
    assert fixed.shape == (workspace.FULL.targets,)
    assert np.all(fixed[radius <= 0.5 * radius.max()] == 1.0)
    assert np.all(np.diff(fixed[np.argsort(radius)]) >= 0.0) and 2.0 < fixed.max() < 3.5
    assert np.all(workspace.expected_costs(workspace.FULL_LINE_SEARCH) == 1.0)
