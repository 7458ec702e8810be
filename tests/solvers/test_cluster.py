"""Work on a cluster: Dask and Ray give, bit for bit, what this machine's process pool gives.

These need the ``[cluster]`` extra (``pip install "redik[cluster]"``) and are
skipped without it, except where REDIK_REQUIRE_CLUSTER=1 (CI sets it), where
they fail.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import os
from collections.abc import Iterator
from concurrent.futures import Executor

import numpy as np
import pytest

import redik
from redik.experiments import workspace

# Processes, browsers or kernels started per test: `pytest -m "not slow"` leaves them out.
pytestmark = pytest.mark.slow

TIP = "panda_hand_tcp"


def _require(module: str) -> None:
    if importlib.util.find_spec(module) is None:
        reason = f"{module} is not installed (pip install 'redik[cluster]')"
        if os.environ.get("REDIK_REQUIRE_CLUSTER") == "1":
            pytest.fail(f"{reason}; REDIK_REQUIRE_CLUSTER=1 requires these tests to run")
        pytest.skip(reason)


@pytest.fixture(scope="module")
def dask_executor() -> Iterator[Executor]:
    """An executor over a Dask cluster of two worker processes on this machine."""
    _require("distributed")
    from dask.distributed import Client, LocalCluster

    with (
        LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster,
        Client(cluster) as client,
    ):
        yield client.get_executor()


def _targets(robot: redik.Robot, count: int) -> list:
    rng = np.random.default_rng(4)
    return [robot.frame_placement(robot.random_configuration(rng), TIP) for _ in range(count)]


def _assert_same_batches(first: redik.IKBatchResult, second: redik.IKBatchResult) -> None:
    for field in dataclasses.fields(first):
        name = field.name
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name), err_msg=name)


def test_the_quick_workspace_study_on_dask_is_the_local_pools(dask_executor: Executor) -> None:
    local = workspace.run_study(workspace.QUICK, progress=False)
    remote = workspace.run_study(workspace.QUICK, executor=dask_executor, progress=False)
    np.testing.assert_array_equal(remote.targets, local.targets)
    for field in dataclasses.fields(local.runs):
        np.testing.assert_array_equal(
            getattr(remote.runs, field.name), getattr(local.runs, field.name), err_msg=field.name
        )
    assert remote.statistics() == local.statistics()


def test_ik_batch_on_dask_is_the_local_batch(dask_executor: Executor, panda: redik.Robot) -> None:
    targets = _targets(panda, 40)
    local = redik.ik_batch(panda, TIP, targets, rng=3)
    _assert_same_batches(redik.ik_batch(panda, TIP, targets, rng=3, executor=dask_executor), local)
    assert local.success.all()


def test_ik_batch_on_ray_is_the_local_batch(panda: redik.Robot) -> None:
    _require("ray")
    import ray

    from redik.solvers.executors import RayExecutor

    targets = _targets(panda, 40)
    local = redik.ik_batch(panda, TIP, targets, rng=3)
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        executor = RayExecutor(num_cpus=1)
        _assert_same_batches(redik.ik_batch(panda, TIP, targets, rng=3, executor=executor), local)
        executor.shutdown()
        with pytest.raises(RuntimeError, match="after shutdown"):
            executor.submit(len, [])
    finally:
        ray.shutdown()
