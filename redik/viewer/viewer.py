"""The meshcat browser view of a robot and of what redik computes on it.

[`Viewer`][redik.viewer.viewer.Viewer] checks its arguments and keeps the view's state; what it draws
comes from `canvas` (the meshcat scene), `camera`, `motion`,
`ghosts`, `markers`, `ellipsoids`, `obstacles`,
[`clearance`][redik.viewer.clearance] and `page`.
"""

from __future__ import annotations

import functools
import os
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

from .. import _checks
from ..ellipsoid import Ellipsoid
from ..errors import InvalidInput, ViewerError
from ..model.robot import Robot
from . import camera, clearance, ellipsoids, ghosts, markers, obstacles, page
from .canvas import Canvas
from .motion import Motion, animation, configurations


def _open_only(method: Callable[..., Any]) -> Callable[..., Any]:
    """Refuse to draw on a closed viewer: its socket is gone."""

    @functools.wraps(method)
    def checked(self: Viewer, *args: Any, **kwargs: Any) -> Any:
        if self._closed:
            raise ViewerError("this Viewer is closed; create a new one to draw again")
        return method(self, *args, **kwargs)

    return checked


class Viewer:
    """A robot in the meshcat browser view, with the targets, loads and ellipsoids around it.

    Creating a viewer starts a meshcat server (or connects to ``zmq_url``,
    giving up with a [`ViewerError`][redik.ViewerError] if nothing answers there
    within a few seconds) and loads the robot's visual geometry:
    example-robot-data meshes with their materials, URDF boxes, cylinders
    and spheres, or a stick figure when the robot has no visual geometry.
    Nothing ever waits for a browser: open [`url`][redik.viewer.viewer.Viewer.url] whenever you like, or
    save [`static_html`][] and open the file. The robot stays hidden until
    [`show`][redik.viewer.viewer.Viewer.show] or [`play`][redik.viewer.viewer.Viewer.play].

    Args:
        robot: the robot to draw (from [`redik.load`][redik.load]).
        open: also open [`url`][redik.viewer.viewer.Viewer.url] in the system's web browser.
        zmq_url: the ZeroMQ address of a running ``meshcat-server``;
            by default the viewer starts (and owns) its own.

    Attributes:
        robot: the robot drawn.
        size: a length scale of the robot (m), the summed link lengths, for
            default marker sizes.
        camera_target, camera_position: where the camera looks and from where
            (world, m), as [`camera`][] or [`fit`][] last set them.

    The drawing methods validate their input and raise
    [`InvalidInput`][redik.InvalidInput] or [`FrameNotFound`][redik.FrameNotFound]; the view
    is unchanged when they do.
    """

    def __init__(self, robot: Robot, *, open: bool = False, zmq_url: str | None = None) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInput(f"robot must be a redik.Robot (from redik.load), got {type(robot).__name__}")
        self.robot = robot
        self._canvas = Canvas(robot, zmq_url)
        self.size = self._canvas.size
        self._closed = False
        # The motion that play() animates, (configurations, fps, repeat), until show() stops it.
        self._played: tuple[np.ndarray, float, int] | None = None
        self.fit(camera.frame_positions(robot, robot.neutral()), margin=1.4)
        if open:
            self._canvas.meshcat.open()

    @property
    def url(self) -> str:
        """The address of the live view (meshcat serves its page from the package, no network)."""
        return str(self._canvas.meshcat.url())

    @property
    def zmq_url(self) -> str:
        """The ZeroMQ address of the meshcat server: another ``Viewer(robot, zmq_url=...)`` draws into it."""
        return str(self._canvas.meshcat.window.zmq_url)

    @_open_only
    def camera(self, target: ArrayLike, position: ArrayLike) -> None:
        """Look at ``target`` (3,) from ``position`` (3,), both in world coordinates (m).

        The mouse then orbits about ``target``.
        """
        self.camera_target, self.camera_position = camera.look(self._canvas.meshcat, target, position)

    @_open_only
    def fit(
        self,
        points: ArrayLike,
        direction: ArrayLike = (1.1, -1.3, 0.7),
        aspect: float = 1.6,
        margin: float = 1.1,
        pad: float | None = None,
    ) -> None:
        """Look along ``direction`` (3,) at ``points`` (N, 3), centred and filling the view.

        ``aspect`` is the width/height of the page the view is meant for,
        ``margin`` how much room to leave around the points (1 = none) and
        ``pad`` (m, default 6 % of the robot's size) how far the drawing
        reaches beyond them: frame origins lie inside the links' meshes. The
        camera keeps z up, so ``direction`` must not be vertical; a top view
        tilts it a little, such as ``(0, -0.001, 1)`` (y up on the page).
        """
        pad = 0.06 * self.size if pad is None else _checks.number(pad, "pad", minimum=0.0)
        self.camera(*camera.fitted(points, direction, aspect, margin, pad, floor=0.05 * self.size))

    @_open_only
    def show(self, q: ArrayLike) -> None:
        """Draw the robot at configuration q (nq,); stops an animation from [`play`][]."""
        q = self.robot.configuration(q)
        self._canvas.animate(None)
        self._played = None
        self._canvas.place(q)
        self._canvas.show_robot(True)

    @_open_only
    def hide(self) -> None:
        """Hide the robot (ghosts and markers stay)."""
        self._canvas.show_robot(False)

    @_open_only
    def ghosts(
        self,
        qs: Motion,
        opacity: float = 0.35,
        colors: Sequence[Any] | None = None,
        labels: Sequence[str] | None = None,
    ) -> None:
        """Draw several configurations at once, see-through, as in the paper's Fig. 5.

        Replaces the previous ghosts. Each ghost has one colour (``colors``:
        any matplotlib colour, default a palette unlike the planar arm's links)
        and, optionally, a text label beside the part of it that stands out
        most from the other ghosts and from the robot, if it is shown.
        """
        ghosts.draw(self._canvas, configurations(self.robot, qs, "qs"), opacity, colors, labels)

    @_open_only
    def play(self, motion: Motion, fps: float = 30.0, repeat: int = 1) -> None:
        """Replay configurations in the browser as a meshcat animation, one per frame.

        ``motion`` is a [`Result`][redik.Result], its ``history`` or a (T, nq)
        sequence of configurations, such as the iterates of [`redik.solve`][redik.solvers.solve.solve].
        The animation starts as soon as a page shows it (and on every reload),
        runs ``repeat`` times at ``fps`` frames per second and stops on the
        last configuration, which the view also keeps as its pose. The arrows
        of [`force`][redik.viewer.viewer.Viewer.force] move with their frames, and the segments of
        [`clearance`][redik.viewer.viewer.Viewer.clearance] with the pairs they join.
        """
        sequence = configurations(self.robot, motion, "motion")
        fps = _checks.number(fps, "fps", positive=True)
        repeat = _checks.count(repeat, "repeat", minimum=1)
        self._canvas.animate(animation(self._canvas, sequence, fps), repeat)
        self._played = (sequence, fps, repeat)
        self._canvas.show_robot(True)

    @_open_only
    def obstacles(self, bodies: object) -> None:
        """Draw obstacles where they are: spheres, boxes, capsules, meshes (and any coal primitive).

        ``bodies`` is a [`Obstacle`][redik.Obstacle], a list of them, or a
        [`Collisions`][redik.Collisions], [`ClearanceTask`][redik.ClearanceTask] or
        [`CollisionPairs`][redik.model.collision.CollisionPairs], whose obstacles are
        drawn. Replaces the obstacles drawn before. An obstacle whose pose is
        set later moves there at the next [`show`][] or [`play`][].
        """
        obstacles.draw(self._canvas, obstacles.obstacle_list(bodies))

    @_open_only
    def clearance(
        self, pairs: object, q: ArrayLike | None = None, *, margin: float | None = None,
        influence: float | None = None,
    ) -> None:  # fmt: skip
        """Draw the closest-point segments of the pairs within the influence distance, coloured by distance.

        Each segment joins the witness points of a pair (coal's closest
        points, its deepest ones where the bodies overlap); it is red at the
        margin or closer and turns green towards the influence distance. The
        segments follow the robot in [`show`][] and [`play`][]: coal
        measures the pairs again at every configuration. Replaces the
        segments drawn before.

        Args:
            pairs: a [`Collisions`][redik.Collisions] (its margin and influence by
                default), a [`ClearanceTask`][redik.ClearanceTask] (its influence,
                margin 0) or [`CollisionPairs`][redik.model.collision.CollisionPairs]
                (give ``influence``), of this viewer's robot.
            q: show the robot at this configuration (nq,) too; by default the
                segments are drawn where the robot is, as last shown or played.
            margin: the distance drawn red, m.
            influence: the distance drawn green, m; farther pairs are not drawn.
        """
        tracker = clearance.Clearance.of(self._canvas, pairs, margin, influence)
        shown = None if q is None else self.robot.configuration(q)
        if shown is None and self._canvas.q is None:
            raise InvalidInput(
                "show(q) a configuration first, or pass q: the segments join bodies where they are"
            )
        self._canvas.erase("clearance")
        self._canvas.track("clearance", tracker)
        if shown is not None:
            self.show(shown)
        elif self._played is not None:
            self.play(*self._played[:2], repeat=self._played[2])  # the new segments join the animation

    @_open_only
    def target(self, target: ArrayLike | pin.SE3, radius: float | None = None, name: str = "target") -> None:
        """A target: a ball at a point (3,), or a ball with an axis triad at a placement (SE3).

        ``radius`` defaults to 2 % of the robot's size. Markers are named;
        drawing one with the same ``name`` replaces it. A placement must be
        rigid (a proper rotation).
        """
        markers.target(self._canvas, target, radius, name)

    @_open_only
    def force(self, frame: str | int, force: ArrayLike, scale: float | None = None) -> None:
        """An arrow for a force (3,) in world axes (N), its tail at a frame's origin.

        The arrow is ``scale`` metres per newton long (default: a quarter of
        the robot's size, whatever the magnitude) and follows the frame in
        [`show`][] and [`play`][]. A zero force removes the frame's arrow.
        """
        markers.force(self._canvas, frame, force, scale)

    @_open_only
    def ellipsoid(
        self, ellipsoid: Ellipsoid, at: str | int | ArrayLike, axes: str = "xyz", scale: float = 1.0
    ) -> None:
        """Draw a secondary manipulability ellipsoid beside the full one of J_S (Section 3, Fig. 1).

        The secondary ellipsoid (orange) has the principal axes u_A1 .. u_Ak
        of ``ellipsoid``, drawn as rods, with its semi-axis lengths; the full
        manipulability ellipsoid of J_S is the see-through blue shell around
        it. Lengths are secondary-task units per unit of joint motion (m/rad
        for a position), times ``scale`` (m per unit).

        Only secondary spaces of world positions have a picture: ``axes``
        names the world axes of the secondary coordinates, as in
        [`PositionTask`][redik.PositionTask] ("xyz" for an elbow point, "xy" for a
        point of a planar arm). Other secondaries (joint torques, l = nv) are
        refused. An ellipsoid of rank k < 3 is drawn flat, in the span of its
        axes: the elbow of most arms moves on a sphere about the shoulder.

        ``at`` is a point (3,) or a frame, placed where the frame is in the
        configuration last shown. The ellipsoid belongs to the configuration
        it was computed at, so it does not follow later motions.
        """
        ellipsoids.draw(self._canvas, ellipsoid, at, axes, scale)

    @_open_only
    def clear(self) -> None:
        """Remove ghosts, labels, targets, arrows, ellipsoids, obstacles, clearance and the animation.

        The robot stays.
        """
        for group in ("ghosts", "labels", "targets", "forces", "ellipsoids", "obstacles", "clearance"):
            self._canvas.erase(group)
        self._canvas.animate(None)
        self._played = None

    @_open_only
    def static_html(self, title: str = "redik", caption: str | None = None) -> str:
        """One self-contained HTML page with the whole scene and its animation.

        The page needs no server and no network (meshcat's viewer script is
        inlined), so it can be shared as a file or shown in a notebook. An
        optional ``caption`` is printed over the bottom-left corner.
        """
        return page.compose(page.scene_commands(self._canvas.meshcat.static_html()), title, caption)

    @_open_only
    def save(self, path: str | os.PathLike[str], title: str = "redik", caption: str | None = None) -> Path:
        """Write [`static_html`][redik.viewer.viewer.Viewer.static_html] to a file; returns its path."""
        out = Path(path)
        out.write_text(self.static_html(title, caption), encoding="utf-8")
        return out

    @_open_only
    def screenshot(
        self, path: str | os.PathLike[str], width: int = 1280, height: int = 800,
        title: str = "redik", caption: str | None = None, at: float | None = None,
    ) -> Path:  # fmt: skip
        """Render [`static_html`][] to a PNG in headless Chromium, at the end of any animation.

        ``at`` (s) renders the animation at that time instead. Needs Chromium
        (``apt-get install chromium``); raises [`ViewerError`][redik.ViewerError]
        without it. meshcat's control panel, its floor grid and its world axes
        are left out: SwiftShader, the software WebGL that headless Chromium
        uses, draws only some of the grid's lines.
        """
        from . import browser

        at = None if at is None else _checks.number(at, "at", minimum=0.0)
        with tempfile.TemporaryDirectory(prefix="redik-view-") as folder:
            scene = self.save(Path(folder) / "view.html", title, caption)
            return browser.render(scene.as_uri(), path, width, height, script=page.still(at))

    def _repr_html_(self) -> str:
        # Jupyter shows the static page, so notebooks need no live server to display it.
        return page.iframe(self.static_html(), height=480)

    def close(self) -> None:
        """Stop the meshcat server this viewer started (live pages stop updating)."""
        if not self._closed:
            self._closed = True
            self._canvas.close()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else self.url
        return f"Viewer({self.robot!r}, {state})"
