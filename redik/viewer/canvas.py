"""The meshcat scene that a [`Viewer`][redik.viewer.Viewer] draws into.

A `Canvas` owns the connection to the meshcat server, the robot's
visual model, the configuration last shown and the markers that follow the
robot. The drawing helpers (`markers`, `ghosts`,
`ellipsoids`, `obstacles`, [`clearance`][redik.viewer.clearance]) build
`Part` lists and hand them to `Canvas.draw`; a marker
that moves with the robot also registers a `Follower` (its pose from
the robot's frames), or a `Tracker` (what its nodes show at each
configuration), which `Canvas.place` and the animations evaluate at
every configuration.
"""

from __future__ import annotations

import contextlib
import io
import warnings
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Protocol

import meshcat
import numpy as np
import pinocchio as pin
import zmq
from meshcat.animation import Animation
from pinocchio.visualize import MeshcatVisualizer

from ..errors import InvalidInput, ViewerError
from ..model.robot import Robot
from . import shapes

Follower = Callable[[pin.Data], np.ndarray]
"""The (4, 4) world pose of a marker, from the robot's data with its frame placements updated."""


@dataclass(frozen=True)
class NodeState:
    """What one node of the scene shows at one configuration; ``None`` leaves a field as it is."""

    pose: np.ndarray | None = None
    """(4, 4) rigid placement in its parent's frame."""
    scale: np.ndarray | None = None
    """(3,) scale along the node's own axes, applied before the pose."""
    visible: bool | None = None


class Tracker(Protocol):
    """A marker whose nodes change with the configuration ([`clearance`][redik.viewer.clearance])."""

    def states(self, configurations: np.ndarray) -> list[dict[str, NodeState]]:
        """Each configuration's (T, nq) node states, by meshcat path; draws any node they need first."""
        ...


CONNECT_TIMEOUT = 5.0
"""Seconds a meshcat server given by ``zmq_url`` has to answer before the viewer gives up."""
SKELETON_RADIUS = 0.012
"""Radius of the stick figure's links, as a fraction of the robot's size."""
BACKGROUND = ((0.90, 0.93, 0.99), (0.78, 0.81, 0.87))
"""Top and bottom colours of the background; blue exceeds red by 0.09 everywhere in between."""


