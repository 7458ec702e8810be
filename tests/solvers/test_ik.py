"""General-robot IK: targets met within tol inside the limits, restarts, secondaries, bad input."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

import redik
from redik import _native, zoo
from redik.benchmarks import ik as benchmark
from tests.conftest import zoo_arm

TOL = 1e-6


@pytest.fixture()
def arms(zoo_arms: dict[str, redik.Robot]) -> dict[str, redik.Robot]:
    """Each arm of the zoo, loaded once for the session (baxter's arms share nothing but the file)."""
    return zoo_arms


def _arm(arms: dict[str, redik.Robot], name: str) -> redik.Robot:
    return zoo_arm(arms, name)


def _inside(robot: redik.Robot, q: np.ndarray) -> bool:
    return bool(np.all(q >= robot.lower) and np.all(q <= robot.upper))


def test_small_benchmark_solves_every_target() -> None:
    """The benchmark's own protocol, 20 targets on a 7-joint arm and on one with continuous joints."""
    results = benchmark.run(["panda", "kinova"], targets=20, seed=3)
    for result in results:
        assert result.targets == 20
        assert result.success_rate == 1.0, result.summary()
        assert np.all(result.times > 0.0)
    assert [(r.nq, r.nv, r.redundancy) for r in results] == [(7, 7, 1), (9, 6, 0)]
    table = benchmark.table(results)
    assert "| panda | panda | `panda_hand_tcp` | 7 | 7 | 1 | 100.0 % (20/20) |" in table
    summary = results[0].summary()
    assert summary["failures"] == 0 and summary["D"] == 1


# The number of joints of each arm's chain: the cut keeps the arm and nothing else.
ARM_DOF = {
    "panda": 7, "ur3": 6, "ur5": 6, "ur10": 6, "ur3_limited": 6, "ur5_limited": 6, "ur10_limited": 6,
    "kinova": 6, "xarm7": 7, "z1": 6, "talos_arm": 6, "baxter_left": 7, "baxter_right": 7, "tiago": 7,
    "tiago_pro": 7, "pr2_left": 7, "bravo7": 6, "so100": 5, "so101": 5,
}  # fmt: skip


def test_the_zoo_table_lists_every_arm_with_its_size() -> None:
    assert set(zoo.ARMS) == set(ARM_DOF)


@pytest.mark.parametrize("name", list(zoo.ARMS))
def test_every_zoo_arm_loads_and_reaches_random_poses(arms, name: str) -> None:
    robot = _arm(arms, name)
    tip = zoo.ARMS[name].tip
    assert robot.nv == ARM_DOF[name]
    # The tip rides on the last joint of the chain.
    assert robot.model.frames[robot.frame_id(tip)].parentJoint == robot.model.njoints - 1
    rng = np.random.default_rng(11)
    for _ in range(3):
        goal = robot.frame_placement(robot.random_configuration(rng), tip)
        result = redik.ik(robot, tip, goal, robot.random_configuration(rng), rng=rng)
        position, angle = benchmark.pose_errors(robot, tip, result.q, goal)
        assert result.success and result.converged
        assert position <= TOL and angle <= TOL
        assert result.position_error == pytest.approx(position) and result.rotation_error == pytest.approx(
            angle
        )
        assert _inside(robot, result.q) and pin.isNormalized(robot.model, result.q, 1e-9)


def test_every_iterate_is_inside_the_limits_even_from_a_seed_outside(arms) -> None:
    panda = _arm(arms, "panda")
    rng = np.random.default_rng(2)
    seed = panda.random_configuration(rng)
    seed[[1, 3]] = panda.upper[[1, 3]] + 0.5  # two joints beyond their upper limits
    seed[5] = panda.lower[5] - 1.0  # one below its lower limit
    first_attempts = 0
    for _ in range(10):
        goal = panda.frame_placement(panda.random_configuration(rng), "panda_hand_tcp")
        result = redik.ik(panda, "panda_hand_tcp", goal, seed, rng=rng)
        assert result.success
        assert all(_inside(panda, q) for q in result.history.q)
        if result.restarts == 0:  # the history is that of the attempt from the seed
            np.testing.assert_array_equal(result.history.q[0], np.clip(seed, panda.lower, panda.upper))
            first_attempts += 1
    assert first_attempts >= 1


def test_full_turn_joints_wrap_instead_of_stopping(arms) -> None:
    """UR joints span +-pi (limited) or +-2 pi: a seed outside wraps by whole turns, same pose."""
    ur5 = _arm(arms, "ur5_limited")
    seed = np.array([3.5, -0.5, 0.4, -4.0, 1.0, 7.0])
    wrapped = _native.limits.wrap(ur5.native, seed)
    assert _inside(ur5, wrapped)
    np.testing.assert_allclose((wrapped - seed) / (2 * np.pi), np.round((wrapped - seed) / (2 * np.pi)))
    same = ur5.frame_placement(wrapped, "tool0").homogeneous
    np.testing.assert_allclose(same, ur5.frame_placement(seed, "tool0").homogeneous, atol=1e-12)
    goal = ur5.frame_placement(np.array([3.0, -1.0, 1.0, -3.0, 2.0, -3.0]), "tool0")
    result = redik.ik(ur5, "tool0", goal, seed, rng=0)
    assert result.success and _inside(ur5, result.q)
    np.testing.assert_array_equal(result.history.q[0], wrapped)


def test_a_point_target_leaves_the_orientation_free(arms) -> None:
    panda = _arm(arms, "panda")
    point = np.array([0.4, -0.2, 0.5])
    result = redik.ik(panda, "panda_hand_tcp", point, rng=0)
    assert result.success and result.rotation_error is None
    np.testing.assert_allclose(panda.frame_placement(result.q, "panda_hand_tcp").translation, point, atol=TOL)
    assert result.history.level_costs.shape == (len(result.history.q), 0)


def test_continuous_joints_stay_on_their_manifold(arms) -> None:
    kinova = _arm(arms, "kinova")
    assert (kinova.nq, kinova.nv) == (9, 6)
    rng = np.random.default_rng(4)
    goal = kinova.frame_placement(kinova.random_configuration(rng), "j2s6s200_end_effector")
    result = redik.ik(kinova, "j2s6s200_end_effector", goal, rng=rng)
    assert result.success
    for q in result.history.q:
        assert pin.isNormalized(kinova.model, q, 1e-9)


def test_same_rng_gives_the_same_result(arms) -> None:
    xarm = _arm(arms, "xarm7")
    goal = xarm.frame_placement(xarm.random_configuration(8), "link_eef")
    first = redik.ik(xarm, "link_eef", goal, xarm.random_configuration(9), rng=5)
    second = redik.ik(xarm, "link_eef", goal, xarm.random_configuration(9), rng=5)
    np.testing.assert_array_equal(first.q, second.q)
    assert first.iterations == second.iterations


def test_a_budget_far_beyond_need_gives_the_result_of_a_sufficient_one(arms) -> None:
    # max_iter is a cap, not a size: a run reserves nothing in proportion to it.
    xarm = _arm(arms, "xarm7")
    goal = xarm.frame_placement(xarm.random_configuration(8), "link_eef")
    seed = xarm.random_configuration(9)
    sufficient = redik.ik(xarm, "link_eef", goal, seed, rng=5)
    vast = redik.ik(xarm, "link_eef", goal, seed, max_iter=10**12, rng=5)
    assert sufficient.success and vast.success
    assert vast.iterations <= sufficient.iterations


def test_unreachable_target_returns_the_best_q_without_raising(arms) -> None:
    panda = _arm(arms, "panda")
    far = pin.SE3(np.eye(3), np.array([3.0, 0.0, 0.5]))  # the Panda reaches about 0.9 m
    result = redik.ik(panda, "panda_hand_tcp", far, restarts=3, rng=0)
    assert not result.success and not result.converged
    assert result.restarts == 3
    assert np.all(np.isfinite(result.q)) and _inside(panda, result.q)
    reach = np.linalg.norm(panda.frame_placement(result.q, "panda_hand_tcp").translation - far.translation)
    assert result.position_error == pytest.approx(reach)
    assert 1.5 < result.position_error < 3.0


def test_restarts_rescue_a_seed_that_gets_stuck(arms) -> None:
    """A seed whose descent stalls (without restarts) is solved once restarts are allowed."""
    panda = _arm(arms, "panda")
    rng = np.random.default_rng(0)
    for _ in range(50):
        goal = panda.frame_placement(panda.random_configuration(rng), "panda_hand_tcp")
        seed = panda.random_configuration(rng)
        alone = redik.ik(panda, "panda_hand_tcp", goal, seed, restarts=0)
        if not alone.success:
            break
    else:
        pytest.fail("every one of 50 random seeds converged without a restart")
    assert alone.restarts == 0 and alone.iterations < 100
    rescued = redik.ik(panda, "panda_hand_tcp", goal, seed, rng=1)
    assert rescued.success and rescued.restarts >= 1


# -- secondary tasks ---------------------------------------------------------


def _secondaries(robot: redik.Robot, tip: str) -> dict[str, redik.Task | list[redik.Task]]:
    return {
        "manipulability": redik.ManipulabilityTask(robot, tip),  # scalar: l = 1 < D
        "joint_limits": redik.JointCentringTask(robot),
        "stack": [redik.JointCentringTask(robot), redik.ManipulabilityTask(robot, tip, rows="linear")],
    }


@pytest.mark.parametrize("method", redik.METHODS)
@pytest.mark.parametrize("kind", ["manipulability", "joint_limits", "stack"])
def test_secondary_walk_keeps_the_primary_within_tol_and_lowers_the_cost(
    arms, method: str, kind: str
) -> None:
    panda = _arm(arms, "panda")
    tip = "panda_hand_tcp"
    rng = np.random.default_rng(6)
    improved = 0
    for _ in range(3):
        goal = panda.frame_placement(panda.random_configuration(rng), tip)
        secondary = _secondaries(panda, tip)[kind]
        plain = redik.ik(panda, tip, goal, panda.random_configuration(rng), rng=rng)
        result = redik.ik(panda, tip, goal, plain.q, secondary=secondary, method=method, rng=rng)
        assert result.success and result.converged and result.method == method
        history = result.history
        assert history.level_costs.shape == (len(history.q), 1 if kind != "stack" else 2)
        # q0 already meets the target, so every iterate is on the walk.
        for q in history.q:
            assert max(benchmark.pose_errors(panda, tip, q, goal)) <= TOL
            assert _inside(panda, q)
        first, last = history.level_costs[0], history.level_costs[-1]
        assert last[0] <= first[0]
        improved += last[0] < 0.99 * first[0]
    assert improved >= 2


def test_manipulability_walk_climbs_to_a_local_maximum_on_the_self_motion(arms) -> None:
    panda = _arm(arms, "panda")
    tip = "panda_hand_tcp"
    task = redik.ManipulabilityTask(panda, tip)
    pose = redik.PoseTask(panda, tip, pin.SE3.Identity())
    rng = np.random.default_rng(12)
    for _ in range(3):
        goal = panda.frame_placement(panda.random_configuration(rng), tip)
        pose.target = goal
        start = redik.ik(panda, tip, goal, panda.random_configuration(rng), rng=rng).q
        result = redik.ik(panda, tip, goal, start, secondary=task, rng=rng)
        values = np.array([task.manipulability(panda.kinematics(q)) for q in result.history.q])
        assert np.all(np.diff(values) > 0.0)
        # s = 1 / (w + eps): the recorded cost is 1 / (2 w^2)
        np.testing.assert_allclose(result.history.cost, 0.5 / (values + 1e-12) ** 2, rtol=1e-9)
        # No small self-motion that stays inside the limits does better (D = 1 on the Panda).
        null = np.linalg.svd(pose.jacobian(result.q))[2][-1]
        for sign in (1.0, -1.0):
            q = result.q + sign * 0.02 * null
            for _ in range(4):  # back onto the target
                q = q - np.linalg.pinv(pose.jacobian(q)) @ pose.residual(q)
            if panda.within_limits(q):
                assert task.manipulability(panda.kinematics(q)) <= values[-1] * (1.0 + 1e-6)


def test_no_redundancy_skips_the_secondary_with_a_warning(arms) -> None:
    ur5 = _arm(arms, "ur5")
    goal = ur5.frame_placement(ur5.random_configuration(3), "tool0")
    with pytest.warns(redik.RedundancyWarning, match="no redundancy"):
        result = redik.ik(ur5, "tool0", goal, secondary=redik.JointCentringTask(ur5), rng=0)
    assert result.success
    assert result.history.level_costs.shape == (len(result.history.q), 1)
    # A point target leaves three degrees of freedom: no warning, and the walk runs.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        point = redik.ik(ur5, "tool0", goal.translation, secondary=redik.JointCentringTask(ur5), rng=0)
    assert point.success and point.history.cost[-1] < point.history.cost[0]


# -- bad input ---------------------------------------------------------------


def test_unknown_frame_suggests_the_closest_names(arms) -> None:
    panda = _arm(arms, "panda")
    with pytest.raises(redik.FrameNotFound) as info:
        redik.ik(panda, "panda_hand_tpc", [0.4, 0.0, 0.5])
    assert info.value.suggestions[0] == "panda_hand_tcp"
    assert "panda_hand_tcp" in str(info.value)


def test_a_frame_no_joint_moves_is_a_chain_error(arms) -> None:
    panda = _arm(arms, "panda")
    with pytest.raises(redik.ChainError, match="panda_link0"):
        redik.ik(panda, "panda_link0", [0.4, 0.0, 0.5])


@pytest.mark.parametrize(
    ("arguments", "error", "needle"),
    [
        ({"target": np.eye(4)}, redik.InvalidInput, "pinocchio.SE3"),
        ({"target": [0.1, 0.2]}, redik.InvalidInput, "3-D point"),
        ({"target": [0.1, np.nan, 0.2]}, redik.InvalidInput, "target[1]"),
        ({"q0": np.zeros(3)}, redik.InvalidInput, "q0"),
        ({"method": "newton"}, redik.InvalidInput, "'best'"),
        ({"tol": 0.0}, redik.InvalidInput, "tol"),
        ({"max_iter": 0}, redik.InvalidInput, "max_iter"),
        ({"restarts": -1}, redik.InvalidInput, "restarts"),
        ({"restarts": 2.5}, redik.InvalidInput, "integer"),
        ({"ks": -1.0}, redik.InvalidInput, "ks"),
        ({"secondary": "posture"}, redik.InvalidInput, "secondary"),
        ({"secondary": [None]}, redik.InvalidInput, "secondary task 0"),
    ],
)
def test_bad_arguments(arms, arguments: dict, error: type[Exception], needle: str) -> None:
    panda = _arm(arms, "panda")
    call = {"target": [0.4, 0.0, 0.5], **arguments}
    with pytest.raises(error, match=needle.replace("[", r"\[").replace("(", r"\(")):
        redik.ik(panda, "panda_hand_tcp", **call)


def test_secondary_of_another_robot_and_a_non_robot_are_rejected(arms) -> None:
    panda, ur5 = _arm(arms, "panda"), _arm(arms, "ur5")
    with pytest.raises(redik.InvalidInput, match="another Robot"):
        redik.ik(panda, "panda_hand_tcp", [0.4, 0.0, 0.5], secondary=redik.JointCentringTask(ur5))
    with pytest.raises(redik.InvalidInput, match=r"redik\.Robot"):
        redik.ik(panda.model, "panda_hand_tcp", [0.4, 0.0, 0.5])


def test_unknown_zoo_arm_lists_the_arms() -> None:
    with pytest.raises(redik.InvalidInput, match="ur5"):
        zoo.load_arm("ur6")


def test_ik_finds_the_papers_torque_minimum_on_its_arm(planar: redik.Robot) -> None:
    """Section 6 through ik: the hand at p0, then the torques; best projection reaches |tau| = 1.22."""
    from tests.conftest import PAPER_FORCE, PAPER_Q0, PAPER_TARGET

    torque = redik.StaticTorqueTask(planar, "ee", PAPER_FORCE)
    target = np.append(PAPER_TARGET, 0.0)
    result = redik.ik(planar, "ee", target, PAPER_Q0, secondary=torque, method="best", rng=0)
    assert result.success and result.converged
    np.testing.assert_allclose(planar.frame_placement(result.q, "ee").translation, target, atol=TOL)
    assert np.linalg.norm(torque.residual(result.q)) == pytest.approx(1.2170, abs=1e-3)
