r"""The paper's "series of additional experiments": targets across the workspace.

Section 6 ends: "the end effector positions were changed throughout the
workspace and different initial estimations were examined ... [the proposed
approach's] potential to locate the absolute optimum was consistently greater
than that of the standard approach". This study measures that claim. For each
target p0 it finds the true global minimum of |tau| on the self-motion
manifold with [`ground_truth`][redik.experiments.ground_truth] (independent of the
methods), then runs every method from the same random initial guesses with
the paper's gains and compares where each one stops.

A run *finds the global minimum* when it ends on the manifold (|p - p0| <=
1e-6 m) with |tau| <= 1.01 min |tau|. Its *cost ratio* is |tau| / min |tau| on
the manifold, and +inf for a run that does not end on it (so it counts as
worse than any run that does).
"""

from __future__ import annotations

import contextlib
import ctypes
import dataclasses
import math
import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Iterator, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike

import redik

from .ground_truth import PAPER_LINKS, reach, torque_extrema
from .paper import FORCE, Gains, paper_tasks

#: Each method with the paper's gains: (a) and task priority at the first pair
#: of Fig. 3, (b) at the first pair of Fig. 4, and (a) again at (b)'s gains,
#: which separates the method from the step size.
PAPER_GAINS: tuple[Gains, ...] = (
    Gains("best", 0.5, 0.25),
    Gains("gradient", 0.05, 0.025),
    Gains("priority", 0.5, 0.25),
    Gains("best", 0.05, 0.025),
)
#: Each method with the line search of [`redik.solvers.runs`][redik.solvers.runs], started at the
#: Gauss-Newton step (kp = ks = 1) and corrected onto the manifold at every trial, its damping
#: adapting (the default); then best projection's with a damping that does not adapt: none,
#: which crawls where J_S Z is nearly singular (far from the base), and 0.1, which bounds the
#: steps there at the price of shorter ones everywhere.
LINE_SEARCH_GAINS: tuple[Gains, ...] = (
    *(Gains(method, 1.0, 1.0, "line_search") for method in ("best", "gradient", "priority")),
    Gains("best", 1.0, 1.0, "line_search", adapt=False),
    Gains("best", 1.0, 1.0, "line_search", damping=0.1, adapt=False),
)
#: A run within this share of the global minimum has found it.
GLOBAL_TOLERANCE = 0.01
#: A run whose primary residual ends above this (in metres) has left the task.
PRIMARY_TOLERANCE = 1e-6


@dataclass(frozen=True)
class WorkspaceSetting:
    """How large the study is.

    Attributes:
        targets: number of targets, spread evenly over the reachable annulus.
        starts: random initial guesses per target, shared by every method.
        max_iter: iteration cap of each run. Raising it from 10000 to 30000
            in the full study converges 1 more run of 4000 (at 28806
            iterations); the others that reach the cap circle in a limit cycle.
        margin: share of the outer radius kept clear of the workspace
            boundaries, where the manifold shrinks to a point and J_P is
            singular (an inner radius of 0, as on the paper's arm, is no boundary).
        seed: seed of the initial guesses.
        chunk: targets per work unit; a unit takes seconds, so process startup
            (importing redik and loading the robot) does not dominate.
        gains: the methods and gains to compare.
    """

    targets: int = 200
    starts: int = 5
    max_iter: int = 10_000
    margin: float = 0.02
    seed: int = 0
    chunk: int = 5
    gains: tuple[Gains, ...] = field(default=PAPER_GAINS)


#: The full study of ``redik paper``.
FULL = WorkspaceSetting()
#: A small version for tests and ``--quick``.
QUICK = WorkspaceSetting(targets=8, starts=2, chunk=2)
#: The full study again, every method with the line search (same targets, starts and ground truth),
#: at most 1000 accepted steps a run: a step costs several evaluations (trials and corrections),
#: so the runs of both studies get a budget of the same order of kinematics evaluations.
FULL_LINE_SEARCH = dataclasses.replace(FULL, gains=LINE_SEARCH_GAINS, max_iter=1000)
#: Its small version.
QUICK_LINE_SEARCH = dataclasses.replace(QUICK, gains=LINE_SEARCH_GAINS, max_iter=1000)


