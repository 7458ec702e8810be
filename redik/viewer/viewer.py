"""The meshcat browser view of a robot and of what redik computes on it."""

from __future__ import annotations

import contextlib
import functools
import io
import os
import tempfile
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import meshcat
import meshcat.geometry as mg
import numpy as np
import pinocchio as pin
from meshcat.animation import Animation
from numpy.typing import ArrayLike
from pinocchio.visualize import MeshcatVisualizer

from .. import _checks
from ..ellipsoid import Ellipsoid
from ..errors import InvalidInput, ViewerError
from ..model.robot import Robot
from ..solvers.solve import History, Result
from ..tasks.position import axis_indices
from . import page, shapes

Motion = Result | History | ArrayLike
"""A sequence of configurations: a :class:`~redik.Result`, its :class:`~redik.History`, or (T, nq)."""

# Ghost colours: distinct from one another and from the planar arm's own link colours.
GHOST_COLORS = ("#9467bd", "#8c564b", "#17becf", "#7f7f7f", "#bcbd22", "#aec7e8")
TARGET_COLOR = np.array([0.85, 0.1, 0.1])
FORCE_COLOR = np.array([0.88, 0.07, 0.6])
SECONDARY_COLOR = np.array([0.98, 0.6, 0.05])
FULL_COLOR = np.array([0.2, 0.45, 0.95])
AXIS_COLOR = np.array([0.25, 0.15, 0.05])
TRIAD_COLORS = np.eye(3) * 0.85
BACKGROUND = ((0.90, 0.93, 0.99), (0.78, 0.81, 0.87))
"""Top and bottom colours of the background; blue exceeds red by 0.09 everywhere in between."""

ARROW_LENGTH, ARROW_RADIUS = 0.25, 0.006
"""Length (when no scale is given) and shaft radius of a force arrow, as fractions of the robot's size."""
TARGET_RADIUS = 0.02
"""Radius of a target ball when none is given, as a fraction of the robot's size."""
SKELETON_RADIUS = 0.012
"""Radius of the stick figure's links, as a fraction of the robot's size."""
CAMERA_FOV = 75.0
"""Vertical field of view of meshcat's camera, in degrees."""

# How a screenshot shows a page: the animation's last frame, no control panel, no grid.
_STILL = (
    "viewer.animator.pause(); viewer.animator.seek(viewer.animator.duration);"
    ' viewer.set_property(["Grid"], "visible", false);'
    ' for (const panel of document.querySelectorAll(".dg.main")) panel.style.display = "none";'
)

