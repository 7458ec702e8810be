"""The viewer in a real browser: headless Chromium loads the live view and the static page.

Every test compares what Chromium draws with an independent prediction
(tests/pixels.py): the pixels where the robot, a ghost or a marker should
appear, from Pinocchio's placements, the shapes and the camera. "Drawn"
means, with a band of pixels.EDGE pixels at every edge for antialiasing:

* recall: at least 95 % of each part's predicted pixels changed, so a
  missing, misplaced or mis-scaled part (recall near 0) fails;
* precision: at least 99 % of the changed pixels lie where some part was
  predicted, so nothing is drawn elsewhere.

Where Chromium is missing the tests skip, saying why, unless
REDIK_REQUIRE_BROWSER=1 (CI sets it), where they fail.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import urllib.error
import urllib.request
from collections.abc import Iterator
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
import pytest

import redik
from redik.experiments.view import paper_view
from redik.viewer import browser as chromium
from redik.viewer import scenes, shapes
from redik.viewer.camera import frame_positions
from redik.viewer.canvas import BACKGROUND, SKELETON_RADIUS
from redik.viewer.clearance import BANDS, POINT_RADIUS, SEGMENT_RADIUS, band
from redik.viewer.markers import ARROW_LENGTH, ARROW_RADIUS, TARGET_RADIUS
from tests import pixels
from tests.conftest import PAPER_FORCE, PAPER_Q0, PAPER_TARGET, PLANAR_4R, ROOT

# Processes, browsers or kernels started per test: `pytest -m "not slow"` leaves them out.
pytestmark = pytest.mark.slow

WIDTH, HEIGHT = 800, 600
RECALL, PRECISION = 0.95, 0.99
Q1 = np.array([0.3, 0.6, -0.8, 1.2])
Q2 = np.array([2.0, -1.0, 0.5, 0.9])
PLANAR_CAMERA = (np.array([0.8, 0.6, 0.0]), np.array([0.8, -0.6, 3.5]))


@pytest.fixture(scope="module")
def browser() -> Iterator[chromium.Chromium]:
    executable = chromium.find_chromium()
    if executable is None:
        reason = "Chromium is not installed (apt-get install chromium): no browser to load the viewer in"
        if os.environ.get("REDIK_REQUIRE_BROWSER") == "1":
            pytest.fail(f"{reason}; REDIK_REQUIRE_BROWSER=1 requires these tests to run")
        pytest.skip(reason)
    # Starting a browser on a loaded machine can fail once; only the start is retried.
    for attempt in range(3):
        try:
            started = chromium.Chromium(executable, timeout=120.0)
            break
        except redik.ViewerError:
            if attempt == 2:
                raise
    yield started
    started.close()


@pytest.fixture
def planar_view(planar: redik.Robot) -> Iterator[redik.Viewer]:
    with redik.Viewer(planar) as view:
        view.camera(*PLANAR_CAMERA)
        yield view


# meshcat's control panel is a page element over the top-right corner of the drawing.
HIDE_PANEL = 'for (const panel of document.querySelectorAll(".dg.main")) panel.style.display = "none"'


def open_view(browser: chromium.Chromium, url: str) -> chromium.Tab:
    """A tab showing a viewer page, without the control panel that would cover part of the scene."""
    tab = browser.open(url, WIDTH, HEIGHT)
    tab.evaluate(HIDE_PANEL)
    return tab


def command_count(view: redik.Viewer) -> int:
    """How many commands the live view sends a newly connected page."""
    return len(json.loads(view.static_html().rsplit("})(", 1)[1].split(");", 1)[0]))


def live(browser: chromium.Chromium, view: redik.Viewer, script: str | None = None) -> np.ndarray:
    """A screenshot of the live view, once the page has received the whole scene."""
    tab = open_view(browser, view.url)
    tab.wait_for(f"viewer.num_messages_received >= {command_count(view)}")
    if script:
        tab.evaluate(script)
    shot = pixels.image(tab.screenshot())
    tab.close()
    return shot


def static(
    browser: chromium.Chromium, view: redik.Viewer, folder: Path, script: str | None = None
) -> np.ndarray:
    """A screenshot of the static page, opened as a file."""
    page = view.save(folder / f"view-{len(list(folder.iterdir()))}.html")
    tab = open_view(browser, page.as_uri())
    if script:
        tab.evaluate(script)
    shot = pixels.image(tab.screenshot())
    tab.close()
    return shot


def visible(path: str, shown: bool) -> str:
    """The JavaScript that shows or hides a node of the page's scene, as a meshcat command would."""
    command = {"type": "set_property", "path": path, "property": "visible", "value": shown}
    return f"viewer.handle_command({json.dumps(command)})"