def spread_targets(count: int, margin: float = 0.02, links: ArrayLike = PAPER_LINKS) -> np.ndarray:
    """``count`` targets (count, 2) spread evenly over the reachable annulus.

    A sunflower pattern: the k-th point at the golden angle from the last, at
    the radius that leaves the same area to every point, between the inner
    and outer radius of [`reach`][redik.experiments.ground_truth.reach], each
    moved ``margin`` times the outer radius inwards (the inner one only if
    it is a boundary, > 0).
    """
    inner, outer = reach(links)
    low, high = (inner + margin * outer if inner > 0.0 else 0.0), outer * (1.0 - margin)
    share = (np.arange(count) + 0.5) / count
    radius = np.sqrt(low**2 + share * (high**2 - low**2))
    angle = np.arange(count) * math.pi * (3.0 - math.sqrt(5.0))
    return np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1)


#: How much more a target at the rim costs than one near the base, per unit of radius beyond half the
#: reach, at fixed gains: the far runs circle in limit cycles up to ``max_iter`` more often. Measured on
#: 2026-12-21 over the 40 work units of [`FULL`][] (the compiled core, CPU time per unit): flat within
#: 15 % up to half the reach, then rising to 2.65 times the near targets' cost at the rim. With a line
#: search the cost does not grow with the radius (every unit within 15 % of the near ones' mean).
FAR_COST_SLOPE = 3.6


def expected_costs(setting: WorkspaceSetting) -> np.ndarray:
    """(targets,) the expected cost of each target's work, relative to a target near the base.

    The progress bar weighs each work unit by these, so that its estimate of the time left holds
    from the first units on, which are the costliest ([`run_study`][] sends the outermost first).
    The growth with the radius is `FAR_COST_SLOPE`, scaled by the share of fixed-gain settings.
    """
    share = np.linalg.norm(spread_targets(setting.targets, setting.margin), axis=1) / reach(PAPER_LINKS)[1]
    fixed = np.mean([gains.step_control == "fixed" for gains in setting.gains])
    return 1.0 + fixed * FAR_COST_SLOPE * np.clip(share - 0.5, 0.0, None)


def initial_guesses(setting: WorkspaceSetting, target_index: int) -> np.ndarray:
    """The (starts, 4) random initial guesses of one target, uniform on [-pi, pi)^4."""
    rng = np.random.default_rng([setting.seed, target_index])
    return rng.uniform(-math.pi, math.pi, size=(setting.starts, 4))


@dataclass(frozen=True)
class TargetRuns:
    """Everything measured at some targets; arrays are (gains, targets, starts) unless noted."""

    indices: np.ndarray
    """(targets,) positions in the study's target list."""
    minimum: np.ndarray
    """(targets,) the true global minimum of |tau|."""
    minimiser: np.ndarray
    """(targets, 4) where it is attained."""
    torque_norm: np.ndarray
    primary_error: np.ndarray
    iterations: np.ndarray
    converged: np.ndarray
    final_q: np.ndarray
    """(gains, targets, starts, 4)."""
    spectral_radius: np.ndarray
    """(gains, targets) of the iteration map at the global minimum; NaN where the
    minimum is not a fixed point of the method (or the method runs a line search)."""
    evaluations: np.ndarray
    """Kinematics evaluations of each run (a line search's trials and corrections included)."""


#: At a fixed point the secondary step (kp = 0, ks = 1) is at most this share of the
#: unprojected step J_S^+ tau. At the 200 global minima of the full study it is below
#: 1.2e-5 for (a) (rounding of the minimiser, amplified where J_S Z is ill-conditioned)
#: and above 0.02 for (b).
FIXED_POINT_SHARE = 1e-4


def fixed_point_radius(
    primary: redik.PositionTask, secondary: redik.StaticTorqueTask, q: np.ndarray, gains: Gains
) -> float:
    """Spectral radius of the iteration map q -> q + dq(q) at q, or NaN if q is no fixed point.

    q must be on the manifold. Below 1 the iteration converges to q from close
    enough; above 1 no run settles there, whatever its start. The (4, 4)
    Jacobian of the map comes from central differences of the step.
    """
    if gains.step_control != "fixed":
        return float("nan")  # a line search is no fixed map of q
    unprojected = np.linalg.lstsq(secondary.jacobian(q), secondary.residual(q), rcond=None)[0]
    secondary_step = redik.step(
        primary, secondary, q, method=gains.method, kp=0.0, ks=1.0, damping=gains.damping
    ).dq
    if np.linalg.norm(secondary_step) > FIXED_POINT_SHARE * np.linalg.norm(unprojected):
        return float("nan")
    stack = redik.Stack(
        [primary, secondary], method=gains.method, kp=gains.kp, ks=gains.ks, damping=gains.damping
    )
    delta = 1e-6
    columns = [
        (
            2.0 * delta * direction
            + stack.step(q + delta * direction).dq
            - stack.step(q - delta * direction).dq
        )
        / (2.0 * delta)
        for direction in np.eye(q.size)
    ]
    return float(np.abs(np.linalg.eigvals(np.stack(columns, axis=1))).max())


