"""Collision geometry: obstacles, self-collision pairs, signed distances and their gradients."""

from __future__ import annotations

import itertools
import xml.etree.ElementTree as ElementTree
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

import redik
from redik.model.collision import CollisionPairs, Obstacle
from redik.model.collision.pairs import link_name, srdf_path
from tests.conftest import workspace_obstacles

# GJK leaves distances good to ~1e-13 m (distances.TOLERANCE), which central differences
# amplify by 1/(2h): ~1e-8 with h = 1e-5, as is the truncation error h^2 |d'''| / 6.
# The analytic gradients are O(1) m/rad.
STEP = 1e-5
TOLERANCE = 1e-7
# Where one-sided differences disagree by this much, d has a kink inside
# [q - h, q + h] (two faces of polytopes turning parallel): no gradient to check.
# On smooth stretches they differ by h |d''| < 1e-3.
KINK = 1e-2


def _check_gradients(pairs: CollisionPairs, configurations: list[np.ndarray]) -> tuple[float, int, int, int]:
    """Worst |analytic - central difference|, entries checked, entries at a kink, overlapping pairs seen."""
    robot = pairs.robot

    def distance(q: np.ndarray) -> np.ndarray:
        return pairs.distances(robot.kinematics(q)).distance

    worst, checked, kinks, overlapping = 0.0, 0, 0, 0
    for q in configurations:
        near = pairs.distances(robot.kinematics(q))
        assert near.gradient.shape == (len(pairs), robot.nv)
        overlapping += int((near.distance < 0.0).sum())
        for v, direction in enumerate(np.eye(robot.nv)):
            forward = distance(pin.integrate(robot.model, q, STEP * direction))
            backward = distance(pin.integrate(robot.model, q, -STEP * direction))
            central = (forward - backward) / (2.0 * STEP)
            smooth = np.abs((forward - near.distance) - (near.distance - backward)) / STEP < KINK
            error = np.abs(central - near.gradient[:, v])[smooth]
            worst = max(worst, float(error.max(initial=0.0)))
            checked += int(smooth.sum())
            kinks += int((~smooth).sum())
    return worst, checked, kinks, overlapping


@pytest.mark.parametrize("robot_name", ["panda", "ur5"])
def test_distance_gradients_match_finite_differences_on_convex_hulls(
    robot_name: str, request: pytest.FixtureRequest
) -> None:
    """Convex hulls of the meshes (and the finger boxes) against each other and the three obstacles."""
    robot = request.getfixturevalue(robot_name)
    pairs = CollisionPairs(robot, workspace_obstacles())
    rng = np.random.default_rng(11)
    worst, checked, kinks, overlapping = _check_gradients(
        pairs, [robot.random_configuration(rng) for _ in range(6)]
    )
    print(
        f"{robot_name}: {checked} entries, worst error {worst:.1e}, {kinks} at kinks, {overlapping} overlaps"
    )
    assert worst < TOLERANCE
    assert kinks <= 0.01 * (checked + kinks)


def test_distance_gradients_match_finite_differences_on_capsules_everywhere(
    panda_capsules: redik.Robot,
) -> None:
    """Capsules and spheres are strictly convex: d is smooth at every configuration, overlaps included."""
    robot = panda_capsules
    pairs = CollisionPairs(robot, workspace_obstacles())
    rng = np.random.default_rng(5)
    worst, checked, kinks, overlapping = _check_gradients(
        pairs, [robot.random_configuration(rng) for _ in range(6)]
    )
    print(f"capsules: {checked} entries, worst error {worst:.1e}, {overlapping} overlaps")
    assert kinks == 0
    assert overlapping > 0
    assert worst < TOLERANCE