def camera(view: redik.Viewer) -> pixels.Camera:
    return pixels.Camera(view.camera_target, view.camera_position, WIDTH, HEIGHT)


def assert_drawn(drawn: np.ndarray, parts: dict[str, np.ndarray], hidden: np.ndarray | None = None) -> None:
    """Every part is drawn where predicted, and nothing else changed (see the module docstring)."""
    union = np.any(list(parts.values()), axis=0)
    assert drawn.sum() > 0, "nothing was drawn"
    precision = (drawn & pixels.grow(union)).sum() / drawn.sum()
    assert precision >= PRECISION, f"{1 - precision:.1%} of the changed pixels lie outside every part"
    for name, mask in parts.items():
        core = pixels.shrink(mask) & (True if hidden is None else ~pixels.grow(hidden))
        if core.sum() < 20:  # too thin at this distance to tell its inside from its edge
            continue
        recall = (drawn & core).sum() / core.sum()
        assert recall >= RECALL, f"{name}: only {recall:.1%} of its {core.sum()} pixels were drawn"


def robot_parts(robot: redik.Robot, q: np.ndarray, view: redik.Viewer) -> dict[str, np.ndarray]:
    return pixels.silhouettes(robot.model, robot.visual_model, q, camera(view))


def test_the_background_leaves_room_for_grey_surfaces() -> None:
    # pixels.PIXEL_THRESHOLD relies on it: blue exceeds red by 22 levels everywhere in the gradient.
    for red, _, blue in BACKGROUND:
        assert round(255 * blue) - round(255 * red) >= 22 > 2 * pixels.PIXEL_THRESHOLD


# -- the live view -------------------------------------------------------------------


def test_live_view_draws_the_robot_and_follows_q(
    browser: chromium.Chromium, planar_view: redik.Viewer, planar: redik.Robot
) -> None:
    empty = live(browser, planar_view)
    assert not pixels.changed(empty, live(browser, planar_view)).any(), "two renders of one scene differ"
    planar_view.show(Q1)
    first = live(browser, planar_view)
    assert_drawn(pixels.changed(first, empty), robot_parts(planar, Q1, planar_view))
    planar_view.show(Q2)
    second = live(browser, planar_view)
    assert_drawn(pixels.changed(second, empty), robot_parts(planar, Q2, planar_view))
    # the pixels that changed with q are those where one configuration has the robot and the other not
    one = np.any(list(robot_parts(planar, Q1, planar_view).values()), axis=0)
    two = np.any(list(robot_parts(planar, Q2, planar_view).values()), axis=0)
    moved = pixels.shrink(one & ~pixels.grow(two)) | pixels.shrink(two & ~pixels.grow(one))
    assert moved.sum() > 1000
    assert (pixels.changed(first, second) & moved).sum() >= RECALL * moved.sum()


def test_an_open_page_follows_show_without_reloading(
    browser: chromium.Chromium, planar_view: redik.Viewer
) -> None:
    planar_view.show(Q1)
    tab = open_view(browser, planar_view.url)
    received = command_count(planar_view)
    tab.wait_for(f"viewer.num_messages_received >= {received}")
    planar_view.show(Q2)  # one transform per visual geometry reaches the open page
    tab.wait_for(
        f"viewer.num_messages_received >= {received + len(planar_view.robot.visual_model.geometryObjects)}"
    )
    updated = pixels.image(tab.screenshot())
    tab.close()
    assert not pixels.changed(updated, live(browser, planar_view)).any()