#: The ground truth of some targets: min |tau| (targets,) and where it is attained (targets, 4).
GroundTruth = tuple[np.ndarray, np.ndarray]


def solve_targets(
    setting: WorkspaceSetting, indices: Sequence[int], truth: GroundTruth | None = None
) -> TargetRuns:
    """The ground truth and every run at some of the study's targets (one work unit).

    A module-level function of picklable arguments, so that any executor
    (processes, Dask, Ray) can run it. ``truth``, the ground truth of these
    targets if a study of the same targets found it already, is not searched again.
    """
    targets = spread_targets(setting.targets, setting.margin)
    hand, torque = paper_tasks()
    shape = (len(setting.gains), len(indices), setting.starts)
    torque_norm, primary_error = np.empty(shape), np.empty(shape)
    iterations, converged = np.empty(shape, dtype=np.int64), np.empty(shape, dtype=bool)
    evaluations = np.empty(shape, dtype=np.int64)
    final_q = np.empty((*shape, 4))
    if truth is None:
        extrema = torque_extrema(targets[list(indices)], FORCE[:2], PAPER_LINKS)
        truth = np.array([e.torque_norm for e in extrema]), np.array([e.q for e in extrema])
    minimum, minimiser = (np.array(part, dtype=float) for part in truth)
    spectral_radius = np.empty((len(setting.gains), len(indices)))
    for t in range(len(indices)):
        hand.target = targets[indices[t]]
        for g, gains in enumerate(setting.gains):
            spectral_radius[g, t] = fixed_point_radius(hand, torque, minimiser[t], gains)
    # Every run of the unit, one batch per method: target t's starts are rows t * starts ...
    seeds = np.concatenate([initial_guesses(setting, index) for index in indices])
    unit_targets = [targets[index] for index in indices for _ in range(setting.starts)]
    for g, gains in enumerate(setting.gains):
        batch = redik.solve_batch(
            hand, torque, seeds, targets=unit_targets, method=gains.method, kp=gains.kp, ks=gains.ks,
            max_iter=setting.max_iter, step_control=gains.control, damping=gains.damping,
        )  # fmt: skip
        for row, q in enumerate(batch.q):
            t, s = divmod(row, setting.starts)
            hand.target = unit_targets[row]
            torque_norm[g, t, s] = np.linalg.norm(torque.residual(q))
            primary_error[g, t, s] = np.linalg.norm(hand.residual(q))
        iterations[g] = batch.iterations.reshape(len(indices), setting.starts)
        evaluations[g] = batch.evaluations.reshape(len(indices), setting.starts)
        converged[g] = batch.converged.reshape(len(indices), setting.starts)
        final_q[g] = batch.q.reshape(len(indices), setting.starts, 4)
    return TargetRuns(
        np.asarray(indices),
        minimum,
        minimiser,
        torque_norm,
        primary_error,
        iterations,
        converged,
        final_q,
        spectral_radius,
        evaluations,
    )


@dataclass(frozen=True)
class MethodStatistics:
    """How one method with one pair of gains did over the whole study."""

    gains: Gains
    global_rate: float
    """Share of runs that found the global minimum."""
    median_iterations: float
    """Median iterations of all runs (capped ones count max_iter)."""
    median_evaluations: float
    """Median kinematics evaluations of all runs (one per iteration at fixed gains)."""
    median_cost_ratio: float
    """Median of |tau| / min |tau| (+inf for runs that left the manifold)."""
    converged_rate: float
    """Share of runs that converged (primary met and the step vanished)."""
    on_manifold_rate: float
    """Share of runs that ended with |p - p0| <= PRIMARY_TOLERANCE."""
    target_rate: float
    """Share of targets where at least one start found the global minimum."""
    max_converged_iterations: int
    """The most iterations any converged run needed (compare with max_iter)."""
    minimum_fixed_rate: float
    """Share of targets whose global minimum is a fixed point of the method."""
    minimum_stable_rate: float
    """Share of targets whose global minimum is a stable fixed point (spectral radius < 1)."""

    def as_dict(self) -> dict[str, float | str]:
        """The statistics for summary.json."""
        return {
            "method": self.gains.method,
            "kp": self.gains.kp,
            "ks": self.gains.ks,
            "step_control": self.gains.step_control,
            "damping": self.gains.damping,
            "adapt": self.gains.adapt,
            "global_rate": self.global_rate,
            "median_iterations": self.median_iterations,
            "median_evaluations": self.median_evaluations,
            "median_cost_ratio": self.median_cost_ratio,
            "converged_rate": self.converged_rate,
            "on_manifold_rate": self.on_manifold_rate,
            "target_rate": self.target_rate,
            "max_converged_iterations": self.max_converged_iterations,
            "minimum_fixed_rate": self.minimum_fixed_rate,
            "minimum_stable_rate": self.minimum_stable_rate,
        }


