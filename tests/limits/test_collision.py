"""Collisions: the velocity damper's rows, the start check, and what it refuses."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import redik

SPHERE = 0.05


Q = np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.6])


def _beside_link3(robot: redik.Robot, distance: float) -> tuple[np.ndarray, int]:
    """A sphere centre ``distance`` away from link 3's capsule, out from its axis, and the capsule's index.

    Out along the capsule's -x, half-way to one end: there the other links are
    more than 8 cm further away.
    """
    geometry = robot.collision_model
    index = next(i for i, item in enumerate(geometry.geometryObjects) if item.name == "panda_link3_capsule_0")
    item = geometry.geometryObjects[index]
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, Q)
    placement = data.oMi[item.parentJoint] * item.placement
    axis, out = placement.rotation[:, 2], -placement.rotation[:, 0]
    start = placement.translation + 0.5 * item.geometry.halfLength * axis
    return start + (item.geometry.radius + SPHERE + distance) * out, index


def _row_of(
    limit: redik.Collisions, kinematics: redik.Kinematics, capsule: int
) -> tuple[np.ndarray, float] | None:
    near = limit.pairs.distances(kinematics, limit.influence)
    matrix, lower, names = limit.inequalities(kinematics)
    np.testing.assert_array_equal(matrix, near.gradient)
    assert names == [limit.pairs.names[i] for i in near.pair]
    rows = [r for r, i in enumerate(near.pair) if limit.pairs.model.collisionPairs[int(i)].first == capsule]
    return (matrix[rows[0]], float(lower[rows[0]])) if rows else None


@pytest.mark.parametrize("fraction", [-0.5, 0.0, 0.25, 0.5, 0.999])
def test_the_damper_bounds_the_approach_by_the_gap_to_the_margin(
    panda_capsules: redik.Robot, fraction: float
) -> None:
    """h = -xi (d - d_s) / (d_i - d_s) at distances placed in closed form along the influence zone."""
    margin, influence, xi = 0.02, 0.10, 0.03
    distance = margin + fraction * (influence - margin)
    center, capsule = _beside_link3(panda_capsules, distance)
    limit = redik.Collisions(
        panda_capsules, redik.Obstacle.sphere(center, SPHERE), margin, influence, xi, self_collisions=False,
        allow_start_in_collision=True,
    )  # fmt: skip
    row = _row_of(limit, panda_capsules.kinematics(Q), capsule)
    assert row is not None
    assert row[1] == pytest.approx(-xi * fraction, abs=1e-10)


def test_pairs_beyond_the_influence_get_no_row(panda_capsules: redik.Robot) -> None:
    center, capsule = _beside_link3(panda_capsules, 0.101)
    limit = redik.Collisions(panda_capsules, redik.Obstacle.sphere(center, SPHERE), self_collisions=False)
    assert _row_of(limit, panda_capsules.kinematics(Q), capsule) is None
    limit.pairs.obstacles[0].pose = [3.0, 0.0, 0.0]
    matrix, lower, _ = limit.inequalities(panda_capsules.kinematics(Q))
    assert matrix.shape == (0, panda_capsules.nv) and lower.shape == (0,)


def test_the_box_is_left_to_the_other_limits(panda: redik.Robot) -> None:
    limit = redik.Collisions(panda, redik.Obstacle.sphere([0.3, 0.0, 0.5], 0.1))
    lower, upper = np.full(panda.nv, -0.1), np.arange(panda.nv, dtype=float)
    limit.bound(panda.kinematics(Q), lower, upper, None)
    np.testing.assert_array_equal(lower, np.full(panda.nv, -0.1))
    np.testing.assert_array_equal(upper, np.arange(panda.nv, dtype=float))
    assert limit.xi == pytest.approx(0.04)  # (influence - margin) / 2


@pytest.mark.parametrize(("distance", "state"), [(-0.01, "overlap by 10.0 mm"), (0.015, "are 15.0 mm apart")])
def test_a_start_closer_than_the_margin_names_the_pair(
    panda_capsules: redik.Robot, distance: float, state: str
) -> None:
    center, _ = _beside_link3(panda_capsules, distance)
    sphere = redik.Obstacle.sphere(center, SPHERE, name="ball")
    limit = redik.Collisions(panda_capsules, sphere, self_collisions=False)
    with pytest.raises(redik.CollisionError) as info:
        limit.check_start(panda_capsules.kinematics(Q))
    assert info.value.pair == ("panda_link3", "ball")
    assert info.value.distance == pytest.approx(distance, abs=1e-9)
    assert "'panda_link3' and 'ball'" in str(info.value) and state in str(info.value)
    assert "allow_start_in_collision=True" in str(info.value)
    allowed = redik.Collisions(panda_capsules, sphere, self_collisions=False, allow_start_in_collision=True)
    allowed.check_start(panda_capsules.kinematics(Q))
    # Inside the margin the damper asks the pair to move apart.
    assert allowed.inequalities(panda_capsules.kinematics(Q)).lower.max() > 0.0
    sphere.pose = _beside_link3(panda_capsules, 0.03)[0]
    limit.check_start(panda_capsules.kinematics(Q))


def test_collisions_refuse_bad_settings(panda: redik.Robot) -> None:
    sphere = redik.Obstacle.sphere([0.3, 0.0, 0.5], 0.1)
    for keywords, needle in [
        ({"margin": -0.01}, "margin must be >= 0"),
        ({"influence": 0.0}, "influence must be > 0"),
        ({"margin": 0.1, "influence": 0.1}, "influence must be greater than margin"),
        ({"xi": 0.0}, "xi must be > 0"),
        ({"xi": 0.09}, "xi must be at most influence - margin = 0.08"),
        ({"allow_start_in_collision": "yes"}, "allow_start_in_collision must be True or False"),
    ]:
        with pytest.raises(redik.InvalidInput, match=needle):
            redik.Collisions(panda, sphere, **keywords)
    assert redik.Collisions(panda, sphere, xi=0.08).xi == 0.08


def _full_pass_step(
    limit: redik.Collisions, q: np.ndarray, dq: np.ndarray
) -> tuple[list[tuple[str, str]], np.ndarray, np.ndarray, float]:
    """The rows and the admitted fraction from coal's distance of every pair (the module's rules, uncut)."""
    robot, pairs = limit.robot, limit.pairs
    every = pairs.distances(robot.kinematics(q))
    distance = every.distance
    near = distance < limit.influence
    names = [pairs.names[i] for i in np.flatnonzero(near)]
    lower = (-limit.xi / (limit.influence - limit.margin)) * (distance[near] - limit.margin)
    # The motion bound, summed in the compiled kernel's order.
    reach = np.array([sum(b * abs(v) for b, v in zip(row, dq, strict=True)) for row in pairs.motion_bounds])
    gaps = distance - limit.margin
    moving = (distance >= limit.influence) & (reach > gaps)
    fraction = float(np.min(gaps[moving] / reach[moving])) if moving.any() else 1.0
    unsure = fraction * reach >= gaps
    floor = np.minimum(distance, limit.margin)[unsure]
    for _ in range(redik.limits.collision.HALVINGS + 1):
        if not unsure.any():
            return names, every.gradient[near], lower, fraction
        landed = pairs.signed_distances(robot.kinematics(pin.integrate(robot.model, q, fraction * dq)))
        if (landed[unsure] >= floor).all():
            return names, every.gradient[near], lower, fraction
        fraction *= 0.5
    return names, every.gradient[near], lower, 0.0


@pytest.mark.parametrize("robot_name", ["panda_capsules", "panda"])
def test_the_cull_decides_as_a_full_coal_pass(robot_name: str, request: pytest.FixtureRequest) -> None:
    """Rows and admitted fractions on random configurations and steps, against coal on every pair.

    coal measures only the pairs whose capsules could be within d_i, then those that the motion
    bound reaches; the rows, the fraction and every halving must be those of the full pass. (That the
    cull spares coal most pairs is tests/model/collision/test_bounds.py's.)
    """
    robot = request.getfixturevalue(robot_name)
    plate = pin.SE3(pin.utils.rotate("z", 0.4), np.array([0.45, 0.0, 0.15]))
    obstacles = [
        redik.Obstacle.sphere([0.35, 0.25, 0.45], 0.08),
        redik.Obstacle.box(plate, [0.3, 0.4, 0.05]),
        redik.Obstacle.capsule(pin.SE3(np.eye(3), np.array([0.0, -0.45, 0.5])), 0.05, 0.6),
    ]
    limit = redik.Collisions(robot, obstacles, allow_start_in_collision=True)
    rng = np.random.default_rng(17)
    shortened = rows = 0
    for _ in range(60):
        q = robot.random_configuration(rng)
        dq = rng.normal(size=robot.nv) * rng.choice([0.01, 0.1, 0.5])
        kinematics = robot.kinematics(q)
        matrix, lower, names = limit.inequalities(kinematics)
        fraction = limit.admit(kinematics, dq, lambda f, q=q, dq=dq: pin.integrate(robot.model, q, f * dq))
        expected = _full_pass_step(limit, q, dq)
        assert names == expected[0]
        np.testing.assert_allclose(matrix, expected[1], atol=1e-12)
        np.testing.assert_allclose(lower, expected[2], atol=1e-14)
        assert fraction == pytest.approx(expected[3], rel=1e-12, abs=0.0)
        shortened += fraction < 1.0
        rows += len(names)
    assert shortened > 10 and rows > 20