# -- the static page ---------------------------------------------------------------------


def test_static_page_draws_what_the_live_view_draws(
    browser: chromium.Chromium, planar_view: redik.Viewer, planar: redik.Robot, tmp_path: Path
) -> None:
    empty = static(browser, planar_view, tmp_path)
    planar_view.show(Q2)
    page = static(browser, planar_view, tmp_path)
    assert_drawn(pixels.changed(page, empty), robot_parts(planar, Q2, planar_view))
    assert not pixels.changed(page, live(browser, planar_view)).any()


def test_static_page_replays_the_animation(
    browser: chromium.Chromium, planar_view: redik.Viewer, planar: redik.Robot, tmp_path: Path
) -> None:
    empty = static(browser, planar_view, tmp_path)
    planar_view.play([Q1, Q1, Q2], fps=2.0)
    page = planar_view.save(tmp_path / "animated.html")
    tab = open_view(browser, page.as_uri())
    assert tab.evaluate("viewer.animator.duration") == pytest.approx(1.0)  # two frame steps at 2 fps
    # It plays on its own, to its end, however long the page takes to get there: the clock
    # advances the animator's time, which stays at the end once the animation stops.
    tab.wait_for("viewer.animator.time >= viewer.animator.duration && !viewer.animator.playing")
    shots = []
    for time in (0.0, 1.0):
        tab.evaluate(f"viewer.animator.pause(); viewer.animator.seek({time})")
        shots.append(pixels.image(tab.screenshot()))
    tab.close()
    assert_drawn(pixels.changed(shots[0], empty), robot_parts(planar, Q1, planar_view))
    assert_drawn(pixels.changed(shots[1], empty), robot_parts(planar, Q2, planar_view))


def test_ghosts_are_drawn_together(
    browser: chromium.Chromium, planar_view: redik.Viewer, planar: redik.Robot, tmp_path: Path
) -> None:
    empty = static(browser, planar_view, tmp_path)
    planar_view.ghosts([Q1, Q2], opacity=0.5)
    page = static(browser, planar_view, tmp_path)
    parts = {f"q1 {k}": v for k, v in robot_parts(planar, Q1, planar_view).items()}
    parts |= {f"q2 {k}": v for k, v in robot_parts(planar, Q2, planar_view).items()}
    assert_drawn(pixels.changed(page, empty), parts)


