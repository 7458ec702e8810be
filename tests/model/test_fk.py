"""Forward kinematics: Pinocchio against yourdfpy, and the 4R against eq. (30)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

import redik
from tests.conftest import ROOT

URDF_FILES = sorted((ROOT / "robots").glob("*.urdf"))


def _compare_with_yourdfpy(robot: redik.Robot, urdf_path: str, configurations: list[np.ndarray]) -> float:
    urdf = yourdfpy.URDF.load(urdf_path, build_scene_graph=True, load_meshes=False)
    model = robot.model
    data = model.createData()
    links = [name for name in urdf.link_map if model.existFrame(name)]
    assert links, "no link of the URDF is a frame of the model"
    worst = 0.0
    for q in configurations:
        config = {}
        for name in urdf.actuated_joint_names:
            joint = model.joints[model.getJointId(name)]
            config[name] = float(q[joint.idx_q])
        urdf.update_cfg(config)
        pin.framesForwardKinematics(model, data, q)
        for link in links:
            expected = urdf.get_transform(frame_to=link, frame_from=urdf.base_link)
            actual = data.oMf[model.getFrameId(link)].homogeneous
            worst = max(worst, float(np.abs(actual - expected).max()))
    return worst


@pytest.mark.parametrize("path", URDF_FILES, ids=lambda p: Path(p).name)
def test_fk_of_every_robot_file_matches_yourdfpy(path: Path) -> None:
    robot = redik.load(path)
    rng = np.random.default_rng(0)
    configurations = [robot.random_configuration(rng) for _ in range(10)]
    assert _compare_with_yourdfpy(robot, str(path), configurations) < 1e-12


@pytest.mark.parametrize("name", ["panda", "ur5"])
def test_fk_of_example_robots_matches_yourdfpy(name: str) -> None:
    robot = redik.load(name)
    rng = np.random.default_rng(1)
    # yourdfpy drives the Panda's mimic finger itself, as Pinocchio's mimic joint does.
    configurations = [robot.random_configuration(rng) for _ in range(10)]
    assert _compare_with_yourdfpy(robot, robot.urdf_path, configurations) < 1e-10


def test_planar_4r_fk_is_eq_30(planar: redik.Robot) -> None:
    lengths = np.array([1.0, 0.9, 0.8, 0.7])
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 4)
        theta = np.cumsum(q)
        expected = np.array([lengths @ np.cos(theta), lengths @ np.sin(theta), 0.0])
        np.testing.assert_allclose(planar.frame_placement(q, "ee").translation, expected, atol=1e-12)
