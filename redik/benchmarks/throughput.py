"""Batched solving: seed-steps per second on the Panda scene, against the single path.

A seed-step is one evaluation of one problem: kinematics, both tasks and the
decomposition. `throughput` counts them over a whole
[`solve_batch`][redik.solve_batch] call (``sum(iterations + 1)``) and divides by its
wall-clock time, for the median of a few repeated calls; it runs
[`solve`][redik.solvers.solve.solve] on a sample of the same seeds, for the single path's rate
measured alongside, and checks that each of its results is bit for bit the
batch's.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..solvers.batch import solve_batch
from ..solvers.solve import solve
from .step import Scene

#: The solver settings of the batch benchmark.
SETTINGS: dict[str, Any] = {"kp": 1.0, "ks": 0.2, "max_iter": 50, "tol": 1e-9}


@dataclass(frozen=True)
class Throughput:
    """One batched run."""

    workers: int
    seeds: int
    seed_steps: int
    seconds: list[float]
    """Wall-clock time of each repeated batch."""
    single_rate: float
    """Seed-steps per second of ``solve`` on the sampled seeds, one after the other."""
    identical: bool
    """Every sampled seed matched the single path exactly (q and iterations)."""

    @property
    def rate(self) -> float:
        """Seed-steps per second, for the median of the repeated batches."""
        return self.seed_steps / float(np.median(self.seconds))

    def summary(self) -> dict[str, float | int | bool | list[float]]:
        """JSON-ready figures."""
        return {
            "workers": self.workers,
            "seeds": self.seeds,
            "seed_steps": self.seed_steps,
            "seconds": self.seconds,
            "seed_steps_per_second": self.rate,
            "single_path_seed_steps_per_second": self.single_rate,
            "speedup_over_single_path": self.rate / self.single_rate,
            "identical_to_single_path": self.identical,
        }


def throughput(
    scene: Scene, seeds: int = 2000, workers: int = 1, check: int = 100, repeats: int = 3
) -> Throughput:
    """Time ``repeats`` batches of random seeds; run ``check`` of them through [`solve`][]."""
    rng = np.random.default_rng(1)
    starts = np.array([scene.robot.random_configuration(rng) for _ in range(seeds)])
    # Warm-up: the compiled kernels load, and with workers the processes start.
    solve_batch(scene.primary, scene.secondary, starts[: 2 * max(workers, 1)], workers=workers, **SETTINGS)
    seconds = []
    for _ in range(repeats):
        begin = time.perf_counter()
        result = solve_batch(scene.primary, scene.secondary, starts, workers=workers, **SETTINGS)
        seconds.append(time.perf_counter() - begin)
    identical = True
    single_steps = 0
    begin = time.perf_counter()
    for index in np.linspace(0, seeds - 1, min(check, seeds)).astype(int):
        single = solve(scene.primary, scene.secondary, starts[index], **SETTINGS)
        single_steps += single.iterations + 1
        same_q = np.array_equal(single.q, result.q[index])
        identical &= bool(same_q and single.iterations == result.iterations[index])
    single_rate = single_steps / (time.perf_counter() - begin)
    return Throughput(workers, seeds, int(result.iterations.sum() + seeds), seconds, single_rate, identical)


def default_workers() -> int:
    """One worker per core."""
    return os.cpu_count() or 1