def test_target_arrow_and_ellipsoid_are_drawn(
    browser: chromium.Chromium, planar_view: redik.Viewer, planar: redik.Robot, tmp_path: Path
) -> None:
    planar_view.show(PAPER_Q0)
    target = np.array([*PAPER_TARGET, 0.0])
    planar_view.target(target)
    planar_view.force("ee", PAPER_FORCE)
    hand = redik.PositionTask(planar, "ee", PAPER_TARGET, axes="xy")
    elbow = redik.PositionTask(planar, "link3", [0.0, 0.0], axes="xy")
    ellipsoid = redik.secondary_ellipsoid(hand, elbow, PAPER_Q0)
    assert ellipsoid.lengths.size == 2
    planar_view.ellipsoid(ellipsoid, at="link3", axes="xy", scale=0.5)
    page = planar_view.save(tmp_path / "markers.html")
    tab = open_view(browser, page.as_uri())
    shots = {"all": pixels.image(tab.screenshot())}
    for group in ("targets", "forces", "ellipsoids"):
        tab.evaluate(visible(f"/meshcat/{group}", False))
        shots[group] = pixels.image(tab.screenshot())
        tab.evaluate(visible(f"/meshcat/{group}", True))
    tab.close()
    view = camera(planar_view)
    robot = np.any(list(robot_parts(planar, PAPER_Q0, planar_view).values()), axis=0)
    radius = TARGET_RADIUS * planar_view.size
    ball = pixels.convex_silhouette(target + pixels.sphere_points(radius), view)
    tip = planar.frame_placement(PAPER_Q0, "ee").translation
    rotation = shapes.rotation_between(shapes.Y_AXIS, PAPER_FORCE)
    arrow = {}
    for part in shapes.arrow(ARROW_LENGTH * planar_view.size, ARROW_RADIUS * planar_view.size, np.zeros(3)):
        arrow[part.name] = pixels.convex_silhouette(part_points(part) @ rotation.T + tip, view)
    shaft_and_head = np.any(list(arrow.values()), axis=0)
    # Where two objects overlap, which one shows depends on depth: those pixels are not counted.
    assert_drawn(
        pixels.changed(shots["all"], shots["targets"]), {"target": ball}, hidden=robot | shaft_and_head
    )
    assert_drawn(pixels.changed(shots["all"], shots["forces"]), arrow, hidden=robot | ball)
    center = planar.frame_placement(PAPER_Q0, "link3").translation
    discs = {}
    for name, axes, lengths in (
        ("full", ellipsoid.full_axes, ellipsoid.full_lengths),
        ("secondary", ellipsoid.axes, ellipsoid.lengths),
    ):
        in_plane = np.vstack([axes, np.zeros((1, axes.shape[1]))])  # axes="xy": z is the third axis
        circle = np.stack([np.cos(np.linspace(0, 2 * np.pi, 200)), np.sin(np.linspace(0, 2 * np.pi, 200))])
        discs[name] = pixels.convex_silhouette(
            center + (in_plane @ (0.5 * lengths[:, None] * circle)).T, view
        )
    # the ellipsoids are overlays: nothing hides them
    assert_drawn(pixels.changed(shots["all"], shots["ellipsoids"]), discs)


def part_points(part: shapes.Part) -> np.ndarray:
    """Points whose hull is a cylinder or cone of an arrow, in the arrow's frame (meshcat's y axis)."""
    geometry = part.geometry
    angle = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
    rims = []
    for radius, y in ((geometry.radiusBottom, -0.5), (geometry.radiusTop, 0.5)):
        rims.append(
            np.stack([radius * np.cos(angle), np.full(64, y * geometry.height), radius * np.sin(angle)], 1)
        )
    local = np.vstack(rims)
    return local @ part.placement[:3, :3].T + part.placement[:3, 3]


def test_robot_without_visuals_is_drawn_as_a_skeleton(
    browser: chromium.Chromium, planar: redik.Robot, tmp_path: Path
) -> None:
    bare = redik.Robot(planar.model, name="bare")
    with redik.Viewer(bare) as view:
        view.camera(*PLANAR_CAMERA)
        empty = static(browser, view, tmp_path)
        view.show(Q1)
        page = static(browser, view, tmp_path)
        skeleton = shapes.skeleton(planar.model, radius=SKELETON_RADIUS * view.size)
        parts = pixels.silhouettes(planar.model, skeleton, Q1, camera(view))
    assert_drawn(pixels.changed(page, empty), parts)


# -- example-robot-data meshes ---------------------------------------------------------------


def test_panda_meshes_are_drawn_where_pinocchio_places_them(
    browser: chromium.Chromium, panda: redik.Robot, tmp_path: Path
) -> None:
    q = scenes.SELF_MOTION_STARTS["panda"]
    with redik.Viewer(panda) as view:
        view.show(q)
        view.fit(frame_positions(panda, q), margin=1.4)
        page = view.save(tmp_path / "panda.html")
        parts = pixels.silhouettes(panda.model, panda.visual_model, q, camera(view))
    tab = open_view(browser, page.as_uri())
    shown = pixels.image(tab.screenshot())
    tab.evaluate(visible("/meshcat/robot", False))
    empty = pixels.image(tab.screenshot())
    tab.close()
    assert len(parts) == 11
    assert_drawn(pixels.changed(shown, empty), parts)


