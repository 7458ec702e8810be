"""The standard IK benchmark: random reachable poses on every arm of the zoo.

Protocol. For each arm of `redik.zoo.ARMS`, draw ``targets``
configurations uniformly within the joint limits, take the full 6-D pose of
the tip by forward kinematics, and call [`redik.ik`][redik.solvers.ik.ik] once per pose from a
seed drawn uniformly within the limits (restarts draw their own seeds from
``rng``). A solve counts as a success only if ``ik`` reports success *and* an
independent check agrees: the returned q lies within the limits and its
forward-kinematics pose is within ``tol`` of the target, in position (m) and
in rotation angle (rad). Times are wall-clock (``time.perf_counter``) per
call, after one untimed warm-up call per arm; the CPU time of the calling
thread is recorded beside it, since other processes on a shared machine
inflate the wall-clock tail.

Run it with ``python -m redik.benchmarks.ik`` (``--help`` for the options);
`run` is the function that ``redik bench`` calls.
"""

from __future__ import annotations

import argparse
import json
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..model.robot import Robot
from ..model.zoo import ARMS
from ..solvers.ik import ik
from ..tasks import PoseTask


@dataclass(frozen=True)
class ArmResult:
    """The benchmark on one arm."""

    arm: str
    """Name in `redik.zoo.ARMS`."""
    nq: int
    nv: int
    redundancy: int
    """D = nv - rank of the tip's 6-D pose Jacobian at a random configuration."""
    tol: float
    successes: np.ndarray
    """(targets,) bool: ``ik`` succeeded and the independent check agreed."""
    times: np.ndarray
    """(targets,) wall-clock seconds per call."""
    cpu_times: np.ndarray
    """(targets,) CPU seconds of the calling thread per call: what other processes cannot inflate."""
    iterations: np.ndarray
    """(targets,) trial steps per call."""
    restarts: np.ndarray
    """(targets,) random restarts per call."""

    @property
    def targets(self) -> int:
        """Number of target poses."""
        return int(self.successes.size)

    @property
    def success_rate(self) -> float:
        """Fraction of the targets solved."""
        return float(self.successes.mean())

    @property
    def median_ms(self) -> float:
        """Median time per call, in milliseconds."""
        return float(np.median(self.times) * 1e3)

    @property
    def p95_ms(self) -> float:
        """95th percentile of the time per call, in milliseconds."""
        return float(np.percentile(self.times, 95) * 1e3)

    def summary(self) -> dict[str, float | int | str]:
        """The figures of the README table, JSON-ready."""
        return {
            "arm": self.arm,
            "nq": self.nq,
            "nv": self.nv,
            "D": self.redundancy,
            "targets": self.targets,
            "tol": self.tol,
            "success_rate": self.success_rate,
            "failures": int(self.targets - self.successes.sum()),
            "median_ms": self.median_ms,
            "p95_ms": self.p95_ms,
            "max_ms": float(self.times.max() * 1e3),
            "cpu_median_ms": float(np.median(self.cpu_times) * 1e3),
            "cpu_p95_ms": float(np.percentile(self.cpu_times, 95) * 1e3),
            "median_iterations": float(np.median(self.iterations)),
            "mean_restarts": float(self.restarts.mean()),
        }


def pose_errors(robot: Robot, frame: str, q: np.ndarray, target: pin.SE3) -> tuple[float, float]:
    """Position (m) and rotation angle (rad) errors of ``frame`` at q, computed afresh."""
    placement = robot.frame_placement(q, frame)
    position = float(np.linalg.norm(placement.translation - target.translation))
    angle = float(np.linalg.norm(pin.log3(target.rotation.T @ placement.rotation)))
    return position, angle


def draw(
    robot: Robot, frame: str, targets: int, rng: np.random.Generator
) -> tuple[list[pin.SE3], list[np.ndarray]]:
    """The protocol's target poses (FK of random configurations) and seeds, both within the limits."""
    goals = [robot.frame_placement(robot.random_configuration(rng), frame) for _ in range(targets)]
    seeds = [robot.random_configuration(rng) for _ in range(targets)]
    return goals, seeds


