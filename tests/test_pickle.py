"""Robots travel to worker processes as where they came from, and come back as one Robot there."""

from __future__ import annotations

import copy
import json
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

import redik
from tests.conftest import PLANAR_4R

FRAME = "panda_hand_tcp"


def _in_a_fresh_process(script: str, *pickles: bytes, folder: Path) -> dict[str, object]:
    """Run ``script`` in a new interpreter with ``loads(k)`` returning the k-th pickle; it prints JSON."""
    paths = []
    for index, payload in enumerate(pickles):
        path = folder / f"{index}.pickle"
        path.write_bytes(payload)
        paths.append(str(path))
    prelude = "import json, pickle, sys\nimport numpy as np\nimport redik\n"
    prelude += (
        "def loads(k):\n    with open(sys.argv[1 + k], 'rb') as file:\n        return pickle.load(file)\n"
    )
    finished = subprocess.run(
        [sys.executable, "-c", prelude + script, *paths],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert finished.returncode == 0, finished.stderr[-3000:]
    return json.loads(finished.stdout.strip().splitlines()[-1])


def test_a_robot_pickles_as_its_source_in_a_few_hundred_bytes(panda: redik.Robot) -> None:
    payload = pickle.dumps(panda)
    assert len(payload) < 1000  # the meshes made it 255 MB
    assert b"panda_hand_tcp" in payload and b"panda" in payload
    assert pickle.loads(payload) is panda  # alive in this process: the same robot


def test_a_fresh_process_loads_the_robot_again_geometry_included(panda: redik.Robot, tmp_path: Path) -> None:
    q = panda.random_configuration(4)
    script = (
        "robot, q = loads(0)\n"
        f"placement = robot.frame_placement(q, {FRAME!r}).homogeneous\n"
        "print(json.dumps({'placement': placement.tolist(), 'visuals': robot.visual_model.ngeoms,"
        " 'collisions': robot.collision_model.ngeoms, 'nq': robot.nq, 'tip': robot.tip}))\n"
    )
    there = _in_a_fresh_process(script, pickle.dumps((panda, q)), folder=tmp_path)
    assert np.array_equal(np.array(there["placement"]), panda.frame_placement(q, FRAME).homogeneous)
    assert panda.visual_model is not None and panda.collision_model is not None
    assert (there["visuals"], there["collisions"]) == (
        panda.visual_model.ngeoms,
        panda.collision_model.ngeoms,
    )
    assert (there["nq"], there["tip"]) == (7, FRAME)


def test_tasks_pickled_apart_come_back_on_one_robot(panda: redik.Robot, tmp_path: Path) -> None:
    target = panda.frame_placement(panda.random_configuration(1), FRAME)
    hand = redik.PoseTask(panda, FRAME, target)
    torque = redik.StaticTorqueTask(panda, FRAME, [0.0, 0.0, -5.0])
    q = panda.random_configuration(2)
    script = (
        "hand, torque, q = loads(0), loads(1), loads(2)\n"
        "dq = redik.step(hand, torque, q).dq\n"
        "print(json.dumps({'shared': hand.robot is torque.robot, 'dq': dq.tolist()}))\n"
    )
    there = _in_a_fresh_process(
        script, pickle.dumps(hand), pickle.dumps(torque), pickle.dumps(q), folder=tmp_path
    )
    assert there["shared"] is True
    assert np.array_equal(np.array(there["dq"]), redik.step(hand, torque, q).dq)


def test_robots_from_text_on_a_floating_base_and_from_a_model_pickle_too(tmp_path: Path) -> None:
    from_text = redik.load_string(PLANAR_4R.read_text(), tip="ee")
    floating = redik.load(PLANAR_4R, floating_base=True)
    model = pin.buildModelFromUrdf(str(PLANAR_4R))
    from_model = redik.Robot(model, name="bare")
    assert from_model.source is None
    q = np.array([0.3, -0.4, 0.5, 0.6])
    lifted = np.concatenate([[0.1, 0.2, 0.3], [0.0, 0.0, 0.6, 0.8], q])
    script = (
        "text, floating, bare, q, lifted = loads(0)\n"
        "print(json.dumps({'text': text.frame_placement(q, 'ee').homogeneous.tolist(),"
        " 'floating': floating.frame_placement(lifted, 'ee').homogeneous.tolist(),"
        " 'bare': bare.frame_placement(q, 'ee').homogeneous.tolist(), 'name': bare.name,"
        " 'urdf_path': text.urdf_path, 'nq': floating.nq}))\n"
    )
    payload = pickle.dumps((from_text, floating, from_model, q, lifted))
    there = _in_a_fresh_process(script, payload, folder=tmp_path)
    expected = from_text.frame_placement(q, "ee").homogeneous
    assert np.array_equal(np.array(there["text"]), expected)
    assert np.array_equal(np.array(there["bare"]), expected)
    assert np.array_equal(np.array(there["floating"]), floating.frame_placement(lifted, "ee").homogeneous)
    assert (there["name"], there["urdf_path"], there["nq"]) == ("bare", None, 11)


def test_a_deep_copy_is_another_robot(planar: redik.Robot) -> None:
    task = redik.PositionTask(planar, "ee", [1.0, 1.0], axes="xy")
    copied = copy.deepcopy(task)
    assert copied.robot is not planar and copied.robot.model is not planar.model
    assert pickle.loads(pickle.dumps(copied.robot)) is copied.robot
    q = np.array([0.1, 0.2, 0.3, 0.4])
    np.testing.assert_array_equal(copied.jacobian(q), task.jacobian(q))
    copied.robot.model.upperPositionLimit = np.zeros(4)
    assert planar.model.upperPositionLimit[0] > 0  # the original is untouched


def _edited_copy(tmp_path: Path) -> tuple[redik.Robot, Path]:
    """planar_4r loaded from a copy, whose second link is then made 0.5 m longer on disk."""
    path = tmp_path / "arm.urdf"
    path.write_text(PLANAR_4R.read_text())
    robot = redik.load(path, tip="ee")
    path.write_text(PLANAR_4R.read_text().replace('<origin xyz="0.9 0 0"/>', '<origin xyz="1.4 0 0"/>'))
    return robot, path


def test_a_file_changed_after_load_is_refused_where_the_robot_is_loaded_again(tmp_path: Path) -> None:
    """A robot pickled as its path came back as whatever the file held then: another robot."""
    robot, path = _edited_copy(tmp_path)
    script = (
        "try:\n    loads(0)\n"
        "except redik.URDFError as error:\n    print(json.dumps({'error': str(error)}))\n"
        "else:\n    print(json.dumps({'loaded': True}))\n"
    )
    there = _in_a_fresh_process(script, pickle.dumps(robot), folder=tmp_path)
    assert str(path) in str(there.get("error")) and "changed since" in str(there.get("error")), there
    path.write_text(PLANAR_4R.read_text())  # as it was: the robot loads again
    assert _in_a_fresh_process(script, pickle.dumps(robot), folder=tmp_path) == {"loaded": True}


def test_solve_batch_in_workers_refuses_a_file_changed_after_load(tmp_path: Path) -> None:
    """It solved the longer arm: 0.9 rad from workers=1."""
    robot, path = _edited_copy(tmp_path)
    hand = redik.PositionTask(robot, "ee", [1.2, 0.9], axes="xy")
    seeds = np.random.default_rng(0).uniform(-1.0, 1.0, (8, 4))
    try:
        redik.solve_batch(hand, None, seeds, workers=2)
    except redik.URDFError as error:
        assert str(path) in str(error) and "changed since" in str(error)
    else:
        raise AssertionError("the workers solved the robot the file holds now, not the robot in memory")


def test_errors_travel_back_from_workers() -> None:
    """An error of a worker is pickled to the parent: each keeps its message and its fields."""
    errors = [
        redik.URDFError("arm.urdf", "no such file"),
        redik.RobotNotFound("pand", ["panda", "ur5"]),
        redik.FrameNotFound("tpi", ["tip", "base"]),
        redik.CollisionError("too close", ("hand", "sphere"), -0.01),
    ]
    for error in errors:
        copy = pickle.loads(pickle.dumps(error))
        assert type(copy) is type(error) and str(copy) == str(error) and vars(copy) == vars(error)


def test_a_stack_pickles_as_its_tasks_and_options(planar: redik.Robot, tmp_path: Path) -> None:
    """It raised "cannot pickle 'nanobind.nb_bound_method' object" (a TypeError)."""
    hand = redik.PositionTask(planar, "ee", [1.2, 0.9], axes="xy")
    torque = redik.StaticTorqueTask(planar, "ee", [0.0, 1.0, 0.0])
    stack = redik.Stack([hand, torque], ks=0.25, limits=True)
    q = np.array([2.43, -2.18, 0.70, -1.57])
    script = (
        "stack, q = loads(0)\nprint(json.dumps({'dq': stack.step(q).dq.tolist(), 'ks': stack.options.ks}))\n"
    )
    there = _in_a_fresh_process(script, pickle.dumps((stack, q)), folder=tmp_path)
    assert np.array_equal(np.array(there["dq"]), stack.step(q).dq) and there["ks"] == 0.25
    twin = copy.copy(stack)
    assert (
        twin.tasks == stack.tasks and twin is not stack and np.array_equal(twin.step(q).dq, stack.step(q).dq)
    )


def test_a_controller_refuses_to_pickle_and_says_what_travels(planar: redik.Robot) -> None:
    from redik.trajectory import Linear

    hand = redik.PositionTask(planar, "ee", [1.2, 0.9], axes="xy")
    controller = redik.Controller(redik.Stack([hand]), 0.01, Linear([1.2, 0.9], [1.0, 0.9], 1.0))
    for send in (pickle.dumps, copy.copy, copy.deepcopy):
        try:
            send(controller)
        except redik.InvalidInput as error:
            assert "Controller" in str(error) and "Stack" in str(error) and "previous" in str(error)
        else:
            raise AssertionError(f"{send.__name__} passed a Controller without its state")