# -- the command line -------------------------------------------------------------------------


def test_redik_view_serves_the_paper_view_until_ctrl_c(
    browser: chromium.Chromium, planar: redik.Robot, tmp_path: Path
) -> None:
    with redik.Viewer(planar) as view:  # the same view, built here, as a static page
        paper_view(view)
        expected = command_count(view)
        page = view.save(tmp_path / "paper.html")
    at_end = "viewer.animator.pause(); viewer.animator.seek(viewer.animator.duration)"
    process = subprocess.Popen(
        [sys.executable, "-m", "redik", "view", str(PLANAR_4R), "--paper"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
    )  # fmt: skip
    try:
        lines = []
        for line in process.stdout:  # type: ignore[union-attr]
            lines.append(line)
            if line.startswith("live view:"):
                break
        url = lines[-1].split()[2]
        assert any(line.lstrip().startswith("q_m ") for line in lines)
        tab = open_view(browser, url)
        tab.wait_for(f"viewer.num_messages_received >= {expected}")
        tab.evaluate(at_end)
        served = pixels.image(tab.screenshot())
        tab.close()
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=600) == 0
    finally:
        if process.poll() is None:
            process.kill()
    assert "stopped" in process.stdout.read()  # type: ignore[union-attr]
    with pytest.raises(urllib.error.URLError):  # the meshcat server went with it
        urllib.request.urlopen(url, timeout=120)
    tab = open_view(browser, page.as_uri())
    tab.evaluate(at_end)
    saved = pixels.image(tab.screenshot())
    tab.close()
    assert pixels.changed(served, saved).mean() < 1e-3


def test_screenshot_writes_the_last_frame(
    planar: redik.Robot, tmp_path: Path, browser: chromium.Chromium
) -> None:
    with redik.Viewer(planar) as view:
        view.camera(*PLANAR_CAMERA)
        view.play([Q1, Q2])
        path = view.screenshot(tmp_path / "view.png", WIDTH, HEIGHT)
        empty = redik.Viewer(planar)
        empty.camera(*PLANAR_CAMERA)
        blank = empty.screenshot(tmp_path / "empty.png", WIDTH, HEIGHT)
        empty.close()
        parts = robot_parts(planar, Q2, view)
    drawn = pixels.changed(pixels.image(path.read_bytes()), pixels.image(blank.read_bytes()))
    assert_drawn(drawn, parts)


def test_talos_is_drawn_where_pinocchio_places_it(
    browser: chromium.Chromium, talos: redik.Robot, half_sitting: np.ndarray, tmp_path: Path
) -> None:
    """The humanoid of notebook 05 and ``redik view talos --whole-body``: every mesh, on its free-flyer."""
    q = half_sitting.copy()
    q[:3] += [0.3, -0.2, 0.05]  # off the origin: the free-flyer's placement is drawn too
    with redik.Viewer(talos) as view:
        view.show(q)
        view.fit(frame_positions(talos, q), margin=1.2)
        page = view.save(tmp_path / "talos.html")
        parts = pixels.silhouettes(talos.model, talos.visual_model, q, camera(view))
    tab = open_view(browser, page.as_uri())
    shown = pixels.image(tab.screenshot())
    tab.evaluate(visible("/meshcat/robot", False))
    empty = pixels.image(tab.screenshot())
    tab.close()
    assert len(parts) == talos.visual_model.ngeoms > 30
    assert_drawn(pixels.changed(shown, empty), parts)


# -- obstacles and clearance -------------------------------------------------------------------

PANDA_Q = np.array([0.2, -0.4, 0.1, -2.0, 0.1, 1.8, 0.6])