@dataclass(frozen=True)
class WorkspaceStudy:
    """The whole study: targets, ground truth and every run."""

    setting: WorkspaceSetting
    targets: np.ndarray
    """(targets, 2) the targets p0, in metres."""
    runs: TargetRuns
    elapsed: float
    """Wall-clock seconds the study took."""

    def cost_ratio(self, gains: int) -> np.ndarray:
        """(targets, starts) |tau| / min |tau|, +inf for runs that left the manifold."""
        ratio = self.runs.torque_norm[gains] / self.runs.minimum[:, None]
        return np.where(self.runs.primary_error[gains] <= PRIMARY_TOLERANCE, ratio, np.inf)

    def found_global(self, gains: int) -> np.ndarray:
        """(targets, starts) whether each run found the global minimum."""
        return self.cost_ratio(gains) <= 1.0 + GLOBAL_TOLERANCE

    def statistics(self) -> list[MethodStatistics]:
        """One [`MethodStatistics`][] per entry of ``setting.gains``."""
        return [
            MethodStatistics(
                gains,
                global_rate=float(self.found_global(g).mean()),
                median_iterations=float(np.median(self.runs.iterations[g])),
                median_evaluations=float(np.median(self.runs.evaluations[g])),
                median_cost_ratio=float(np.median(self.cost_ratio(g))),
                converged_rate=float(self.runs.converged[g].mean()),
                on_manifold_rate=float((self.runs.primary_error[g] <= PRIMARY_TOLERANCE).mean()),
                target_rate=float(self.found_global(g).any(axis=1).mean()),
                max_converged_iterations=int(self.runs.iterations[g][self.runs.converged[g]].max(initial=0)),
                minimum_fixed_rate=float(np.isfinite(self.runs.spectral_radius[g]).mean()),
                minimum_stable_rate=float((self.runs.spectral_radius[g] < 1.0).mean()),
            )
            for g, gains in enumerate(self.setting.gains)
        ]

    def global_rate_by_starts(self, gains: int) -> list[float]:
        """Share of targets where the best of K starts finds the global minimum, for K = 1 .. starts.

        The expectation over every choice of K of the study's starts: a target
        where m of its n starts find the minimum is missed by K of them with
        probability C(n - m, K) / C(n, K). ``solve(..., starts=K)`` keeps the
        best of K starts this way.
        """
        found = self.found_global(gains).sum(axis=1)
        starts = self.setting.starts
        return [
            float(np.mean([1.0 - math.comb(starts - m, k) / math.comb(starts, k) for m in found]))
            for k in range(1, starts + 1)
        ]

    def agreement(self, first: int, second: int, tol: float = 1e-6) -> tuple[float, float]:
        """How often two entries of ``setting.gains`` stop at the same q (within tol).

        Returns the share over all runs, and over the runs that both converged.
        """
        gap = np.abs(self.runs.final_q[first] - self.runs.final_q[second]).max(axis=-1)
        both = self.runs.converged[first] & self.runs.converged[second]
        return float((gap <= tol).mean()), float((gap[both] <= tol).mean())


def _truth_of(study: WorkspaceStudy | None, unit: list[int]) -> GroundTruth | None:
    """The ground truth of a unit's targets in a study of the same targets, or None."""
    if study is None:
        return None
    return study.runs.minimum[unit], study.runs.minimiser[unit]


def _merge(parts: list[TargetRuns]) -> TargetRuns:
    parts = sorted(parts, key=lambda part: int(part.indices[0]))
    by_target = ("indices", "minimum", "minimiser")
    by_gains = (
        "torque_norm",
        "primary_error",
        "iterations",
        "converged",
        "final_q",
        "spectral_radius",
        "evaluations",
    )
    return TargetRuns(
        **{name: np.concatenate([getattr(p, name) for p in parts]) for name in by_target},
        **{name: np.concatenate([getattr(p, name) for p in parts], axis=1) for name in by_gains},
    )


