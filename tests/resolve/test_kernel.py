"""What a step reports of each level (redik.resolve.kernel): each field against an independent computation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import redik
from redik.experiments.paper import paper_tasks
from tests.conftest import PAPER_Q0


def _null_basis(jacobian: np.ndarray) -> np.ndarray:
    _, values, right = np.linalg.svd(jacobian)
    rank = int(np.sum(values > 1e-10 * values.max()))
    return right[rank:].T


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.sampled_from(redik.METHODS))
def test_summary_rows_against_numpy(panda: redik.Robot, seed: int, method: redik.Method) -> None:
    rng = np.random.default_rng(seed)
    q = panda.random_configuration(rng)
    hand = redik.PositionTask(panda, "panda_hand_tcp", rng.standard_normal(3))
    elbow = redik.PositionTask(panda, "panda_link4", rng.standard_normal(2), axes="xz", weight=[2.0, 0.5])
    load = redik.StaticTorqueTask(
        panda, "panda_hand_tcp", rng.standard_normal(3), weight=rng.uniform(0.5, 2.0)
    )
    stack = redik.Stack([hand, elbow, load], method=method, ks=[0.3, 0.7])
    step = stack.step(q)
    kinematics = panda.kinematics(q)
    values = [task.evaluate(kinematics) for task in (hand, elbow, load)]
    above = np.zeros((0, panda.nv))
    for level, (task, (residual, jacobian)) in enumerate(zip((hand, elbow, load), values, strict=True)):
        weighted = task.weight * residual
        assert step.residual_norms[level] == pytest.approx(np.linalg.norm(residual), rel=1e-12)
        assert step.costs[level] == pytest.approx(0.5 * residual @ weighted, rel=1e-12)
        gradient = jacobian.T @ weighted
        null = _null_basis(above) if level else np.eye(panda.nv)
        expected = np.linalg.norm(null.T @ gradient)
        assert step.stationarity[level] == pytest.approx(expected, rel=1e-8, abs=1e-12)
        assert step.ranks[level] == np.linalg.matrix_rank(
            jacobian @ null, tol=1e-10 * np.linalg.norm(jacobian)
        )
        above = np.vstack([above, jacobian])
        if level == 0:
            assert step.redundancy == _null_basis(above).shape[1]


def test_stationarity_vanishes_at_the_torque_minimum_and_not_before() -> None:
    hand, torque = paper_tasks()
    result = redik.solve(hand, torque, PAPER_Q0, method="best", kp=0.5, ks=0.25)
    assert result.converged
    start = redik.step(hand, torque, PAPER_Q0).stationarity
    end = redik.step(hand, torque, result.q).stationarity
    assert start[1] > 0.5 and end[1] < 1e-8
    assert end[0] < 1e-9  # the primary is met: its own gradient J_P^T r_P vanishes