def obstacle_points(obstacle: redik.Obstacle) -> np.ndarray:
    """World points whose convex hull is the obstacle (a sphere, a box, a capsule or a tetrahedron)."""
    shape = obstacle.geometry
    if isinstance(shape, coal.Capsule):
        ball = pixels.sphere_points(shape.radius)
        local = np.vstack([ball + np.array([0.0, 0.0, z]) for z in (-shape.halfLength, shape.halfLength)])
    elif isinstance(shape, coal.BVHModelBase):
        local = np.asarray(shape.vertices())
    else:
        local = pixels.shape_points(shape)
    pose = obstacle.pose
    return local @ pose.rotation.T + pose.translation


def test_obstacles_are_drawn_where_they_are_and_where_they_move(
    browser: chromium.Chromium, panda_capsules: redik.Robot, tmp_path: Path
) -> None:
    (tmp_path / "tetra.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n"
    )
    tilted = pin.SE3(pin.utils.rotate("x", 0.9) @ pin.utils.rotate("z", 0.4), np.array([0.0, 0.45, 0.3]))
    bodies = [
        redik.Obstacle.sphere([0.45, 0.3, 0.5], 0.08),
        redik.Obstacle.box(pin.SE3(pin.utils.rotate("z", 0.5), np.array([0.4, -0.3, 0.1])), [0.3, 0.2, 0.1]),
        redik.Obstacle.capsule(tilted, 0.05, 0.3),
        redik.Obstacle.mesh(
            tmp_path / "tetra.obj", pin.SE3(np.eye(3), np.array([-0.3, -0.2, 0.5])), scale=0.2
        ),
    ]
    with redik.Viewer(panda_capsules) as view:  # the robot stays hidden
        view.fit(np.vstack([obstacle_points(body) for body in bodies]), margin=1.2)
        empty = static(browser, view, tmp_path)
        view.obstacles(bodies)
        drawn = static(browser, view, tmp_path)
        bodies[0].pose = [0.1, 0.3, 0.6]
        view.show(PANDA_Q)  # placing the robot redraws the obstacles where they are now
        view.hide()
        moved = static(browser, view, tmp_path)
        predicted = camera(view)
    parts = {body.name: pixels.convex_silhouette(obstacle_points(body), predicted) for body in bodies}
    assert_drawn(pixels.changed(moved, empty), parts)
    parts["sphere"] = pixels.convex_silhouette(
        obstacle_points(bodies[0]) - [0.1, 0.3, 0.6] + [0.45, 0.3, 0.5], predicted
    )
    assert_drawn(pixels.changed(drawn, empty), parts)


def _segment_parts(near: object, size: float, view: pixels.Camera) -> dict[str, np.ndarray]:
    """The predicted silhouettes of each pair's rod and end balls."""
    angle = np.linspace(0.0, 2.0 * np.pi, 48, endpoint=False)
    parts = {}
    for row, index in enumerate(near.pair):  # type: ignore[attr-defined]
        start, end = near.point1[row], near.point2[row]  # type: ignore[attr-defined]
        axis = (end - start) / np.linalg.norm(end - start)
        side = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
        side /= np.linalg.norm(side)
        rim = (
            SEGMENT_RADIUS
            * size
            * (np.outer(np.cos(angle), side) + np.outer(np.sin(angle), np.cross(axis, side)))
        )
        parts[f"rod {index}"] = pixels.convex_silhouette(np.vstack([start + rim, end + rim]), view)
        for name, point in (("start", start), ("end", end)):
            parts[f"{name} {index}"] = pixels.convex_silhouette(
                point + pixels.sphere_points(POINT_RADIUS * size), view
            )
    return parts


def _beside(robot: redik.Robot, capsule: str, q: np.ndarray, distance: float, radius: float) -> np.ndarray:
    """The centre of a ball of ``radius`` ``distance`` away from a capsule of the robot, off its middle."""
    geometry = robot.collision_model
    item = next(item for item in geometry.geometryObjects if item.name == capsule)
    data = robot.model.createData()
    pin.forwardKinematics(robot.model, data, q)
    placement = data.oMi[item.parentJoint] * item.placement
    return placement.translation + (item.geometry.radius + radius + distance) * placement.rotation[:, 0]


