r"""The true extrema of the static torque on a planar 4R arm's self-motion manifold.

This is the referee of the studies: it shares no code with redik's tasks,
methods or solver, and no Pinocchio. For an end-effector target ``p0`` the
configurations with ``p(q) = p0`` form a 2-D manifold. Fix the directions of
two links; the other two, a consecutive *pair*, then span what is left in
closed form (a 2R inverse with two elbow branches) wherever that span is
between ``|d_a - d_b|`` and ``d_a + d_b``. Every configuration on the
manifold is one of these, so each pair gives a chart of the whole manifold,
singular only where the pair is stretched or folded.

The global extremum of

$$
|\tau|, \qquad \tau_i = (p_0 - o_i) \times f,
$$

(the torques of a world-fixed force ``f`` at the tip: the paper's secondary
task, Section 6, for any planar force; ``o_i`` is joint i) is found by a
dense grid over the torus of the directions of links 1 and 2, both branches,
then a derivative-free local refinement of the best grid cells. Each cell is
refined in the chart where it is farthest from a fold, and moves on to
another chart if it runs into one, so that extrema near or on a fold (where
the branches meet) are found as accurately as any other.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput

#: Link lengths of the paper's arm (Fig. 2), in metres.
PAPER_LINKS: tuple[float, float, float, float] = (1.0, 0.9, 0.8, 0.7)

# The local refinement is a pattern search on a (_ZOOM_POINTS x _ZOOM_POINTS)
# window of a given half-width around each candidate: it moves to the best
# window point, and halves the window when the center is already the best, down
# to _FINAL_SPACING rad. After a change of chart it starts again from
# _RESTART_SPACING.
_ZOOM_POINTS = 5
_FINAL_SPACING = 1e-10
_MAX_ZOOMS = 2000
_RESTART_SPACING = 1e-3
_MAX_CHART_CHANGES = 8


@dataclass(frozen=True)
class Extremum:
    """The extreme torque norm on a self-motion manifold and where it is attained."""

    q: np.ndarray
    """(4,) a configuration that attains it, angles in (-pi, pi]."""
    torque_norm: float
    """|tau(q)| in N m (per newton of force, for a unit force)."""


def wrap(angles: ArrayLike) -> np.ndarray:
    """Angles mapped into (-pi, pi]."""
    return np.pi - np.mod(np.pi - np.asarray(angles, dtype=float), 2.0 * np.pi)


def joint_positions(q: ArrayLike, links: ArrayLike = PAPER_LINKS) -> np.ndarray:
    """Forward kinematics of eq. (30): the base, each later joint and the tip.

    Args:
        q: joint angles (..., 4).
        links: link lengths (4,).

    Returns:
        (..., 5, 2) the points o_1 = 0, o_2, o_3, o_4 and the tip p.
    """
    q = np.asarray(q, dtype=float)
    lengths = np.asarray(links, dtype=float)
    absolute = np.cumsum(q, axis=-1)
    segments = np.stack([lengths * np.cos(absolute), lengths * np.sin(absolute)], axis=-1)
    points = np.cumsum(segments, axis=-2)
    return np.concatenate([np.zeros((*q.shape[:-1], 1, 2)), points], axis=-2)


def static_torques(q: ArrayLike, force: ArrayLike, links: ArrayLike = PAPER_LINKS) -> np.ndarray:
    """tau = J_P^T f of a planar force f (2,) at the tip, (..., 4) from q (..., 4)."""
    points = joint_positions(q, links)
    lever = points[..., -1:, :] - points[..., :-1, :]
    force = np.asarray(force, dtype=float)
    return lever[..., 0] * force[1] - lever[..., 1] * force[0]


def self_motion(
    target: ArrayLike, free_angles: ArrayLike, pair: int = 2, links: ArrayLike = PAPER_LINKS
) -> tuple[np.ndarray, np.ndarray]:
    """The configurations with p(q) = target, from the directions of two links.

    The two links ``pair`` and ``pair + 1`` (0-based) are closed in form: the
    other two links have the given absolute directions, and the pair spans
    what is left between them, on either elbow branch. The chart is singular
    only where the pair is stretched or folded (``q[pair + 1]`` is 0 or pi).

    Args:
        target: the tip position p0 (2,).
        free_angles: absolute directions (..., 2) of the two links outside
            the pair, in chain order.
        pair: the first link of the closed-form pair, 0, 1 or 2.
        links: link lengths (4,).

    Returns:
        ``q`` (..., 2, 4), one configuration per elbow branch (the pair's
        relative angle >= 0 first), and ``feasible`` (..., 2), where the pair
        reaches; q is NaN elsewhere.
    """
    branches = [_branch(target, free_angles, pair, links, bend) for bend in (1.0, -1.0)]
    return np.stack([q for q, _ in branches], axis=-2), np.stack([ok for _, ok in branches], axis=-1)


def _branch(
    target: ArrayLike, free_angles: ArrayLike, pair: int, links: ArrayLike, bend: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """One elbow branch of [`self_motion`][]: ``bend`` is +1 or -1, or an array of them.

    Returns ``q`` (..., 4) and ``feasible`` (...).
    """
    lengths = np.asarray(links, dtype=float)
    free_angles = np.asarray(free_angles, dtype=float)
    free = [link for link in range(4) if link not in (pair, pair + 1)]
    span = np.asarray(target, dtype=float) - sum(
        lengths[link] * np.stack([np.cos(free_angles[..., k]), np.sin(free_angles[..., k])], axis=-1)
        for k, link in enumerate(free)
    )
    first, second = lengths[pair], lengths[pair + 1]
    cos_elbow = (np.sum(span**2, axis=-1) - first**2 - second**2) / (2.0 * first * second)
    # A hair of slack keeps the exact folds (cos = +-1 up to rounding) on the manifold.
    reachable = np.abs(cos_elbow) <= 1.0 + 1e-12
    angle = np.asarray(bend) * np.arccos(np.clip(np.where(reachable, cos_elbow, np.nan), -1.0, 1.0))
    heading = np.arctan2(span[..., 1], span[..., 0])
    directions = [np.empty(0)] * 4
    directions[free[0]], directions[free[1]] = free_angles[..., 0], free_angles[..., 1]
    directions[pair] = heading - np.arctan2(second * np.sin(angle), first + second * np.cos(angle))
    directions[pair + 1] = directions[pair] + angle
    absolute = np.stack(directions, axis=-1)
    return np.concatenate([absolute[..., :1], np.diff(absolute, axis=-1)], axis=-1), reachable


def reach(links: ArrayLike = PAPER_LINKS) -> tuple[float, float]:
    """Inner and outer radius of the reachable annulus of a planar chain.

    The tip reaches every distance from ``max(0, 2 max(d) - sum(d))`` (the
    longest link folded back against all the others) to ``sum(d)``.
    """
    lengths = np.asarray(links, dtype=float)
    return max(0.0, 2.0 * float(lengths.max()) - float(lengths.sum())), float(lengths.sum())


def torque_extremum(
    target: ArrayLike,
    force: ArrayLike = (0.0, 1.0),
    links: ArrayLike = PAPER_LINKS,
    *,
    maximum: bool = False,
    grid: int = 256,
    candidates: int = 6,
) -> Extremum:
    """The global minimum (or maximum) of |tau| over all q with p(q) = target.

    Args:
        target: the tip position p0 (2,), in metres.
        force: the planar force f (2,) at the tip.
        links: link lengths (4,).
        maximum: find the maximum instead of the minimum.
        grid: grid points per axis of the torus of link directions.
        candidates: how many of the best grid local extrema of each branch
            are refined; more guard against nearly equal, distant basins.

    Raises:
        InvalidInput: the target is outside the reachable annulus.
    """
    return torque_extrema(
        np.asarray(target, dtype=float)[None], force, links, maximum=maximum, grid=grid, candidates=candidates
    )[0]


def torque_extrema(
    targets: ArrayLike,
    force: ArrayLike = (0.0, 1.0),
    links: ArrayLike = PAPER_LINKS,
    *,
    maximum: bool = False,
    grid: int = 256,
    candidates: int = 6,
) -> list[Extremum]:
    """[`torque_extremum`][] of several targets (T, 2), with their refinements run together.

    Each target gets exactly the result it gets alone: every refinement step is
    elementwise, a target stops changing charts when its own candidates stop
    improving, and batching only shares the cost of each numpy call between
    targets.
    """
    points = [_checked_target(target, links) for target in np.asarray(targets, dtype=float)]
    sign = -1.0 if maximum else 1.0

    def objective(
        pair: int, free_angles: np.ndarray, where: np.ndarray, bend: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """sign |tau| (inf where the pair does not reach) and q: both branches, or the ``bend`` one."""
        if bend is None:
            q, feasible = self_motion(where, free_angles, pair, links)
        else:
            q, feasible = _branch(where, free_angles, pair, links, bend)
        value = sign * np.linalg.norm(static_torques(q, force, links), axis=-1)
        return np.where(feasible, value, np.inf), q

    # A grid over the directions of links 1 and 2 (the chart that closes links 3, 4).
    spacing = 2.0 * np.pi / grid
    axis = -np.pi + spacing * np.arange(grid)
    mesh = np.stack(np.meshgrid(axis, axis, indexing="ij"), axis=-1)
    seeds, owners = [], []
    for index, target in enumerate(points):
        values, configurations = objective(2, mesh, target)  # (grid, grid, 2), (grid, grid, 2, 4)
        # Local extrema of the grid, neighbours taken around the torus.
        neighbours = [np.roll(values, (di, dj), axis=(0, 1)) for di in (-1, 0, 1) for dj in (-1, 0, 1)]
        local = np.isfinite(values) & (values <= np.min(neighbours, axis=0))
        found = 0
        for side in (0, 1):
            rows, cols = np.nonzero(local[..., side])
            for k in np.argsort(values[rows, cols, side])[:candidates]:
                seeds.append(configurations[rows[k], cols[k], side])
                found += 1
        if not found:  # the manifold is thinner than the grid everywhere
            raise InvalidInput(
                f"target {target.tolist()} is too close to the workspace boundary for grid={grid}"
            )
        owners += [index] * found
    # Refine each seed in the chart whose closed-form pair is farthest from a fold,
    # where |tau| is smooth in the chart's two angles. A search that ends on a fold
    # of its chart has met the other branch there: it goes on in another chart.
    q = np.array(seeds)
    owner = np.array(owners)
    where = np.array(points)[owner]
    values = np.full(len(q), np.inf)
    spacings = np.full(len(q), spacing)
    searching = np.ones(len(points), dtype=bool)
    for _ in range(_MAX_CHART_CHANGES):
        rows = np.flatnonzero(searching[owner])
        charts = np.argmax(np.abs(np.sin(q[rows, 1:])), axis=1)
        improved = np.zeros(len(q), dtype=bool)
        for pair in np.unique(charts):
            group = rows[charts == pair]
            free = [link for link in range(4) if link not in (pair, pair + 1)]
            branch = (wrap(q[group, pair + 1]) < 0).astype(int)
            centers = np.cumsum(q[group], axis=1)[:, free]
            new_values, new_q = _pattern_search(
                objective, int(pair), centers, branch, spacings[group], where[group]
            )
            improved[group] = new_values < values[group] - _FINAL_SPACING**2
            values[group], q[group] = new_values, new_q
        # Later rounds start from a finished point: a small window is enough.
        spacings[rows] = _RESTART_SPACING
        searching &= np.bincount(owner, weights=improved, minlength=len(points)) > 0
        if not searching.any():
            break
    extrema = []
    for index in range(len(points)):
        mine = np.flatnonzero(owner == index)
        winner = mine[int(np.argmin(values[mine]))]
        extrema.append(Extremum(wrap(q[winner]), float(sign * values[winner])))
    return extrema


def _checked_target(target: np.ndarray, links: ArrayLike) -> np.ndarray:
    if target.shape != (2,) or not np.all(np.isfinite(target)):
        raise InvalidInput(f"target must be a finite planar point (x, y), got {target!r}")
    inner, outer = reach(links)
    if not inner <= float(np.hypot(*target)) <= outer:
        raise InvalidInput(
            f"target {target.tolist()} is at distance {np.hypot(*target):.4f} from the base, "
            f"outside the reachable annulus [{inner:.4f}, {outer:.4f}]"
        )
    return target


def _pattern_search(
    objective: Callable[..., tuple[np.ndarray, np.ndarray]],
    pair: int,
    centers: np.ndarray,
    branch: np.ndarray,
    spacings: np.ndarray,
    targets: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Refine (k, 2) chart points on given branches (k,) from window half-widths (k,), at targets (k, 2).

    Returns the k refined values and configurations (k, 4). Each step looks
    only at the candidates still refining, on their own branch.
    """
    centers, spacings = centers.copy(), spacings.copy()
    bends = np.where(branch == 0, 1.0, -1.0)
    offsets = np.linspace(-1.0, 1.0, _ZOOM_POINTS)
    window = np.stack(np.meshgrid(offsets, offsets, indexing="ij"), axis=-1).reshape(-1, 2)
    window = np.concatenate([np.zeros((1, 2)), window])  # the center first: argmin keeps it on ties
    for _ in range(_MAX_ZOOMS):
        active = np.flatnonzero(spacings > _FINAL_SPACING)
        if not active.size:
            break
        points = centers[active, None, :] + spacings[active, None, None] * window[None]
        values, _ = objective(pair, points, targets[active, None, :], bends[active, None])  # (a, points)
        best = np.argmin(values, axis=1)
        moved = best > 0
        # Move while a window point improves; halve the window when the center is best.
        centers[active[moved]] = points[np.flatnonzero(moved), best[moved]]
        spacings[active[~moved]] /= 2.0
    return objective(pair, centers, targets, bends)
