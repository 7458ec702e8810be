"""The viewer's scene, read back from its static page: poses, animation, markers, bad input.

No browser here (see tests/viewer/test_browser.py): these tests decode the meshcat
commands that the page replays and compare them with Pinocchio.
"""

from __future__ import annotations

import base64
import json
import subprocess
import sys
from collections.abc import Iterator
from typing import Any

import numpy as np
import pinocchio as pin
import pytest
import umsgpack

import redik
from redik.viewer import shapes
from tests.conftest import PAPER_FORCE, PAPER_Q0, PAPER_TARGET

Q1 = np.array([0.3, 0.6, -0.8, 1.2])
Q2 = np.array([2.0, -1.0, 0.5, 0.9])


@pytest.fixture
def viewer(planar: redik.Robot) -> Iterator[redik.Viewer]:
    with redik.Viewer(planar) as view:
        yield view


def commands(page: str) -> list[dict[str, Any]]:
    """The meshcat commands a static page replays, decoded, in order."""
    listing = page.rsplit("})(", 1)[1].split(");", 1)[0]
    return [umsgpack.unpackb(base64.b64decode(text)) for text in json.loads(listing)]


def scene(view: redik.Viewer) -> dict[str, dict[str, Any]]:
    """The last command of each kind at each path: {path: {"set_object": ..., "set_transform": ...}}."""
    nodes: dict[str, dict[str, Any]] = {}
    for command in commands(view.static_html()):
        entry = nodes.setdefault(command["path"], {})
        if command["type"] == "set_property":
            entry.setdefault("properties", {})[command["property"]] = command["value"]
        else:
            entry[command["type"]] = command
    return nodes


def matrix(command: dict[str, Any]) -> np.ndarray:
    """The 4x4 matrix of a set_transform command (meshcat sends it column-major)."""
    return np.array(command["matrix"], dtype=float).reshape(4, 4).T


def intrinsic(command: dict[str, Any]) -> np.ndarray:
    """The 4x4 intrinsic matrix of a set_object command (a shape's own scaling)."""
    return np.array(command["object"]["object"]["matrix"], dtype=float).reshape(4, 4)


def geometry_placements(robot: redik.Robot, q: np.ndarray) -> dict[str, np.ndarray]:
    model, visual = robot.model, robot.visual_model
    data, geometry_data = model.createData(), visual.createData()
    pin.forwardKinematics(model, data, q)
    pin.updateGeometryPlacements(model, data, visual, geometry_data)
    return {g.name: geometry_data.oMg[i].homogeneous for i, g in enumerate(visual.geometryObjects)}


# -- the robot ---------------------------------------------------------------------


def test_import_redik_does_not_load_the_viewer() -> None:
    code = "import sys, redik; print('meshcat' in sys.modules, 'redik.viewer.viewer' in sys.modules)"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.split() == ["False", "False"]


def test_robot_is_hidden_until_shown_then_placed_as_pinocchio_places_it(
    viewer: redik.Viewer, planar: redik.Robot
) -> None:
    assert viewer.url.startswith("http://127.0.0.1:")
    assert scene(viewer)["/meshcat/robot"]["properties"]["visible"] is False
    viewer.show(Q1)
    nodes = scene(viewer)
    assert nodes["/meshcat/robot"]["properties"]["visible"] is True
    expected = geometry_placements(planar, Q1)
    assert len(expected) == 10  # five links with a box or a cylinder, the base and the tip ball
    for name, placement in expected.items():
        node = nodes[f"/meshcat/robot/visuals/{name}"]
        assert node["set_object"]["object"]["geometries"], name
        np.testing.assert_allclose(matrix(node["set_transform"]), placement, atol=1e-6)


def test_a_viewer_can_draw_into_a_running_meshcat_server(viewer: redik.Viewer, planar: redik.Robot) -> None:
    second = redik.Viewer(planar, zmq_url=viewer.zmq_url)
    assert second.url == viewer.url
    second.show(Q2)
    second.close()  # it did not start the server, so the server keeps running
    ee = matrix(scene(viewer)["/meshcat/robot/visuals/ee_0"]["set_transform"])
    np.testing.assert_allclose(ee[:3, 3], planar.frame_placement(Q2, "ee").translation, atol=1e-6)