def test_clearance_segments_join_the_witness_points_coloured_by_distance(
    browser: chromium.Chromium, panda_capsules: redik.Robot, tmp_path: Path
) -> None:
    robot = panda_capsules
    close = redik.Obstacle.sphere(_beside(robot, "panda_link3_capsule_0", PANDA_Q, 0.025, 0.04), 0.04)
    far = redik.Obstacle.sphere(_beside(robot, "panda_link6_capsule_0", PANDA_Q, 0.13, 0.04), 0.04)
    limit = redik.Collisions(robot, [close, far], margin=0.02, influence=0.15, self_collisions=False)
    near = limit.pairs.distances(robot.kinematics(PANDA_Q), limit.influence)
    bands = [band(d, limit.margin, limit.influence) for d in near.distance]
    assert min(bands) <= 1 and max(bands) >= BANDS - 3
    with redik.Viewer(robot) as view:
        view.obstacles(limit)
        view.clearance(limit, PANDA_Q)
        view.fit(np.vstack([near.point1, near.point2]), margin=1.6)
        page = view.save(tmp_path / "clearance.html")
        parts = _segment_parts(near, view.size, camera(view))
    tab = open_view(browser, page.as_uri())
    shown = pixels.image(tab.screenshot())
    tab.evaluate(visible("/meshcat/clearance", False))
    without = pixels.image(tab.screenshot())
    tab.close()
    # The segments are overlays: nothing hides them.
    assert_drawn(pixels.changed(shown, without), parts)
    checked = 0
    for row, (index, shade) in enumerate(zip(near.pair, bands, strict=True)):
        others = np.any([mask for name, mask in parts.items() if name != f"rod {index}"], axis=0)
        core = pixels.shrink(parts[f"rod {index}"]) & ~pixels.grow(others)
        if core.sum() < 20:
            continue
        red, green, _ = shown[core].mean(axis=0)
        if shade <= 2:
            assert red > 1.4 * green, (
                f"pair {limit.pairs.names[index]} at {near.distance[row]:.3f} m is not red"
            )
        elif shade >= BANDS - 3:
            assert green > 1.4 * red, (
                f"pair {limit.pairs.names[index]} at {near.distance[row]:.3f} m is not green"
            )
        checked += shade <= 2 or shade >= BANDS - 3
    assert checked >= 2


def test_clearance_segments_follow_the_animation(
    browser: chromium.Chromium, panda_capsules: redik.Robot, tmp_path: Path
) -> None:
    robot = panda_capsules
    later = PANDA_Q + np.array([0.0, 0.3, 0.0, 0.3, 0.0, -0.2, 0.0])
    ball = redik.Obstacle.sphere(_beside(robot, "panda_link3_capsule_0", PANDA_Q, 0.03, 0.05), 0.05)
    limit = redik.Collisions(robot, ball, margin=0.02, influence=0.15)
    measured = [limit.pairs.distances(robot.kinematics(q), limit.influence) for q in (PANDA_Q, later)]
    assert all(near.pair.size for near in measured)
    with redik.Viewer(robot) as view:
        view.clearance(limit, PANDA_Q)
        view.play([PANDA_Q, later], fps=1.0)
        view.fit(np.vstack([np.vstack([near.point1, near.point2]) for near in measured]), margin=1.6)
        page = view.save(tmp_path / "animated.html")
        predicted = [_segment_parts(near, view.size, camera(view)) for near in measured]
    tab = open_view(browser, page.as_uri())
    tab.evaluate(visible("/meshcat/robot", False))
    shots = {}
    for frame, time in enumerate((0.0, 1.0)):
        tab.evaluate(f"viewer.animator.pause(); viewer.animator.seek({time})")
        shots[frame] = pixels.image(tab.screenshot())
    tab.evaluate(visible("/meshcat/clearance", False))
    empty = pixels.image(tab.screenshot())
    tab.close()
    for frame, parts in enumerate(predicted):
        assert_drawn(pixels.changed(shots[frame], empty), parts)