def benchmark_arm(name: str, targets: int = 1000, seed: int = 0, tol: float = 1e-6) -> ArmResult:
    """Run the protocol on one arm of the zoo; see the module documentation."""
    arm = ARMS[name]
    robot = arm.load()
    rng = np.random.default_rng(seed)
    goals, seeds = draw(robot, arm.tip, targets, rng)
    jacobian = PoseTask(robot, arm.tip, goals[0]).jacobian(seeds[0])
    redundancy = robot.nv - int(np.linalg.matrix_rank(jacobian))
    ik(robot, arm.tip, goals[0], seeds[0], tol=tol, rng=rng)  # warm-up: first-call costs are not IK's
    successes = np.zeros(targets, dtype=bool)
    times = np.zeros(targets)
    cpu_times = np.zeros(targets)
    iterations = np.zeros(targets, dtype=int)
    restarts = np.zeros(targets, dtype=int)
    for index, (goal, start) in enumerate(zip(goals, seeds, strict=True)):
        begin, cpu_begin = time.perf_counter(), time.thread_time()
        result = ik(robot, arm.tip, goal, start, tol=tol, rng=rng)
        times[index] = time.perf_counter() - begin
        cpu_times[index] = time.thread_time() - cpu_begin
        position, angle = pose_errors(robot, arm.tip, result.q, goal)
        successes[index] = result.success and robot.within_limits(result.q) and max(position, angle) <= tol
        iterations[index] = result.iterations
        restarts[index] = result.restarts
    return ArmResult(
        name, robot.nq, robot.nv, redundancy, tol, successes, times, cpu_times, iterations, restarts
    )


def run(
    arms: Iterable[str] | None = None,
    targets: int = 1000,
    seed: int = 0,
    tol: float = 1e-6,
    progress: bool = False,
) -> list[ArmResult]:
    """The benchmark on each arm (default: the whole zoo), in the order given."""
    names = list(ARMS) if arms is None else list(arms)
    unknown = [name for name in names if name not in ARMS]
    if unknown:
        from ..errors import InvalidInput

        raise InvalidInput(f"unknown arms {unknown}; the zoo has {', '.join(ARMS)}")
    if progress:
        from tqdm import tqdm

        names_iter: Iterable[str] = tqdm(names, desc="IK benchmark", unit="arm")
    else:
        names_iter = names
    return [benchmark_arm(name, targets, seed, tol) for name in names_iter]


def table(results: Sequence[ArmResult]) -> str:
    """A Markdown table of the results, one row per arm, with its chain.

    Times are wall-clock, but for the last column: the 95th percentile of the
    calling thread's CPU time, which other processes on the machine do not
    inflate.
    """
    tol = results[0].tol if results else 0.0
    lines = [
        "| arm | example-robot-data | tip (base) | nq | nv | D "
        f"| success at {tol:g} | median (ms) | p95 (ms) | p95 CPU (ms) |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for result in results:
        arm = ARMS[result.arm]
        chain = f"`{arm.tip}`" + (f" (`{arm.base}`)" if arm.base else "")
        rate = f"{100.0 * result.success_rate:.1f} % ({int(result.successes.sum())}/{result.targets})"
        lines.append(
            f"| {result.arm} | {arm.robot} | {chain} | {result.nq} | {result.nv} | {result.redundancy} "
            f"| {rate} | {result.median_ms:.3f} | {result.p95_ms:.3f} "
            f"| {np.percentile(result.cpu_times, 95) * 1e3:.3f} |"
        )
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m redik.benchmarks.ik``: print the table, optionally write JSON."""
    parser = argparse.ArgumentParser(
        prog="python -m redik.benchmarks.ik", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument(
        "--arms",
        nargs="+",
        choices=list(ARMS),
        metavar="ARM",
        help=f"arms to run (default: all of {', '.join(ARMS)})",
    )
    parser.add_argument("--targets", type=int, default=1000, help="target poses per arm (default: 1000)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the targets, seeds and restarts")
    parser.add_argument(
        "--tol", type=float, default=1e-6, help="success tolerance, m and rad (default: 1e-6)"
    )
    parser.add_argument("--json", metavar="PATH", help="also write the per-arm figures as JSON")
    arguments = parser.parse_args(argv)
    results = run(arguments.arms, arguments.targets, arguments.seed, arguments.tol, progress=True)
    print(table(results))
    if arguments.json:
        with open(arguments.json, "w") as stream:
            json.dump([result.summary() for result in results], stream, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