@pytest.mark.slow
def test_a_viewer_gives_up_on_a_meshcat_server_that_does_not_answer() -> None:
    # In a subprocess, so that a regression (meshcat waits forever) fails instead of hanging the suite.
    code = (
        "import socket, redik\n"
        "probe = socket.socket(); probe.bind(('127.0.0.1', 0))\n"
        "port = probe.getsockname()[1]; probe.close()\n"
        "try:\n"
        "    redik.Viewer(redik.load('planar_4r'), zmq_url=f'tcp://127.0.0.1:{port}')\n"
        "except redik.ViewerError as error:\n"
        "    print('ViewerError:', error)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("ViewerError: no meshcat server answered at tcp://127.0.0.1:")
    assert "within 5 s" in done.stdout


def test_static_page_is_self_contained_and_replays_in_order(viewer: redik.Viewer) -> None:
    viewer.show(Q1)
    page = viewer.static_html(title="a <title>", caption="first line\nsecond & last")
    assert (
        'fetch("data:' not in page and "<script src" not in page and "http" not in page.split("<script>")[0]
    )
    assert "<title>a &lt;title&gt;</title>" in page and "second &amp; last" in page
    assert "MeshCat.Viewer" in page and len(page) > 500_000  # the viewer script itself is inlined
    kinds = [c["type"] for c in commands(page)]
    assert kinds.count("set_object") >= 10 and "set_transform" in kinds


def test_notebook_display_is_an_iframe_of_the_static_page(viewer: redik.Viewer) -> None:
    viewer.show(Q1)
    frame = viewer._repr_html_()
    assert frame.startswith("<iframe srcdoc=") and "&lt;title&gt;redik&lt;/title&gt;" in frame


def test_robot_without_visual_geometry_is_drawn_as_a_skeleton(planar: redik.Robot) -> None:
    bare = redik.Robot(planar.model, name="bare")
    with redik.Viewer(bare) as view:
        view.show(Q1)
        nodes = scene(view)
    drawn = {path.rsplit("/", 1)[1] for path in nodes if path.startswith("/meshcat/robot/visuals/")}
    assert {f"joint_joint{i}" for i in range(1, 5)} <= drawn
    assert {"link_joint2", "link_joint3", "link_joint4", "link_ee_joint"} <= drawn


def test_urdf_without_visuals_is_drawn_as_a_skeleton(tmp_path) -> None:
    urdf = tmp_path / "bare.urdf"
    urdf.write_text(
        "<robot name='bare'><link name='base'/><link name='arm'/><link name='tool'/>"
        "<joint name='shoulder' type='revolute'><parent link='base'/><child link='arm'/>"
        "<axis xyz='0 0 1'/><limit lower='-3' upper='3' effort='1' velocity='1'/></joint>"
        "<joint name='wrist' type='fixed'><parent link='arm'/><child link='tool'/>"
        "<origin xyz='0.5 0 0'/></joint></robot>"
    )
    robot = redik.load(urdf)
    with redik.Viewer(robot) as view:
        view.show([0.4])
        drawn = {path.rsplit("/", 1)[1] for path in scene(view) if path.startswith("/meshcat/robot/visuals/")}
    assert drawn == {"joint_shoulder", "link_wrist"}


def test_panda_meshes_load_from_example_robot_data(panda: redik.Robot) -> None:
    with redik.Viewer(panda) as view:
        view.show(panda.random_configuration(0))
        nodes = scene(view)
    meshes = [
        node["set_object"]["object"]["object"]
        for path, node in nodes.items()
        if path.startswith("/meshcat/robot/visuals/") and "set_object" in node
    ]
    assert len(meshes) == len(panda.visual_model.geometryObjects) == 11
    assert all(mesh["type"] == "_meshfile_object" and mesh["format"] == "dae" for mesh in meshes)
    assert all("<COLLADA" in mesh["data"] for mesh in meshes)


# -- ghosts and animation ------------------------------------------------------------


def test_ghosts_are_tinted_see_through_copies_with_labels(viewer: redik.Viewer, planar: redik.Robot) -> None:
    viewer.ghosts([Q1, Q2], opacity=0.4, colors=["red", (0.0, 0.0, 1.0)], labels=["one", "two"])
    nodes = scene(viewer)
    for index, (q, color) in enumerate([(Q1, 0xFF0000), (Q2, 0x0000FF)]):
        for name, placement in geometry_placements(planar, q).items():
            node = nodes[f"/meshcat/ghosts/{index}/visuals/{name}"]
            paint = node["set_object"]["object"]["materials"][0]
            assert paint["color"] == color and paint["transparent"] and paint["opacity"] == pytest.approx(0.4)
            np.testing.assert_allclose(matrix(node["set_transform"]), placement, atol=1e-6)
        text = nodes[f"/meshcat/labels/{index}/text"]["set_object"]["object"]
        assert text["object"]["type"] == "Sprite" and text["textures"][0]["text"] == ["one", "two"][index]
    viewer.ghosts([Q2])  # replaces them
    nodes = scene(viewer)
    assert not any(
        path.startswith("/meshcat/ghosts/1") or path.startswith("/meshcat/labels") for path in nodes
    )


def test_a_label_marks_where_its_ghost_differs_from_the_robot_shown(
    viewer: redik.Viewer, planar: redik.Robot
) -> None:
    # Q1 and Q3 share their first two joints: only the last two joints tell the ghost apart.
    q3 = np.array([0.3, 0.6, 0.9, -1.0])
    viewer.show(q3)
    viewer.ghosts([Q1], labels=["one"])
    ball = matrix(scene(viewer)["/meshcat/labels/0/ball"]["set_transform"])[:3, 3]
    data = planar.model.createData()
    joints = {}
    for name, q in (("ghost", Q1), ("robot", q3)):
        pin.forwardKinematics(planar.model, data, q)
        joints[name] = np.array([data.oMi[j].translation for j in range(1, planar.model.njoints)])
    farthest = int(np.argmax(np.linalg.norm(joints["ghost"] - joints["robot"], axis=1)))
    assert farthest == 3
    np.testing.assert_allclose(ball, joints["ghost"][farthest], atol=1e-9)


def test_play_animates_every_geometry_through_every_configuration(
    viewer: redik.Viewer, planar: redik.Robot
) -> None:
    hand = redik.PositionTask(planar, "ee", PAPER_TARGET, axes="xy")
    torque = redik.StaticTorqueTask(planar, "ee", PAPER_FORCE)
    result = redik.solve(hand, torque, PAPER_Q0, method="best", kp=0.5, ks=0.25)
    viewer.force("ee", PAPER_FORCE)
    viewer.play(result, fps=24.0, repeat=2)
    command = next(c for c in commands(viewer.static_html()) if c["type"] == "set_animation")
    assert command["options"] == {"play": True, "repetitions": 2}
    clips = {entry["path"]: entry["clip"] for entry in command["animations"]}
    configurations = result.history.q
    assert len(configurations) == result.iterations + 1
    tip = clips["/meshcat/robot/visuals/ee_0"]
    assert tip["fps"] == 24.0
    positions = next(t for t in tip["tracks"] if t["name"] == ".position")["keys"]
    assert [key["time"] for key in positions] == list(range(len(configurations)))
    for key, q in zip(positions, configurations, strict=True):
        np.testing.assert_allclose(key["value"], planar.frame_placement(q, "ee").translation, atol=1e-6)
    # the load's arrow rides on the tip
    arrow = next(t for t in clips["/meshcat/forces/ee"]["tracks"] if t["name"] == ".position")["keys"]
    np.testing.assert_allclose(
        arrow[-1]["value"], planar.frame_placement(result.q, "ee").translation, atol=1e-6
    )
    # the pose kept after the animation is its last frame
    np.testing.assert_allclose(
        matrix(scene(viewer)["/meshcat/robot/visuals/ee_0"]["set_transform"])[:3, 3],
        planar.frame_placement(result.q, "ee").translation,
        atol=1e-9,
    )


def test_play_accepts_a_result_its_history_or_an_array(viewer: redik.Viewer) -> None:
    for motion in ([Q1, Q2], np.array([Q1, Q2])):
        viewer.play(motion, fps=1.0)
        command = next(c for c in commands(viewer.static_html()) if c["type"] == "set_animation")
        assert len(command["animations"][0]["clip"]["tracks"][0]["keys"]) == 2


def test_show_stops_an_animation(viewer: redik.Viewer) -> None:
    viewer.play([Q1, Q2])
    viewer.show(Q1)
    command = next(c for c in commands(viewer.static_html()) if c["type"] == "set_animation")
    assert command["animations"] == [] and command["options"]["play"] is False


# -- markers ---------------------------------------------------------------------------


def test_force_arrow_starts_at_the_frame_points_along_the_force_and_follows_it(
    viewer: redik.Viewer, planar: redik.Robot
) -> None:
    viewer.show(Q1)
    force = np.array([3.0, -4.0, 0.0])
    viewer.force("ee", force, scale=0.1)
    nodes = scene(viewer)
    pose = matrix(nodes["/meshcat/forces/ee"]["set_transform"])
    np.testing.assert_allclose(pose[:3, 3], planar.frame_placement(Q1, "ee").translation, atol=1e-9)
    np.testing.assert_allclose(pose[:3, :3] @ shapes.Y_AXIS, force / 5.0, atol=1e-9)
    head = nodes["/meshcat/forces/ee/head"]
    tip = matrix(head["set_transform"])[1, 3] + 0.5 * head["set_object"]["object"]["geometries"][0]["height"]
    assert tip == pytest.approx(0.1 * 5.0)  # scale metres per newton
    viewer.show(Q2)
    np.testing.assert_allclose(
        matrix(scene(viewer)["/meshcat/forces/ee"]["set_transform"])[:3, 3],
        planar.frame_placement(Q2, "ee").translation,
        atol=1e-9,
    )
    viewer.force("ee", np.zeros(3))
    assert not any(path.startswith("/meshcat/forces/ee/") for path in scene(viewer))


def test_target_point_and_pose(viewer: redik.Viewer) -> None:
    viewer.target([1.2, 0.9, 0.0])
    placement = pin.SE3(pin.utils.rotate("z", 0.7), np.array([0.1, 0.2, 0.3]))
    viewer.target(placement, name="pose")
    nodes = scene(viewer)
    np.testing.assert_allclose(
        matrix(nodes["/meshcat/targets/target"]["set_transform"])[:3, 3], [1.2, 0.9, 0]
    )
    np.testing.assert_allclose(matrix(nodes["/meshcat/targets/pose"]["set_transform"]), placement.homogeneous)
    assert {f"/meshcat/targets/pose/axis_{i}" for i in range(3)} <= set(nodes)


def ellipsoid_matrix(node: dict[str, Any]) -> np.ndarray:
    """M with the drawn ellipsoid = {x : x^T M^-1 x <= 1}, from its pose and its radii."""
    rotation = matrix(node["set_transform"])[:3, :3]
    radii = np.diag(intrinsic(node["set_object"]))[:3]
    return rotation @ np.diag(radii**2) @ rotation.T


def test_ellipsoid_has_the_principal_axes_and_lengths_of_both_ellipsoids(
    viewer: redik.Viewer, panda: redik.Robot
) -> None:
    # The Panda's wrist: J_S has rank 3, and with the hand position held the wrist keeps its
    # distance to the hand, so the secondary ellipsoid is flat (rank 2).
    with redik.Viewer(panda) as view:
        q = panda.random_configuration(1)
        hand = redik.PositionTask(
            panda, "panda_hand_tcp", panda.frame_placement(q, "panda_hand_tcp").translation
        )
        wrist = redik.PositionTask(panda, "panda_link5", panda.frame_placement(q, "panda_link5").translation)
        ellipsoid = redik.secondary_ellipsoid(hand, wrist, q)
        assert ellipsoid.full_lengths.size == 3 and ellipsoid.lengths.size == 2
        view.show(q)
        view.ellipsoid(ellipsoid, at="panda_link5", scale=0.5)
        nodes = scene(view)
    center = matrix(nodes["/meshcat/ellipsoids/panda_link5"]["set_transform"])[:3, 3]
    np.testing.assert_allclose(center, panda.frame_placement(q, "panda_link5").translation, atol=1e-9)
    full = ellipsoid_matrix(nodes["/meshcat/ellipsoids/panda_link5/full"])
    axes, lengths = ellipsoid.full_axes, 0.5 * ellipsoid.full_lengths
    np.testing.assert_allclose(full, axes @ np.diag(lengths**2) @ axes.T, atol=1e-9)
    secondary = ellipsoid_matrix(nodes["/meshcat/ellipsoids/panda_link5/secondary"])
    axes, lengths = ellipsoid.axes, 0.5 * ellipsoid.lengths
    # within its span, the drawn ellipsoid is the secondary one; across it, a sliver
    np.testing.assert_allclose(axes.T @ secondary @ axes, np.diag(lengths**2), atol=1e-9)
    normal = np.cross(*axes.T)
    assert normal @ secondary @ normal < (0.02 * 0.5 * ellipsoid.full_lengths.max()) ** 2
    for index in range(2):
        rod = nodes[f"/meshcat/ellipsoids/panda_link5/axis_{index}"]
        direction = matrix(rod["set_transform"])[:3, :3] @ shapes.Y_AXIS
        assert abs(direction @ axes[:, index]) == pytest.approx(1.0)
        assert rod["set_object"]["object"]["geometries"][0]["height"] == pytest.approx(2.0 * lengths[index])


def test_planar_ellipsoid_is_embedded_along_the_named_axes(viewer: redik.Viewer, planar: redik.Robot) -> None:
    hand = redik.PositionTask(planar, "ee", PAPER_TARGET, axes="xy")
    elbow = redik.PositionTask(planar, "link3", [0.0, 0.0], axes="xy")
    ellipsoid = redik.secondary_ellipsoid(hand, elbow, Q1)
    viewer.show(Q1)
    viewer.ellipsoid(ellipsoid, at="link3", axes="xy")
    full = ellipsoid_matrix(scene(viewer)["/meshcat/ellipsoids/link3/full"])
    np.testing.assert_allclose(
        full[:2, :2],
        ellipsoid.full_axes @ np.diag(ellipsoid.full_lengths**2) @ ellipsoid.full_axes.T,
        atol=1e-9,
    )
    assert full[2, 2] < (0.02 * ellipsoid.full_lengths.max()) ** 2


# -- bad input -----------------------------------------------------------------------


def _rejects(view: redik.Viewer, kind: type[Exception], call, *needles: str) -> None:
    before = commands(view.static_html())
    with pytest.raises(kind) as info:
        call()
    assert isinstance(info.value, redik.RedikError)
    for needle in needles:
        assert needle in str(info.value), f"{needle!r} not in {info.value}"
    assert commands(view.static_html()) == before, "a rejected call changed the view"


def test_bad_input_gets_redik_errors_and_leaves_the_view_unchanged(
    viewer: redik.Viewer, planar: redik.Robot
) -> None:
    torque = redik.StaticTorqueTask(planar, "ee", PAPER_FORCE)
    hand = redik.PositionTask(planar, "ee", PAPER_TARGET, axes="xy")
    torque_space = redik.secondary_ellipsoid(hand, torque, PAPER_Q0)
    elbow = redik.PositionTask(planar, "link3", [0.0, 0.0], axes="xy")
    planar_ellipsoid = redik.secondary_ellipsoid(hand, elbow, Q1)
    nan = np.array([0.1, np.nan, 0.0, 0.0])
    sheared = pin.SE3(np.array([[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), np.zeros(3))
    mirrored = pin.SE3(np.diag([1.0, 1.0, -1.0]), np.zeros(3))  # orthonormal, but a reflection
    viewer.show(Q1)
    cases = [
        (redik.InvalidInput, lambda: viewer.show([0.1, 0.2]), "shape (4,)"),
        (redik.InvalidInput, lambda: viewer.show(nan), "q[1]"),
        (redik.InvalidInput, lambda: viewer.ghosts([]), "no configuration"),
        (redik.InvalidInput, lambda: viewer.ghosts([Q1, nan]), "qs[1]"),
        (redik.InvalidInput, lambda: viewer.ghosts([Q1], opacity=1.5), "opacity"),
        (redik.InvalidInput, lambda: viewer.ghosts([Q1], colors=["not a colour"]), "colors[0]"),
        (redik.InvalidInput, lambda: viewer.ghosts([Q1], labels=["a", "b"]), "one label per"),
        (redik.InvalidInput, lambda: viewer.play(Q1), "sequence of configurations"),
        (redik.InvalidInput, lambda: viewer.play([Q1, Q2], fps=0.0), "fps"),
        (redik.InvalidInput, lambda: viewer.play([Q1], repeat=0), "repeat"),
        (redik.InvalidInput, lambda: viewer.play("q"), "motion[0]"),
        (redik.InvalidInput, lambda: viewer.target([1.0, 2.0]), "shape (3,)"),
        (redik.InvalidInput, lambda: viewer.target([1.0, np.inf, 0.0]), "target"),
        (redik.InvalidInput, lambda: viewer.target(sheared), "rigid placement"),
        (redik.InvalidInput, lambda: viewer.target(mirrored), "determinant +1"),
        (redik.FrameNotFound, lambda: viewer.force("hand", [0, 1, 0]), "hand", "link4"),
        (redik.InvalidInput, lambda: viewer.force("ee", [0, 1]), "shape (3,)"),
        (redik.InvalidInput, lambda: viewer.force("ee", [0, 1, 0], scale=-1.0), "scale"),
        (
            redik.InvalidInput,
            lambda: viewer.ellipsoid(torque_space, at="ee"),
            "4-dimensional",
            "PositionTask",
        ),
        (
            redik.InvalidInput,
            lambda: viewer.ellipsoid(planar_ellipsoid, at="ee"),
            "axes='xyz' names 3",
            "'xy'",
        ),
        (redik.InvalidInput, lambda: viewer.ellipsoid("round", at="ee"), "redik.Ellipsoid"),
        (redik.InvalidInput, lambda: viewer.ellipsoid(torque_space, at="ee", axes="xw"), "axes"),
        (redik.FrameNotFound, lambda: viewer.ellipsoid(planar_ellipsoid, at="elbow", axes="xy"), "elbow"),
        (
            redik.InvalidInput,
            lambda: viewer.ellipsoid(planar_ellipsoid, at="link3", axes="xy", scale=0.0),
            "scale",
        ),
        (redik.InvalidInput, lambda: viewer.camera([0, 0, 0], [0, 0, 0]), "differ"),
        (redik.InvalidInput, lambda: viewer.fit([[0.0, 0.0]]), "(N, 3)"),
        (redik.InvalidInput, lambda: viewer.fit([[0.0, 0.0, 0.0]], direction=[0, 0, 1]), "vertical"),
    ]
    for kind, call, *needles in cases:
        _rejects(viewer, kind, call, *needles)
    with pytest.raises(redik.InvalidInput, match=r"redik\.Robot"):
        redik.Viewer("planar_4r")  # type: ignore[arg-type]


def test_ellipsoid_at_a_frame_needs_a_shown_configuration(viewer: redik.Viewer, planar: redik.Robot) -> None:
    hand = redik.PositionTask(planar, "ee", PAPER_TARGET, axes="xy")
    elbow = redik.PositionTask(planar, "link3", [0.0, 0.0], axes="xy")
    ellipsoid = redik.secondary_ellipsoid(hand, elbow, Q1)
    _rejects(
        viewer, redik.InvalidInput, lambda: viewer.ellipsoid(ellipsoid, at="link3", axes="xy"), "show(q)"
    )
    viewer.ellipsoid(ellipsoid, at=[0.5, 0.5, 0.0], axes="xy")  # a point needs none


# -- obstacles and clearance -------------------------------------------------------------

PANDA_Q = np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.6])


def _geometry(node: dict[str, Any]) -> dict[str, Any]:
    return node["set_object"]["object"]["geometries"][0]


def test_obstacles_are_drawn_at_their_poses_and_move_with_them(
    viewer: redik.Viewer, panda: redik.Robot, tmp_path
) -> None:
    tilted = pin.SE3(pin.utils.rotate("x", 0.7), np.array([0.3, -0.3, 0.4]))
    (tmp_path / "tetra.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"
    )
    bodies = [
        redik.Obstacle.sphere([0.4, 0.2, 0.5], 0.08),
        redik.Obstacle.sphere([0.0, 0.2, 0.5], 0.03),
        redik.Obstacle.box(tilted, [0.3, 0.4, 0.05]),
        redik.Obstacle.capsule(tilted, 0.05, 0.4),
        redik.Obstacle.mesh(tmp_path / "tetra.obj", tilted, scale=0.1),
        redik.Obstacle.mesh(tmp_path / "tetra.obj", tilted, scale=0.1, convex=True, name="hull"),
    ]
    viewer.obstacles(bodies)
    nodes = scene(viewer)
    for label, body in zip(
        ["sphere[0]", "sphere[1]", "box", "capsule", "tetra", "hull"], bodies, strict=True
    ):
        np.testing.assert_allclose(
            matrix(nodes[f"/meshcat/obstacles/{label}"]["set_transform"]), body.pose.homogeneous
        )
    assert _geometry(nodes["/meshcat/obstacles/sphere[0]/sphere"])["radius"] == 0.08
    box = _geometry(nodes["/meshcat/obstacles/box/box"])
    assert [box["width"], box["height"], box["depth"]] == pytest.approx([0.3, 0.4, 0.05])
    body = nodes["/meshcat/obstacles/capsule/body"]
    assert _geometry(body)["height"] == pytest.approx(0.4) and _geometry(body)["radiusTop"] == 0.05
    # meshcat's cylinder stands on y: turned onto the capsule's z, its ends at +-0.2
    np.testing.assert_allclose(matrix(body["set_transform"]) @ [0, 0.2, 0, 1], [0, 0, 0.2, 1], atol=1e-12)
    np.testing.assert_allclose(
        matrix(nodes["/meshcat/obstacles/capsule/end_1"]["set_transform"])[:3, 3], [0, 0, 0.2]
    )
    assert "/meshcat/obstacles/tetra/mesh" in nodes and "/meshcat/obstacles/hull/hull" in nodes
    bodies[0].pose = [0.1, 0.1, 0.1]
    viewer.show(Q1)  # a moved obstacle is redrawn where it is now
    np.testing.assert_allclose(
        matrix(scene(viewer)["/meshcat/obstacles/sphere[0]"]["set_transform"])[:3, 3], [0.1] * 3
    )
    viewer.obstacles(bodies[2])
    assert not any(path.startswith("/meshcat/obstacles/sphere") for path in scene(viewer))
    limit = redik.Collisions(panda, bodies[:1], self_collisions=False)
    with redik.Viewer(panda) as view:
        view.obstacles(limit)
        assert "/meshcat/obstacles/sphere/sphere" in scene(view)


def test_bad_obstacles_are_refused_and_leave_the_view_unchanged(viewer: redik.Viewer) -> None:
    import coal

    viewer.obstacles(redik.Obstacle.sphere([0.0, 0.0, 0.0], 0.1))
    plane = redik.Obstacle(coal.Halfspace(np.array([0.0, 0.0, 1.0]), 0.0), pin.SE3.Identity(), name="floor")
    _rejects(
        viewer, redik.InvalidInput, lambda: viewer.obstacles([plane]), "cannot draw 'floor'", "Halfspace"
    )
    _rejects(viewer, redik.InvalidInput, lambda: viewer.obstacles("ball"), "redik.Obstacle")
    _rejects(viewer, redik.InvalidInput, lambda: viewer.obstacles([plane.geometry]), "obstacles[0]")


def _segment_ends(node: dict[str, Any]) -> np.ndarray:
    """Where a clearance rod (a unit cylinder along y, scaled) puts its two ends."""
    transform = matrix(node["set_transform"])
    return np.array([transform @ [0.0, -0.5, 0.0, 1.0], transform @ [0.0, 0.5, 0.0, 1.0]])[:, :3]


def test_clearance_segments_join_the_witness_points_in_the_colour_of_their_distance(
    panda_capsules: redik.Robot,
) -> None:
    from redik.viewer.clearance import BANDS, band

    robot = panda_capsules
    elbow = robot.frame_placement(PANDA_Q, "panda_link4").translation
    ball = redik.Obstacle.sphere(elbow + np.array([0.0, 0.0, 0.16]), 0.05)
    limit = redik.Collisions(robot, ball, influence=0.15)
    near = limit.pairs.distances(robot.kinematics(PANDA_Q), limit.influence)
    assert near.pair.size >= 2
    with redik.Viewer(robot) as view:
        view.clearance(limit, PANDA_Q)
        nodes = scene(view)
        for row, index in enumerate(near.pair):
            path = f"/meshcat/clearance/{index}"
            assert nodes[path]["properties"]["visible"] is True
            ends = _segment_ends(nodes[f"{path}/rod"])
            np.testing.assert_allclose(ends, [near.point1[row], near.point2[row]], atol=1e-9)
            np.testing.assert_allclose(matrix(nodes[f"{path}/end"]["set_transform"])[:3, 3], near.point2[row])
            shown = [k for k in range(BANDS) if nodes[f"{path}/rod/band_{k}"]["properties"]["visible"]]
            assert shown == [band(near.distance[row], limit.margin, limit.influence)]
        assert band(limit.margin, limit.margin, limit.influence) == 0
        assert band(limit.influence, limit.margin, limit.influence) == BANDS - 1
        # Moved away, the pairs leave the influence distance and their segments hide.
        limit.pairs.obstacles[0].pose = [3.0, 0.0, 0.0]
        view.show(PANDA_Q)
        nodes = scene(view)
        assert all(
            nodes[f"/meshcat/clearance/{index}"]["properties"]["visible"] is False for index in near.pair
        )


def test_clearance_segments_follow_the_animation(panda_capsules: redik.Robot) -> None:
    robot = panda_capsules
    elbow = robot.frame_placement(PANDA_Q, "panda_link4").translation
    ball = redik.Obstacle.sphere(elbow + np.array([0.0, 0.0, 0.16]), 0.05)
    limit = redik.Collisions(robot, ball, influence=0.15)
    later = PANDA_Q + np.array([0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0])
    measured = [limit.pairs.distances(robot.kinematics(q), limit.influence) for q in (PANDA_Q, later)]
    with redik.Viewer(robot) as view:
        view.show(PANDA_Q)
        view.play([PANDA_Q, later], fps=1.0)
        view.clearance(limit)  # after play: the segments join the animation
        command = next(c for c in commands(view.static_html()) if c["type"] == "set_animation")
    clips = {entry["path"]: entry["clip"] for entry in command["animations"]}
    for frame, near in enumerate(measured):
        for row, index in enumerate(near.pair):
            tracks = {t["name"]: t["keys"] for t in clips[f"/meshcat/clearance/{index}/end"]["tracks"]}
            key = next(k for k in tracks[".position"] if k["time"] == frame)
            np.testing.assert_allclose(key["value"], near.point2[row], atol=1e-6)
            rod = {t["name"]: t["keys"] for t in clips[f"/meshcat/clearance/{index}/rod"]["tracks"]}
            length = float(np.linalg.norm(near.point2[row] - near.point1[row]))
            assert next(k for k in rod[".scale"] if k["time"] == frame)["value"][1] == pytest.approx(length)
    every = set(measured[0].pair) | set(measured[1].pair)
    for index in every:
        visible = {k["time"]: k["value"] for k in clips[f"/meshcat/clearance/{index}"]["tracks"][0]["keys"]}
        assert visible == {frame: index in near.pair for frame, near in enumerate(measured)}


def test_clearance_refuses_what_it_cannot_draw(viewer: redik.Viewer, panda_capsules: redik.Robot) -> None:
    limit = redik.Collisions(panda_capsules, redik.Obstacle.sphere([3.0, 0.0, 0.0], 0.1))
    _rejects(viewer, redik.InvalidInput, lambda: viewer.clearance(limit, Q1), "another Robot")
    _rejects(viewer, redik.InvalidInput, lambda: viewer.clearance("pairs"), "Collisions, ClearanceTask")
    with redik.Viewer(panda_capsules) as view:
        _rejects(view, redik.InvalidInput, lambda: view.clearance(limit), "show(q)")
        _rejects(view, redik.InvalidInput, lambda: view.clearance(limit.pairs, PANDA_Q), "influence=")
        _rejects(view, redik.InvalidInput, lambda: view.clearance(limit, PANDA_Q, margin=0.2), "greater than")
        task = redik.ClearanceTask(panda_capsules, limit.pairs.obstacles, influence=0.2)
        view.clearance(task, PANDA_Q)
        view.clearance(limit.pairs, PANDA_Q, influence=0.3)


def test_fit_frames_the_points_centred_and_as_large_as_the_margin_allows() -> None:
    """Projected by an independent pinhole model, the points fill the page to the margin along one axis."""
    from redik.viewer.camera import fitted
    from tests import pixels

    rng = np.random.default_rng(4)
    width, height, margin = 1600, 1000, 1.25
    for _ in range(30):
        cloud = rng.normal(size=(40, 3)) * rng.uniform(0.05, 2.0, size=3) + rng.uniform(-2.0, 2.0, size=3)
        direction = rng.normal(size=3)
        direction[2] = np.clip(direction[2], -0.9, 0.9) * np.linalg.norm(direction[:2])
        target, position = fitted(cloud, direction, width / height, margin, pad=0.0, floor=0.0)
        np.testing.assert_allclose(np.cross(position - target, direction), 0.0, atol=1e-9)
        pixel = pixels.Camera(target, position, width, height).project(cloud)
        low, high = pixel.min(axis=0), pixel.max(axis=0)
        np.testing.assert_allclose(0.5 * (low + high), [width / 2, height / 2], atol=1e-6)
        filled = (high - low) / [width, height]
        assert filled.max() == pytest.approx(1.0 / margin, rel=1e-9) and filled.min() <= 1.0 / margin + 1e-9