class Canvas:
    """One meshcat scene with one robot in it.

    Args:
        robot: the robot to draw.
        zmq_url: the ZeroMQ address of a running ``meshcat-server``; by
            default a server of its own is started (and stopped by `close`).

    Attributes:
        meshcat: the meshcat visualizer, rooted at ``/meshcat``.
        robot: the robot drawn.
        size: a length scale of the robot (m), for default marker sizes.
        view: Pinocchio's meshcat view of the robot; its ``data`` holds the
            placements of the configuration last placed.
        q: (nq,) the configuration last placed, None before the first.
    """

    def __init__(self, robot: Robot, zmq_url: str | None = None) -> None:
        self.robot = robot
        self.size = reach(robot.model)
        self.meshcat = connect(zmq_url)
        self.q: np.ndarray | None = None
        self._followers: dict[str, Follower] = {}
        self._trackers: dict[str, Tracker] = {}
        self._visible = True
        self._animated = False
        visual = robot.visual_model
        if visual is None or visual.ngeoms == 0:
            visual = shapes.skeleton(robot.model, radius=SKELETON_RADIUS * self.size)
        try:
            self.view = self.load(visual, "robot")
        except BaseException:
            self.close()
            raise
        # A bluish grey: white and grey links (the Panda's) stand out from it in every pixel.
        self.meshcat["/Background"].set_property("top_color", list(BACKGROUND[0]))
        self.meshcat["/Background"].set_property("bottom_color", list(BACKGROUND[1]))
        self.show_robot(False)

    def load(self, visual: pin.GeometryModel, root: str) -> MeshcatVisualizer:
        """Put a visual model of the robot under ``root`` (the robot itself, or a ghost)."""
        view = MeshcatVisualizer(self.robot.model, None, visual)
        view.initViewer(viewer=self.meshcat)
        with warnings.catch_warnings():
            # A geometry meshcat cannot draw is skipped with a warning; the rest still shows.
            warnings.simplefilter("ignore", UserWarning)
            view.loadViewerModel(rootNodeName=root)
        return view

    def draw(self, path: str, parts: Iterable[shapes.Part], pose: np.ndarray | None = None) -> None:
        """Replace whatever is at ``path`` by ``parts``, the whole placed at ``pose`` (4, 4).

        A follower registered at ``path`` goes with what it placed.
        """
        self.erase(path)
        node = self.meshcat[path]
        for part in parts:
            node[part.name].set_object(part.mesh())
            node[part.name].set_transform(part.placement)
        if pose is not None:
            node.set_transform(pose)

    def follow(self, path: str, pose: Follower) -> None:
        """Let the marker at ``path`` move with the robot, placed at ``pose(data)`` from now on."""
        self._followers[path] = pose
        self.meshcat[path].set_transform(pose(self.view.data))

    def track(self, path: str, tracker: Tracker) -> None:
        """Let the nodes under ``path`` change with the configuration, as ``tracker`` says, from now on."""
        self._trackers[path] = tracker
        if self.q is not None:
            self.show_states(tracker.states(self.q[None])[0])

    def erase(self, path: str) -> None:
        """Remove what is at ``path`` and below it, followers and trackers included."""
        self.meshcat[path].delete()
        for registry in (self._followers, self._trackers):
            for followed in [p for p in registry if p == path or p.startswith(path + "/")]:
                del registry[followed]

    def place(self, q: np.ndarray) -> None:
        """Put the robot, and every marker that follows it, at configuration q (nq,)."""
        self.view.display(q)
        pin.updateFramePlacements(self.robot.model, self.view.data)
        self.q = q
        for path, pose in self._followers.items():
            self.meshcat[path].set_transform(pose(self.view.data))
        self.show_states(self.states(q[None])[0])

    def states(self, configurations: np.ndarray) -> list[dict[str, NodeState]]:
        """Every tracker's node states at each configuration (T, nq), by meshcat path."""
        merged: list[dict[str, NodeState]] = [{} for _ in configurations]
        for tracker in self._trackers.values():
            for frame, states in zip(merged, tracker.states(configurations), strict=True):
                frame.update(states)
        return merged

    def show_states(self, states: dict[str, NodeState]) -> None:
        """Set each node of ``states`` as it says, in the live scene."""
        for path, state in states.items():
            node = self.meshcat[path]
            if state.pose is not None:
                scale = np.ones(3) if state.scale is None else state.scale
                node.set_transform(state.pose @ np.diag([*scale, 1.0]))
            if state.visible is not None:
                node.set_property("visible", state.visible)

    @property
    def robot_shown(self) -> bool:
        """Whether the robot itself is visible (after a show or a play)."""
        return self._visible

    def show_robot(self, visible: bool) -> None:
        """Show or hide the robot itself; ghosts and markers stay as they are."""
        if visible != self._visible:
            self.meshcat["robot"].set_property("visible", visible)
            self._visible = visible

    def animate(self, clip: Animation | None, repeat: int = 1) -> None:
        """Play ``clip`` ``repeat`` times on every page, from its start; None stops any animation."""
        if clip is not None:
            self.meshcat.set_animation(clip, play=True, repetitions=repeat)
        elif self._animated:
            self.meshcat.set_animation(Animation(), play=False)
        self._animated = clip is not None

    def poses(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """The (4, 4) pose at q of every robot geometry and following marker, by meshcat path.

        Leaves `view` at q; `place` puts it back where it belongs.
        """
        view, model = self.view, self.robot.model
        pin.forwardKinematics(model, view.data, q)
        pin.updateFramePlacements(model, view.data)
        pin.updateGeometryPlacements(model, view.data, view.visual_model, view.visual_data)
        poses = {
            view.getViewerNodeName(geometry, pin.GeometryType.VISUAL): view.visual_data.oMg[index].homogeneous
            for index, geometry in enumerate(view.visual_model.geometryObjects)
        }
        return poses | {path: pose(view.data) for path, pose in self._followers.items()}

    def frame_position(self, frame_id: int) -> np.ndarray:
        """(3,) world position of a frame in the configuration last placed."""
        if self.q is None:
            raise InvalidInput("show(q) a configuration first: frames have no position until then")
        return np.array(self.view.data.oMf[frame_id].translation)

    def close(self) -> None:
        """Stop the meshcat server if this canvas started it, and drop the connection."""
        process = getattr(self.meshcat.window, "server_proc", None)
        if process is not None and process.poll() is None:
            process.kill()
            process.wait()
        self.meshcat.window.zmq_socket.close(linger=0)


def connect(zmq_url: str | None, timeout: float = CONNECT_TIMEOUT) -> meshcat.Visualizer:
    """A meshcat visualizer on a server of its own, or on the server at ``zmq_url``.

    meshcat waits for a server's answer without a deadline, so a server at
    ``zmq_url`` is first asked for its URL on a socket of ours, for at most
    ``timeout`` seconds.
    """
    if zmq_url is not None:
        _probe(zmq_url, timeout)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            return meshcat.Visualizer(zmq_url=zmq_url)
    except Exception as exc:  # meshcat raises RuntimeError, zmq its own errors
        raise ViewerError(f"the meshcat server did not start: {exc}") from exc


def _probe(zmq_url: str, timeout: float) -> None:
    if not isinstance(zmq_url, str):
        raise InvalidInput(
            f"zmq_url must be a ZeroMQ address such as 'tcp://127.0.0.1:6000', got {zmq_url!r}"
        )
    socket: zmq.Socket[bytes] = zmq.Context.instance().socket(zmq.REQ)
    try:
        socket.connect(zmq_url)
        socket.send(b"url")
        if not socket.poll(int(1000 * timeout)):
            raise ViewerError(
                f"no meshcat server answered at {zmq_url} within {timeout:g} s: start one "
                "(meshcat-server) or leave zmq_url out, and the viewer starts its own"
            )
        socket.recv()
    except zmq.ZMQError as exc:
        raise ViewerError(f"cannot reach a meshcat server at {zmq_url!r}: {exc}") from exc
    finally:
        socket.close(linger=0)


def reach(model: pin.Model) -> float:
    """The summed joint offsets plus the longest tool offset: an upper bound of the arm's reach."""
    links = sum(float(np.linalg.norm(placement.translation)) for placement in model.jointPlacements)
    tools = [float(np.linalg.norm(frame.placement.translation)) for frame in model.frames]
    return max(links + max(tools, default=0.0), 0.1)