def _closest_on_segment(point: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    axis = end - start
    if not axis.any():  # a sphere: its "axis" is its centre
        return start
    t = np.clip((point - start) @ axis / (axis @ axis), 0.0, 1.0)
    return start + t * axis


def test_sphere_to_capsule_and_sphere_links_is_the_closed_form(panda_capsules: redik.Robot) -> None:
    """d = |c - s| - r_link - r where s is the nearest point of the link's axis (or its centre)."""
    robot = panda_capsules
    data = robot.model.createData()
    rng = np.random.default_rng(3)
    checked = overlaps = 0
    for _ in range(8):
        q = robot.random_configuration(rng)
        pin.forwardKinematics(robot.model, data, q)
        pairs = CollisionPairs(robot, Obstacle.sphere([0.0, 0.0, 0.0], 0.06), self_collisions=False)
        # Half the spheres sit 2 cm off a link's axis, so that the two overlap.
        link = pairs.model.geometryObjects[int(rng.integers(len(pairs)))]
        placement = data.oMi[link.parentJoint] * link.placement
        center = (
            placement.act(np.array([0.02, 0.0, 0.01])) if rng.random() < 0.5 else rng.uniform(-0.6, 0.6, 3)
        )
        pairs.obstacles[0].pose = center
        near = pairs.distances(robot.kinematics(q))
        for row, index in enumerate(near.pair):
            item = pairs.model.geometryObjects[int(pairs.model.collisionPairs[int(index)].first)]
            shape = item.geometry
            placement = data.oMi[item.parentJoint] * item.placement
            half = shape.halfLength if isinstance(shape, coal.Capsule) else 0.0
            nearest = _closest_on_segment(
                center, placement.act(np.array([0.0, 0.0, -half])), placement.act(np.array([0.0, 0.0, half]))
            )
            offset = center - nearest
            direction = offset / np.linalg.norm(offset)
            expected = np.linalg.norm(offset) - shape.radius - 0.06
            assert near.distance[row] == pytest.approx(expected, abs=1e-9)
            np.testing.assert_allclose(near.normal[row], direction, atol=1e-8)
            np.testing.assert_allclose(near.point1[row], nearest + shape.radius * direction, atol=1e-8)
            np.testing.assert_allclose(near.point2[row], center - 0.06 * direction, atol=1e-8)
            checked += 1
            overlaps += expected < 0.0
    assert checked > 100 and overlaps > 0


def test_moving_an_obstacle_moves_it_for_every_holder(panda: redik.Robot) -> None:
    sphere = Obstacle.sphere([0.5, 0.1, 0.6], 0.05)
    first, second = CollisionPairs(panda, sphere, self_collisions=False), CollisionPairs(panda, [sphere])
    kinematics = panda.kinematics(panda.random_configuration(2))
    before = first.distances(kinematics)
    closest = int(np.argmin(before.distance))
    # Away from the nearest point along the normal, a sphere's distance to a convex body grows by the shift.
    sphere.pose = sphere.pose.translation + 0.03 * before.normal[closest]
    assert first.distances(kinematics).distance[closest] == pytest.approx(
        before.distance[closest] + 0.03, abs=1e-9
    )
    moved = second.distances(kinematics)
    own = len(second) - len(first)
    assert moved.distance[own + closest] == pytest.approx(before.distance[closest] + 0.03, abs=1e-9)


def _cube_stl(path: Path) -> Path:
    """An ASCII STL of the cube [-1, 1]^3: 12 triangles."""
    corners = np.array(list(itertools.product([-1.0, 1.0], repeat=3)))
    lines = ["solid cube"]
    for axis, side in itertools.product(range(3), [-1.0, 1.0]):
        face = corners[corners[:, axis] == side]
        a, b, d, c = face  # the two corners that differ in both free coordinates are b and c
        for triangle in ((a, b, c), (a, c, d)):
            lines += ["facet normal 0 0 0", "outer loop"]
            lines += [f"vertex {x} {y} {z}" for x, y, z in triangle]
            lines += ["endloop", "endfacet"]
    lines.append("endsolid cube")
    path.write_text("\n".join(lines))
    return path


@pytest.mark.parametrize("convex", [False, True])
def test_a_mesh_obstacle_is_as_far_as_the_box_it_draws(
    panda: redik.Robot, tmp_path: Path, convex: bool
) -> None:
    """A cube mesh scaled to 0.1 x 0.2 x 0.3, against a box of the same size at the same pose."""
    pose = pin.SE3(pin.utils.rotate("y", 0.5), np.array([0.45, -0.2, 0.35]))
    mesh = Obstacle.mesh(_cube_stl(tmp_path / "cube.stl"), pose, scale=[0.05, 0.1, 0.15], convex=convex)
    assert mesh.name == "cube"
    box = Obstacle.box(pose, [0.1, 0.2, 0.3])
    of_mesh = CollisionPairs(panda, mesh, self_collisions=False)
    of_box = CollisionPairs(panda, box, self_collisions=False)
    rng = np.random.default_rng(4)
    for _ in range(5):
        kinematics = panda.kinematics(panda.random_configuration(rng))
        expected = of_box.distances(kinematics).distance
        outside = expected > 0.0  # inside, a triangle mesh only knows the depth to its nearest triangle
        np.testing.assert_allclose(
            of_mesh.distances(kinematics).distance[outside], expected[outside], atol=1e-8
        )


def test_within_reports_only_the_near_pairs(panda: redik.Robot) -> None:
    pairs = CollisionPairs(panda, workspace_obstacles())
    kinematics = panda.kinematics(panda.random_configuration(8))
    every = pairs.distances(kinematics)
    near = pairs.distances(kinematics, within=0.15)
    np.testing.assert_array_equal(near.pair, np.flatnonzero(every.distance < 0.15))
    np.testing.assert_allclose(near.gradient, every.gradient[near.pair], atol=1e-12)
    assert 0 < near.pair.size < len(pairs)
    assert pairs.distances(kinematics, within=-1.0).gradient.shape == (0, panda.nv)


def _disabled(srdf: Path) -> set[frozenset[str]]:
    root = ElementTree.parse(srdf).getroot()
    return {frozenset((item.get("link1"), item.get("link2"))) for item in root.iter("disable_collisions")}


@pytest.mark.parametrize("robot_name", ["panda", "ur5"])
def test_self_pairs_are_all_links_minus_adjacent_minus_the_srdf(
    robot_name: str, request: pytest.FixtureRequest
) -> None:
    robot = request.getfixturevalue(robot_name)
    srdf = srdf_path(robot)
    assert srdf is not None and srdf.parent.name == "srdf"
    joint = {link_name(robot, item): item.parentJoint for item in robot.collision_model.geometryObjects}
    parents = robot.model.parents
    expected = {
        frozenset((a, b))
        for a, b in itertools.combinations(joint, 2)
        if joint[a] != joint[b] and parents[joint[a]] != joint[b] and parents[joint[b]] != joint[a]
    } - _disabled(srdf)
    pairs = CollisionPairs(robot)
    assert {frozenset(names) for names in pairs.names} == expected


def test_the_panda_srdf_leaves_twenty_link_pairs(panda: redik.Robot) -> None:
    pairs = CollisionPairs(panda)
    links = set(pairs.names)
    assert len(links) == 20
    # Each finger is four boxes: 4 arm links x 2 fingers x 4 boxes, and 3 x 4 single objects.
    assert len(pairs) == 44
    assert ("panda_link1", "panda_hand") in links  # neither adjacent nor disabled
    assert ("panda_link5", "panda_leftfinger") in links
    assert ("panda_link3", "panda_link5") not in links  # disabled: "Never"
    assert ("panda_link6", "panda_link7") not in links  # adjacent
    assert ("panda_link7", "panda_hand") not in links  # on the same joint


def test_ur5_pairs_match_its_srdf(ur5: redik.Robot) -> None:
    links = set(CollisionPairs(ur5).names)
    assert len(links) == 16
    assert ("shoulder_link", "forearm_link") in links
    assert ("forearm_link", "wrist_2_link") not in links  # disabled in ur5.srdf
    assert ("upper_arm_link", "forearm_link") not in links  # adjacent


def test_a_users_link_pairs_replace_the_default(panda: redik.Robot) -> None:
    pairs = CollisionPairs(
        panda, self_collisions=[("panda_link1", "panda_hand"), ("panda_leftfinger", "panda_link2")]
    )
    assert sorted(set(pairs.names)) == [("panda_link1", "panda_hand"), ("panda_link2", "panda_leftfinger")]
    assert len(pairs) == 1 + 4


def test_obstacles_are_paired_with_every_moving_link(panda: redik.Robot) -> None:
    pairs = CollisionPairs(panda, workspace_obstacles(), self_collisions=False)
    moving = [item for item in panda.collision_model.geometryObjects if item.parentJoint != 0]
    assert len(pairs) == 3 * len(moving)
    assert ("panda_hand", "sphere") in pairs.names and ("panda_link0", "sphere") not in pairs.names
    named = CollisionPairs(panda, [Obstacle.sphere([1, 0, 0], 0.1), Obstacle.sphere([0, 1, 0], 0.1, "ball")])
    assert {names[1] for names in named.names[len(CollisionPairs(panda)) :]} == {"sphere", "ball"}
    twins = CollisionPairs(panda, [Obstacle.sphere([1, 0, 0], 0.1), Obstacle.sphere([0, 1, 0], 0.1)])
    assert {"sphere[0]", "sphere[1]"} <= {names[1] for names in twins.names}


# -- bad input ---------------------------------------------------------------


def _raises(call, *needles: str, kind: type[Exception] = redik.InvalidInput) -> str:
    with pytest.raises(kind) as info:
        call()
    assert isinstance(info.value, redik.RedikError)
    for needle in needles:
        assert needle in str(info.value), f"{needle!r} not in {str(info.value)!r}"
    return str(info.value)


def test_obstacles_with_bad_sizes_or_poses_are_refused(tmp_path: Path) -> None:
    here = pin.SE3.Identity()
    _raises(lambda: Obstacle.sphere([0, 0, 0], 0.0), "radius", "> 0")
    _raises(lambda: Obstacle.sphere([0, 0, 0], -0.1), "radius")
    _raises(lambda: Obstacle.sphere([0, 0, 0], float("nan")), "radius", "finite")
    _raises(lambda: Obstacle.sphere([0, np.nan, 0], 0.1), "sphere's pose", "finite")
    _raises(lambda: Obstacle.sphere([0, 0], 0.1), "sphere's pose", "(4, 4)", "point (3,)")
    # What numpy would convert by accident: a bool, a complex number, a numeric string.
    _raises(lambda: Obstacle.sphere([True, 0, 0], 0.1), "sphere's pose", "True", "not a real number")
    _raises(lambda: Obstacle.sphere([0, 1j, 0], 0.1), "sphere's pose", "1j", "not a real number")
    _raises(lambda: Obstacle.sphere(["0.5", 0, 0], 0.1), "sphere's pose", "'0.5'", "not a real number")
    _raises(lambda: Obstacle.box(np.eye(4, dtype=complex), 0.1), "box's pose", "complex128")
    _raises(lambda: Obstacle.box(here, [0.1, 0.0, 0.2]), "size", "positive")
    _raises(lambda: Obstacle.box(here, [0.1, np.nan, 0.2]), "size", "finite")
    _raises(lambda: Obstacle.box(here, [0.1, 0.2]), "size", "(3,)")
    _raises(lambda: Obstacle.box([0.0, 0.0, 0.0], [0.1, 0.1, 0.1]), "box's pose", "SE3")
    _raises(lambda: Obstacle.capsule(here, 0.05, 0.0), "length", "> 0")
    _raises(lambda: Obstacle.capsule(here, np.inf, 0.1), "radius", "finite")
    sheared = pin.SE3(np.diag([1.0, 2.0, 1.0]), np.zeros(3))
    _raises(lambda: Obstacle.box(sheared, [0.1, 0.1, 0.1]), "not rigid", "orthonormal")
    mirrored = np.diag([1.0, 1.0, -1.0, 1.0])
    _raises(lambda: Obstacle.capsule(mirrored, 0.1, 0.2), "not rigid", "determinant")
    projective = np.eye(4)
    projective[3, 0] = 0.1
    _raises(lambda: Obstacle.box(projective, [0.1, 0.1, 0.1]), "last row")
    _raises(lambda: Obstacle.mesh(tmp_path / "missing.stl"), "missing.stl", "does not exist")
    _raises(lambda: Obstacle.mesh(tmp_path), "not a file")
    (tmp_path / "empty.stl").write_text("this is not a mesh")
    _raises(lambda: Obstacle.mesh(tmp_path / "empty.stl"), "empty.stl")
    _raises(lambda: Obstacle.mesh(_cube_stl(tmp_path / "cube.stl"), scale=0.0), "scale", "positive")
    _raises(lambda: Obstacle("sphere", here), "coal CollisionGeometry")
    box = Obstacle.box(here, 0.1)
    with pytest.raises(redik.InvalidInput, match="box's pose"):
        box.pose = [0.0, 0.0, 1.0]
    np.testing.assert_array_equal(box.pose.translation, np.zeros(3))


def test_unknown_links_in_pairs_name_the_closest(panda: redik.Robot) -> None:
    _raises(
        lambda: CollisionPairs(panda, self_collisions=[("panda_link1", "panda_lnk5")]),
        "'panda_lnk5'",
        "is not a link",
        "panda_link5",
    )
    _raises(
        lambda: CollisionPairs(panda, self_collisions=[("panda_link8", "panda_link1")]),
        "'panda_link8'",
        "has no collision geometry",
    )
    _raises(lambda: CollisionPairs(panda, self_collisions=[("panda_link7", "panda_hand")]), "same joint")
    _raises(lambda: CollisionPairs(panda, self_collisions=[("panda_link1",)]), "self_collisions[0]", "pair")
    _raises(lambda: CollisionPairs(panda, self_collisions="panda_link1"), "True, False or a list")
    _raises(lambda: CollisionPairs(panda, ["sphere"]), "obstacles[0]", "Obstacle")


def test_a_robot_without_collision_geometry_is_refused(planar: redik.Robot) -> None:
    _raises(lambda: CollisionPairs(planar), "'planar_4r' has no collision geometry", "self_collisions=False")
    sphere = Obstacle.sphere([1.0, 0.0, 0.0], 0.1)
    _raises(
        lambda: CollisionPairs(planar, sphere, self_collisions=False),
        "no collision geometry on a moving link",
    )
    _raises(lambda: CollisionPairs(planar, self_collisions=False), "nothing to keep apart")
    stripped = redik.load("panda", tip="panda_hand_tcp").without_geometry()
    _raises(lambda: CollisionPairs(stripped, sphere), "no collision geometry")


def test_a_missing_srdf_is_named(panda: redik.Robot, tmp_path: Path) -> None:
    _raises(
        lambda: CollisionPairs(panda, srdf=tmp_path / "none.srdf"),
        "none.srdf",
        "no such SRDF",
        kind=redik.URDFError,
    )


def test_an_srdf_that_names_links_the_robot_lacks_is_refused(panda: redik.Robot, tmp_path: Path) -> None:
    """They were ignored without a word: the pair it meant to disable stayed."""
    srdf = tmp_path / "typo.srdf"
    srdf.write_text(
        '<robot name="panda"><disable_collisions link1="panda_link1" link2="panda_link3" reason="Never"/>'
        '<disable_collisions link1="panda_link3" link2="panda_lnk5" reason="Never"/></robot>'
    )
    message = _raises(lambda: CollisionPairs(panda, srdf=srdf), "typo.srdf", kind=redik.URDFError)
    for needle in (
        "<disable_collisions> number 2",
        "link2='panda_lnk5'",
        "'panda' has no such link",
        "panda_link5",
    ):
        assert needle in message, message
    srdf.write_text('<!DOCTYPE robot><robot name="panda"/>')
    _raises(lambda: CollisionPairs(panda, srdf=srdf), "DOCTYPE", kind=redik.URDFError)


def test_a_shipped_srdf_shared_with_larger_robots_is_read_as_it_applies() -> None:
    """example-robot-data's talos_arm reads talos.srdf, which names 36 links of the rest of Talos."""
    arm = redik.load("talos_arm")
    srdf = srdf_path(arm)
    assert srdf is not None and srdf.name == "talos.srdf"
    assert len(CollisionPairs(arm)) > 0


def test_collision_pairs_refuse_to_pickle_with_a_clear_error(panda: redik.Robot) -> None:
    import pickle

    _raises(lambda: pickle.dumps(CollisionPairs(panda)), "cannot be pickled", "workers=1")


def test_the_timing_scene_is_collision_free_with_pairs_near(capsys: pytest.CaptureFixture[str]) -> None:
    """``python -m redik.benchmarks.collision`` runs and prints its figures (never asserted on)."""
    from redik.benchmarks import collision

    for geometry in collision.GEOMETRIES:
        scene = collision.panda_scene(geometry)
        pairs = scene.collisions.pairs
        near = pairs.distances(scene.robot.kinematics(scene.q), collision.INFLUENCE)
        assert near.pair.size > 0 and near.distance.min() > collision.MARGIN
    collision.main(["--rounds", "1", "--no-peers"])
    out = capsys.readouterr().out
    assert f"{len(pairs)} pairs, {near.pair.size} within" in out and "coal" in out