# three.js cameras are y-up; meshcat turns its scene so that z is up. A
# vector (x, y, z) of the world is (x, z, -y) in the camera's parent frame.
_WORLD_TO_CAMERA = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]])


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

    Creating a viewer starts a meshcat server (or connects to ``zmq_url``) and
    loads the robot's visual geometry: example-robot-data meshes with their
    materials, URDF boxes, cylinders and spheres, or a stick figure when the
    robot has no visual geometry. Nothing ever waits for a browser: open
    :attr:`url` whenever you like, or save :meth:`static_html` and open the
    file. The robot stays hidden until :meth:`show` or :meth:`play`.

    Args:
        robot: the robot to draw (from :func:`redik.load`).
        open: also open :attr:`url` in the system's web browser.
        zmq_url: the ZeroMQ address of a running ``meshcat-server``;
            by default the viewer starts (and owns) its own.

    Attributes:
        robot: the robot drawn.
        size: a length scale of the robot (m), the summed link lengths, for
            default marker sizes.
        camera_target, camera_position: where the camera looks and from where
            (world, m), as :meth:`camera` or :meth:`fit` last set them.

    The drawing methods validate their input and raise
    :class:`~redik.InvalidInput` or :class:`~redik.FrameNotFound`; the view
    is unchanged when they do.
    """

    def __init__(self, robot: Robot, *, open: bool = False, zmq_url: str | None = None) -> None:
        if not isinstance(robot, Robot):
            raise InvalidInput(f"robot must be a redik.Robot (from redik.load), got {type(robot).__name__}")
        self.robot = robot
        self.size = _reach(robot.model)
        try:
            with contextlib.redirect_stdout(io.StringIO()):
                self._meshcat = meshcat.Visualizer(zmq_url=zmq_url)
        except Exception as exc:  # meshcat raises RuntimeError, zmq its own errors
            raise ViewerError(f"the meshcat server did not start: {exc}") from exc
        self._closed = False
        self._visible = True
        self._q: np.ndarray | None = None
        # Arrows that follow their frame: frame id -> (meshcat path, unit direction).
        self._forces: dict[int, tuple[str, np.ndarray]] = {}
        self._animated = False
        visual = robot.visual_model
        if visual is None or visual.ngeoms == 0:
            visual = shapes.skeleton(robot.model, radius=SKELETON_RADIUS * self.size)
        self._view = self._load(visual, "robot")
        self._set_visible(False)
        # A bluish grey: white and grey links (the Panda's) stand out from it in every pixel.
        self._meshcat["/Background"].set_property("top_color", list(BACKGROUND[0]))
        self._meshcat["/Background"].set_property("bottom_color", list(BACKGROUND[1]))
        self.fit(frame_positions(robot, robot.neutral()), margin=1.4)
        if open:
            self._meshcat.open()

    # -- the view itself -----------------------------------------------------------

    @property
    def url(self) -> str:
        """The address of the live view (meshcat serves its page from the package, no network)."""
        return str(self._meshcat.url())

    @_open_only
    def camera(self, target: ArrayLike, position: ArrayLike) -> None:
        """Look at ``target`` (3,) from ``position`` (3,), both in world coordinates (m).

        The mouse then orbits about ``target``. meshcat's camera always orbits
        the origin of its scene, so the scene is shifted by ``-target``.
        """
        target = _checks.vector(target, 3, "target")
        offset = _checks.vector(position, 3, "position") - target
        if not np.linalg.norm(offset) > 0.0:
            raise InvalidInput("the camera position must differ from its target")
        shift = shapes.homogeneous(np.eye(3), -target)
        for path in ("/meshcat", "/Grid", "/Axes"):
            self._meshcat[path].set_transform(shift)
        self._meshcat["/Cameras/default"].set_transform(np.eye(4))
        self._meshcat["/Cameras/default/rotated/<object>"].set_property(
            "position", (_WORLD_TO_CAMERA @ offset).tolist()
        )
        self.camera_target, self.camera_position = target, target + offset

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
        reaches beyond them: frame origins lie inside the links' meshes.
        """
        pad = 0.06 * self.size if pad is None else _checks.number(pad, "pad", minimum=0.0)
        cloud = (_points(points, "points")[:, None, :] + pad * np.vstack([np.eye(3), -np.eye(3)])).reshape(
            -1, 3
        )
        heading = _checks.vector(direction, 3, "direction")
        aspect = _checks.number(aspect, "aspect", positive=True)
        margin = _checks.number(margin, "margin", minimum=1.0)
        if not np.linalg.norm(heading) > 0.0:
            raise InvalidInput("direction must not be zero")
        back = heading / np.linalg.norm(heading)
        right = np.cross(-back, shapes.Z_AXIS)
        if not np.linalg.norm(right) > 1e-6:
            raise InvalidInput("direction must not be vertical: the camera keeps z up")
        right /= np.linalg.norm(right)
        up = np.cross(right, -back)
        half = np.tan(np.radians(0.5 * CAMERA_FOV)) * np.array([aspect, 1.0])
        target = 0.5 * (cloud.min(axis=0) + cloud.max(axis=0))
        radius = max(float(np.linalg.norm(cloud - target, axis=1).max()), 0.05 * self.size)
        distance = radius / np.sin(np.radians(0.5 * CAMERA_FOV))  # every point starts in front
        for _ in range(6):
            # Project (pinhole, as three.js does), centre the picture, then scale it to the view.
            offset = cloud - (target + distance * back)
            depth = np.maximum(offset @ -back, 1e-9)
            screen = np.stack([offset @ right, offset @ up], axis=1) / depth[:, None] / half
            low, high = screen.min(axis=0), screen.max(axis=0)
            target = target + distance * (0.5 * (low + high) * half) @ np.stack([right, up])
            distance *= max(margin * 0.5 * float(np.max(high - low)), 1e-3)
        self.camera(target, target + distance * back)

    @_open_only
    def show(self, q: ArrayLike) -> None:
        """Draw the robot at configuration q (nq,); stops an animation from :meth:`play`."""
        q = self.robot.configuration(q)
        self._stop_animation()
        self._place(q)
        self._set_visible(True)

    @_open_only
    def hide(self) -> None:
        """Hide the robot (ghosts and markers stay)."""
        self._set_visible(False)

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
        most from the others.
        """
        configurations = self._configurations(qs, "qs")
        opacity = _checks.number(opacity, "opacity", positive=True)
        if opacity > 1.0:
            raise InvalidInput(f"opacity must be in (0, 1], got {opacity}")
        rgb = _colors(colors, len(configurations))
        if labels is not None and len(labels) != len(configurations):
            raise InvalidInput(f"give one label per configuration: {len(configurations)}, got {len(labels)}")
        self._meshcat["ghosts"].delete()
        self._meshcat["labels"].delete()
        visual = self._view.visual_model
        for index, (q, color) in enumerate(zip(configurations, rgb, strict=True)):
            view = self._load(shapes.tinted(visual, np.append(color, opacity)), f"ghosts/{index}")
            view.display(q)
        if labels is None:
            return
        places = self._label_places(configurations)
        for index, (text, color, (anchor, where)) in enumerate(zip(labels, rgb, places, strict=True)):
            # A ball of the ghost's own colour on the ghost ties the (black) text to it.
            self._meshcat[f"labels/{index}/ball"].set_object(
                mg.Sphere(0.012 * self.size), shapes.material(color)
            )
            self._meshcat[f"labels/{index}/ball"].set_transform(shapes.homogeneous(np.eye(3), anchor))
            self._meshcat[f"labels/{index}/text"].set_object(shapes.TextSprite(str(text), 0.16 * self.size))
            self._meshcat[f"labels/{index}/text"].set_transform(shapes.homogeneous(np.eye(3), where))

    @_open_only
    def play(self, motion: Motion, fps: float = 30.0, repeat: int = 1) -> None:
        """Replay configurations in the browser as a meshcat animation, one per frame.

        ``motion`` is a :class:`~redik.Result`, its ``history`` or a (T, nq)
        sequence of configurations, such as the iterates of :func:`redik.solve`.
        The animation starts as soon as a page shows it (and on every reload),
        runs ``repeat`` times at ``fps`` frames per second and stops on the
        last configuration, which the view also keeps as its pose. The arrows
        of :meth:`force` move with their frames.
        """
        configurations = self._configurations(motion, "motion")
        fps = _checks.number(fps, "fps", positive=True)
        repeat = _checks.count(repeat, "repeat", minimum=1)
        animation = Animation(default_framerate=fps)
        view = self._view
        model = self.robot.model
        for frame, q in enumerate(configurations):
            pin.forwardKinematics(model, view.data, q)
            pin.updateFramePlacements(model, view.data)
            pin.updateGeometryPlacements(model, view.data, view.visual_model, view.visual_data)
            with animation.at_frame(self._meshcat, frame) as keyframe:
                for index, geometry in enumerate(view.visual_model.geometryObjects):
                    node = view.getViewerNodeName(geometry, pin.GeometryType.VISUAL)
                    keyframe[node].set_transform(view.visual_data.oMg[index].homogeneous)
                for frame_id, (node, _) in self._forces.items():
                    keyframe[node].set_transform(self._force_pose(frame_id))
        self._place(configurations[-1])
        self._set_visible(True)
        self._meshcat.set_animation(animation, play=True, repetitions=repeat)
        self._animated = True

    # -- markers -------------------------------------------------------------------

    @_open_only
    def target(self, target: ArrayLike | pin.SE3, radius: float | None = None, name: str = "target") -> None:
        """A target: a ball at a point (3,), or a ball with an axis triad at a placement (SE3).

        ``radius`` defaults to 2 % of the robot's size. Markers are named;
        drawing one with the same ``name`` replaces it.
        """
        radius = (
            TARGET_RADIUS * self.size if radius is None else _checks.number(radius, "radius", positive=True)
        )
        if isinstance(target, pin.SE3):
            placement = target.homogeneous
            _checks.finite(placement, "target")
        else:
            placement = shapes.homogeneous(np.eye(3), _checks.vector(target, 3, "target"))
        node = self._meshcat[f"targets/{_node_name(name)}"]
        node.delete()
        node["ball"].set_object(mg.Sphere(radius), shapes.material(TARGET_COLOR, 0.85))
        if isinstance(target, pin.SE3):
            for axis in range(3):
                paint = shapes.material(TRIAD_COLORS[axis])
                part = shapes.rod(np.zeros(3), 4.0 * radius * np.eye(3)[axis], 0.2 * radius, paint, "axis")
                node[f"axis_{axis}"].set_object(part.geometry, part.material)
                node[f"axis_{axis}"].set_transform(part.placement)
        node.set_transform(placement)

    @_open_only
    def force(self, frame: str | int, force: ArrayLike, scale: float | None = None) -> None:
        """An arrow for a force (3,) in world axes (N), its tail at a frame's origin.

        The arrow is ``scale`` metres per newton long (default: a quarter of
        the robot's size, whatever the magnitude) and follows the frame in
        :meth:`show` and :meth:`play`. A zero force removes the frame's arrow.
        """
        frame_id = self.robot.frame_id(frame)
        vector = _checks.vector(force, 3, "force")
        magnitude = float(np.linalg.norm(vector))
        length = (
            ARROW_LENGTH * self.size
            if scale is None
            else _checks.number(scale, "scale", positive=True) * magnitude
        )
        node_name = f"forces/{_node_name(self.robot.model.frames[frame_id].name)}"
        self._meshcat[node_name].delete()
        self._forces.pop(frame_id, None)
        if magnitude == 0.0:
            return
        node = self._meshcat[node_name]
        for part in shapes.arrow(length, ARROW_RADIUS * self.size, FORCE_COLOR):
            node[part.name].set_object(part.geometry, part.material)
            node[part.name].set_transform(part.placement)
        self._forces[frame_id] = (node_name, vector / magnitude)
        node.set_transform(self._force_pose(frame_id))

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
        :class:`~redik.PositionTask` ("xyz" for an elbow point, "xy" for a
        point of a planar arm). Other secondaries (joint torques, l = nv) are
        refused. An ellipsoid of rank k < 3 is drawn flat, in the span of its
        axes: the elbow of most arms moves on a sphere about the shoulder.

        ``at`` is a point (3,) or a frame, placed where the frame is in the
        configuration last shown. The ellipsoid belongs to the configuration
        it was computed at, so it does not follow later motions.
        """
        if not isinstance(ellipsoid, Ellipsoid):
            raise InvalidInput(f"ellipsoid must be a redik.Ellipsoid, got {type(ellipsoid).__name__}")
        rows = axis_indices(axes)
        dim = ellipsoid.axes.shape[0]
        if dim > 3:
            raise InvalidInput(
                f"the ellipsoid lives in a {dim}-dimensional secondary space (joint torques, say): only "
                "secondary tasks of world positions (a PositionTask, l <= 3) have a picture in the world"
            )
        if dim != rows.size:
            raise InvalidInput(
                f"the ellipsoid lives in a {dim}-dimensional secondary space but axes={axes!r} names "
                f"{rows.size} world axes: pass one letter per secondary coordinate, the axes of its "
                "PositionTask (axes='xy' for PositionTask(..., axes='xy'))"
            )
        scale = _checks.number(scale, "scale", positive=True)
        if isinstance(at, (str, int, np.integer)) and not isinstance(at, bool):
            frame_id = self.robot.frame_id(at if isinstance(at, str) else int(at))
            center = self._frame_position(frame_id)
            name = self.robot.model.frames[frame_id].name
        else:
            center, name = _checks.vector(at, 3, "at"), "point"
        secondary = np.zeros((3, ellipsoid.axes.shape[1]))
        secondary[rows] = ellipsoid.axes
        full = np.zeros((3, ellipsoid.full_axes.shape[1]))
        full[rows] = ellipsoid.full_axes
        largest = scale * max(
            np.max(ellipsoid.full_lengths, initial=0.0), np.max(ellipsoid.lengths, initial=0.0)
        )
        thickness = max(0.015 * largest, 1e-4)
        node = self._meshcat[f"ellipsoids/{_node_name(name)}"]
        node.delete()
        # Overlays: an elbow's ellipsoids lie where the arm's own links would hide them.
        if ellipsoid.full_lengths.size:
            shell = mg.Ellipsoid(shapes.ellipsoid_radii(scale * ellipsoid.full_lengths, thickness))
            node["full"].set_object(shapes.Overlay(shell, shapes.material(FULL_COLOR, 0.22, overlay=True), 1))
            node["full"].set_transform(shapes.homogeneous(shapes.principal_frame(full), np.zeros(3)))
        if ellipsoid.lengths.size:
            body = mg.Ellipsoid(shapes.ellipsoid_radii(scale * ellipsoid.lengths, thickness))
            node["secondary"].set_object(
                shapes.Overlay(body, shapes.material(SECONDARY_COLOR, 0.6, overlay=True), 2)
            )
            node["secondary"].set_transform(
                shapes.homogeneous(shapes.principal_frame(secondary), np.zeros(3))
            )
        for index, (axis, length) in enumerate(zip(secondary.T, ellipsoid.lengths, strict=True)):
            half = scale * length * axis
            paint = shapes.material(AXIS_COLOR, 0.9, overlay=True)
            part = shapes.rod(-half, half, 0.25 * thickness + 0.002 * self.size, paint, "axis")
            node[f"axis_{index}"].set_object(shapes.Overlay(part.geometry, part.material, 3))
            node[f"axis_{index}"].set_transform(part.placement)
        node.set_transform(shapes.homogeneous(np.eye(3), center))

    @_open_only
    def clear(self) -> None:
        """Remove ghosts, labels, targets, arrows, ellipsoids and the animation; keep the robot."""
        for group in ("ghosts", "labels", "targets", "forces", "ellipsoids"):
            self._meshcat[group].delete()
        self._forces.clear()
        self._stop_animation()

    # -- pages ---------------------------------------------------------------------

    @_open_only
    def static_html(self, title: str = "redik", caption: str | None = None) -> str:
        """One self-contained HTML page with the whole scene and its animation.

        The page needs no server and no network (meshcat's viewer script is
        inlined), so it can be shared as a file or shown in a notebook. An
        optional ``caption`` is printed over the bottom-left corner.
        """
        return page.compose(page.scene_commands(self._meshcat.static_html()), title, caption)

    @_open_only
    def save(self, path: str | os.PathLike[str], title: str = "redik", caption: str | None = None) -> Path:
        """Write :meth:`static_html` to a file; returns its path."""
        out = Path(path)
        out.write_text(self.static_html(title, caption), encoding="utf-8")
        return out

    @_open_only
    def screenshot(
        self, path: str | os.PathLike[str], width: int = 1280, height: int = 800,
        title: str = "redik", caption: str | None = None,
    ) -> Path:  # fmt: skip
        """Render :meth:`static_html` to a PNG in headless Chromium, at the end of any animation.

        Needs Chromium (``apt-get install chromium``); raises
        :class:`~redik.ViewerError` without it. meshcat's control panel and
        its floor grid are left out: SwiftShader, the software WebGL that
        headless Chromium uses, draws only some of the grid's lines.
        """
        from . import browser

        with tempfile.TemporaryDirectory(prefix="redik-view-") as folder:
            scene = self.save(Path(folder) / "view.html", title, caption)
            return browser.render(scene.as_uri(), path, width, height, script=_STILL)

    def _repr_html_(self) -> str:
        # Jupyter shows the static page, so notebooks need no live server to display it.
        return page.iframe(self.static_html(), height=480)

    def close(self) -> None:
        """Stop the meshcat server this viewer started (live pages stop updating)."""
        if self._closed:
            return
        self._closed = True
        process = getattr(self._meshcat.window, "server_proc", None)
        if process is not None and process.poll() is None:
            process.kill()
            process.wait()
        self._meshcat.window.zmq_socket.close(linger=0)

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "closed" if self._closed else self.url
        return f"Viewer({self.robot!r}, {state})"

    # -- internals -----------------------------------------------------------------

    def _load(self, visual: pin.GeometryModel, root: str) -> MeshcatVisualizer:
        view = MeshcatVisualizer(self.robot.model, None, visual)
        view.initViewer(viewer=self._meshcat)
        with warnings.catch_warnings():
            # A geometry meshcat cannot draw is skipped with a warning; the rest still shows.
            warnings.simplefilter("ignore", UserWarning)
            view.loadViewerModel(rootNodeName=root)
        return view

    def _set_visible(self, visible: bool) -> None:
        if visible != self._visible:
            self._meshcat["robot"].set_property("visible", visible)
            self._visible = visible

    def _place(self, q: np.ndarray) -> None:
        self._view.display(q)
        pin.updateFramePlacements(self.robot.model, self._view.data)
        self._q = q
        for frame_id, (node, _) in self._forces.items():
            self._meshcat[node].set_transform(self._force_pose(frame_id))

    def _stop_animation(self) -> None:
        if self._animated:
            self._meshcat.set_animation(Animation(), play=False)
            self._animated = False

    def _frame_position(self, frame_id: int) -> np.ndarray:
        if self._q is None:
            raise InvalidInput("show(q) a configuration first: frames have no position until then")
        return np.array(self._view.data.oMf[frame_id].translation)

    def _force_pose(self, frame_id: int) -> np.ndarray:
        rotation = shapes.rotation_between(shapes.Y_AXIS, self._forces[frame_id][1])
        return shapes.homogeneous(rotation, self._view.data.oMf[frame_id].translation)

    def _configurations(self, motion: Motion, name: str) -> np.ndarray:
        if isinstance(motion, Result):
            motion = motion.history
        if isinstance(motion, History):
            motion = motion.q
        if isinstance(motion, np.ndarray) and motion.ndim == 1:
            raise InvalidInput(f"{name} must be a sequence of configurations (T, {self.robot.nq}), got one")
        try:
            rows = list(motion)  # type: ignore[arg-type]
        except TypeError as exc:
            raise InvalidInput(
                f"{name} must be a redik Result, History or a sequence of configurations, "
                f"got {type(motion).__name__}"
            ) from exc
        if not rows:
            raise InvalidInput(f"{name} holds no configuration")
        return np.array([self.robot.configuration(q, f"{name}[{i}]") for i, q in enumerate(rows)])

    def _label_places(self, configurations: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
        """Each ghost's anchor (its joint farthest from the other ghosts') and its label's place beside it."""
        model, data = self.robot.model, self.robot.model.createData()
        joints = []
        for q in configurations:
            pin.forwardKinematics(model, data, q)
            joints.append(np.array([data.oMi[j].translation for j in range(1, model.njoints)]))
        points = np.array(joints)  # (ghosts, joints, 3)
        center = points.reshape(-1, 3).mean(axis=0)
        positions = []
        for index, own in enumerate(points):
            others = np.delete(points, index, axis=0)
            spread = np.linalg.norm(others - own, axis=2).min(axis=0) if len(others) else np.ones(len(own))
            anchor = own[int(np.argmax(spread))]
            outward = anchor - center
            outward = outward / np.linalg.norm(outward) if np.linalg.norm(outward) > 0 else np.zeros(3)
            positions.append((anchor, anchor + 0.06 * self.size * outward))
        return positions


def _reach(model: pin.Model) -> float:
    """The summed joint offsets plus the longest tool offset: an upper bound of the arm's reach."""
    links = sum(float(np.linalg.norm(placement.translation)) for placement in model.jointPlacements)
    tools = [float(np.linalg.norm(frame.placement.translation)) for frame in model.frames]
    return max(links + max(tools, default=0.0), 0.1)


def frame_positions(robot: Robot, q: ArrayLike) -> np.ndarray:
    """World positions (nframes, 3) of every frame at q: points to :meth:`Viewer.fit` a view to."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, robot.configuration(q))
    return np.array([placement.translation for placement in data.oMf])


def _points(value: ArrayLike, name: str) -> np.ndarray:
    try:
        cloud = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name} must be an (N, 3) array of points, got {value!r}") from exc
    if cloud.ndim != 2 or cloud.shape[1] != 3 or not len(cloud):
        raise InvalidInput(f"{name} must be an (N, 3) array of points, got shape {cloud.shape}")
    _checks.finite(cloud, name)
    return cloud


def _node_name(name: str) -> str:
    """A frame or marker name as one meshcat path element."""
    return str(name).replace("/", "_") or "_"


def _colors(colors: Sequence[Any] | None, count: int) -> list[np.ndarray]:
    from matplotlib.colors import to_rgb

    if colors is None:
        colors = [GHOST_COLORS[i % len(GHOST_COLORS)] for i in range(count)]
    elif len(colors) != count:
        raise InvalidInput(f"give one colour per configuration: {count}, got {len(colors)}")
    result = []
    for index, color in enumerate(colors):
        try:
            result.append(np.array(to_rgb(color)))
        except ValueError as exc:
            raise InvalidInput(f"colors[{index}] is not a colour: {color!r}") from exc
    return result