def default_executor(workers: int | None = None) -> ProcessPoolExecutor:
    """A process pool over ``workers`` processes (default: one per core), started by spawn.

    Spawn rather than fork: a process that has run the parallel kernel of
    ``solve_batch`` holds OpenMP threads, which a fork cannot carry over.
    On Linux each worker ends with the process that started it, even when
    that one is killed outright (SIGKILL), instead of living on as an orphan.
    """
    return ProcessPoolExecutor(
        max_workers=workers or os.cpu_count(),
        mp_context=multiprocessing.get_context("spawn"),
        initializer=_end_with_parent,
        initargs=(os.getpid(),),
    )


@contextlib.contextmanager
def worker_pool(workers: int | None = None) -> Iterator[ProcessPoolExecutor]:
    """A [`default_executor`][] for the ``with`` block, whose workers end with it.

    When the block ends by an exception (Ctrl-C among them), the running work
    units are not waited for: the workers are terminated.
    """
    pool = default_executor(workers)
    try:
        yield pool
    except BaseException:
        # ProcessPoolExecutor has no public way to stop running work before Python 3.14
        # (terminate_workers); shutdown alone would wait for every running unit.
        for process in list(getattr(pool, "_processes", {}).values()):
            process.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown()


def _end_with_parent(parent: int) -> None:
    """Ask Linux to send this worker SIGTERM when its parent dies (prctl PR_SET_PDEATHSIG)."""
    if sys.platform.startswith("linux"):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # 1 = PR_SET_PDEATHSIG
    if os.getppid() != parent:  # the parent died before the request took effect
        os._exit(1)


def run_study(
    setting: WorkspaceSetting = FULL,
    executor: Executor | None = None,
    progress: bool = True,
    truth: WorkspaceStudy | None = None,
) -> WorkspaceStudy:
    """Run the study, one work unit of ``setting.chunk`` targets per task.

    Args:
        setting: the size of the study (`FULL` or `QUICK`, or your own).
        executor: where the work units run. By default a process pool over the
            machine's cores, shut down at the end; pass any
            `concurrent.futures.Executor` (a Dask ``client.get_executor()``,
            a Ray or thread pool) to run them elsewhere. It is not shut down.
        progress: show a tqdm progress bar, each work unit weighed by its
            [`expected_costs`][], with the number of targets done beside it.
        truth: a study of the same targets, whose ground truth this one reuses
            instead of searching it again (the minima do not depend on the methods).
    """
    from tqdm import tqdm

    if setting.targets < 1 or setting.starts < 1 or setting.chunk < 1:
        raise redik.InvalidInput(f"targets, starts and chunk must be >= 1, got {setting}")
    targets = spread_targets(setting.targets, setting.margin)
    if truth is not None and not np.array_equal(truth.targets, targets):
        raise redik.InvalidInput("truth must be a study of the same targets (targets and margin)")
    # The outermost targets first: the targets go outwards with their index, and at fixed gains the far
    # ones take up to 2.7 times longer (more limit cycles run to the cap; expected_costs), so a pool that
    # gets them last ends with one worker busy and the others idle. The results are merged by index.
    units = [
        list(range(start, min(start + setting.chunk, setting.targets)))
        for start in reversed(range(0, setting.targets, setting.chunk))
    ]
    costs = expected_costs(setting)
    # Percent of the expected cost. Smoothing 0 estimates the time left from the mean rate since the
    # start, not from the last few units: they are few, and they end in bursts.
    bar_format = "{desc}: {percentage:3.0f}%|{bar}| [{elapsed}<{remaining}{postfix}]"
    begin = time.perf_counter()
    with contextlib.nullcontext(executor) if executor is not None else worker_pool() as pool:
        futures: list[Future[TargetRuns]] = [
            pool.submit(solve_targets, setting, unit, _truth_of(truth, unit)) for unit in units
        ]
        parts = []
        with tqdm(
            total=100.0, desc="workspace", bar_format=bar_format, smoothing=0.0, disable=not progress
        ) as bar:
            bar.set_postfix_str(f"0/{setting.targets} targets", refresh=False)
            for future in as_completed(futures):
                parts.append(future.result())
                solved = np.concatenate([part.indices for part in parts])
                spent = 100.0 if solved.size == setting.targets else 100.0 * costs[solved].sum() / costs.sum()
                bar.set_postfix_str(f"{solved.size}/{setting.targets} targets", refresh=False)
                bar.update(float(spent) - bar.n)
    return WorkspaceStudy(setting, targets, _merge(parts), time.perf_counter() - begin)
