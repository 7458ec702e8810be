"""Batched IK: solves per second of [`ik_batch`][] on the Panda, against separate ``ik`` calls.

The targets and seeds follow the IK benchmark's protocol
(`redik.benchmarks.ik.draw`): poses of random configurations, seeds
drawn within the limits. `throughput` times whole ``ik_batch`` calls
(the median of a few) in this process, where the compiled loop shares out
over the cores, and over worker processes; it runs [`redik.ik`][redik.solvers.ik.ik] on a
sample of the same targets, one after another, for the single path's rate
measured alongside, and checks that each of those results is the batch's to
the bit.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..model.zoo import ARMS
from ..solvers.ik import ik
from ..solvers.ik_batch import IKBatchResult, ik_batch
from .ik import draw


@dataclass(frozen=True)
class IKThroughput:
    """Batched IK runs of one set of targets."""

    where: str
    """``"threads"`` (one process, the compiled loop on every core) or ``"N processes"``."""
    targets: int
    seconds: list[float]
    """Wall-clock time of each repeated batch."""
    success_rate: float
    single_rate: float
    """IK per second of ``ik`` on the sampled targets, one call after the other."""
    identical: bool
    """Every sampled target matched its separate ``ik`` call exactly."""

    @property
    def rate(self) -> float:
        """IK per second, for the median of the repeated batches."""
        return self.targets / float(np.median(self.seconds))

    def summary(self) -> dict[str, float | int | bool | str | list[float]]:
        """JSON-ready figures."""
        return {
            "where": self.where,
            "targets": self.targets,
            "seconds": self.seconds,
            "ik_per_second": self.rate,
            "success_rate": self.success_rate,
            "single_path_ik_per_second": self.single_rate,
            "speedup_over_single_path": self.rate / self.single_rate,
            "identical_to_single_path": self.identical,
        }


def throughput(
    targets: int = 20000, workers: int = 1, check: int = 500, repeats: int = 3, seed: int = 0
) -> list[IKThroughput]:
    """Time ``ik_batch`` on the Panda in this process and, if ``workers`` > 1, over that many processes."""
    arm = ARMS["panda"]
    robot = arm.load()
    goals, seeds = draw(robot, arm.tip, targets, np.random.default_rng(seed))
    starts = np.array(seeds)
    sample = np.linspace(0, targets - 1, min(check, targets)).astype(int)
    # The separate calls draw their seeds in turn from one generator, as ik_batch does up front.
    draws = np.random.default_rng(seed + 1).integers(0, 2**64, size=targets, dtype=np.uint64)
    begin = time.perf_counter()
    singles = [ik(robot, arm.tip, goals[i], starts[i], rng=int(draws[i])) for i in sample]
    single_rate = len(sample) / (time.perf_counter() - begin)
    runs = []
    for count in [1, workers] if workers > 1 else [1]:
        # Warm-up: with workers, the processes start and import redik.
        ik_batch(robot, arm.tip, goals[: 2 * count], starts[: 2 * count], rng=seed + 1, workers=count)
        seconds = []
        for _ in range(repeats):
            begin = time.perf_counter()
            result = ik_batch(robot, arm.tip, goals, starts, rng=seed + 1, workers=count)
            seconds.append(time.perf_counter() - begin)
        where = "threads" if count == 1 else f"{count} processes"
        identical = _identical(result, sample, singles)
        runs.append(IKThroughput(where, targets, seconds, result.success_rate, single_rate, identical))
    return runs


def _identical(result: IKBatchResult, sample: np.ndarray, singles: list) -> bool:
    return all(
        np.array_equal(result.q[i], single.q)
        and bool(result.success[i]) == single.success
        and int(result.iterations[i]) == single.iterations
        and int(result.restarts[i]) == single.restarts
        for i, single in zip(sample, singles, strict=True)
    )
