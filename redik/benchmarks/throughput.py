"""Batched solving: seed-steps per second on the Panda scene, against the single path.

A seed-step is one evaluation of one problem: kinematics, both tasks and the
decomposition. :func:`throughput` counts them over a whole
:func:`~redik.solve_batch` call (``sum(iterations + 1)``) and divides by its
wall-clock time; it checks, on a sample of the seeds, that every result is
bit for bit the one :func:`~redik.solve` gives.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..batch import solve_batch
from ..solve import solve
from .step import Scene

#: The solver settings of the batch benchmark.
SETTINGS: dict[str, Any] = {"kp": 1.0, "ks": 0.2, "max_iter": 50, "tol": 1e-9}


@dataclass(frozen=True)
class Throughput:
    """One batched run."""

    workers: int
    seeds: int
    seed_steps: int
    seconds: float
    identical: bool
    """Every sampled seed matched the single path exactly (q and iterations)."""

    @property
    def rate(self) -> float:
        """Seed-steps per second."""
        return self.seed_steps / self.seconds

    def summary(self) -> dict[str, float | int | bool]:
        """JSON-ready figures."""
        return {
            "workers": self.workers,
            "seeds": self.seeds,
            "seed_steps": self.seed_steps,
            "seconds": self.seconds,
            "seed_steps_per_second": self.rate,
            "identical_to_single_path": self.identical,
        }


def throughput(scene: Scene, seeds: int = 2000, workers: int = 1, check: int = 20) -> Throughput:
    """Time one batch of ``seeds`` random seeds; compare ``check`` of them with :func:`~redik.solve`."""
    rng = np.random.default_rng(1)
    starts = np.array([scene.robot.random_configuration(rng) for _ in range(seeds)])
    # Warm-up: the compiled kernels load, and with workers the processes start.
    solve_batch(scene.primary, scene.secondary, starts[: 2 * max(workers, 1)], workers=workers, **SETTINGS)
    begin = time.perf_counter()
    result = solve_batch(scene.primary, scene.secondary, starts, workers=workers, **SETTINGS)
    seconds = time.perf_counter() - begin
    identical = True
    for index in np.linspace(0, seeds - 1, min(check, seeds)).astype(int):
        single = solve(scene.primary, scene.secondary, starts[index], **SETTINGS)
        identical &= bool(
            np.array_equal(single.q, result.q[index]) and single.iterations == result.iterations[index]
        )
    return Throughput(workers, seeds, int(result.iterations.sum() + seeds), seconds, identical)


def default_workers() -> int:
    """One worker per core."""
    return os.cpu_count() or 1
