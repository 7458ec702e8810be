"""Matplotlib figures of the study: Figs. 3-6 of the paper and the workspace study.

Each function returns a `matplotlib.figure.Figure` (no pyplot state);
the caller saves or shows it. Colours are fixed per method in every figure:
(a) best projection blue, (b) gradient projection red, task priority black
and dotted, drawn over (a), which it equals for A = I.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Literal

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..resolve.methods import Method
from .ground_truth import PAPER_LINKS, joint_positions
from .paper import (
    FIG3,
    FIG4,
    FIG6_KP,
    STEP_SIZES,
    TARGET,
    Gains,
    PaperStudy,
    PrintedCheck,
    angular_distance,
    normalised,
)
from .workspace import WorkspaceStudy

COLORS = {"best": "tab:blue", "gradient": "tab:red", "priority": "black"}
NAMES = {"best": "(a) best projection", "gradient": "(b) gradient projection", "priority": "task priority"}
METHODS: tuple[Method, ...] = ("best", "gradient", "priority")
_Place = Literal["best", "upper right", "lower left", "lower right", "center right"]
_NORMS = (
    ("e_p", "-", "$e_p = |p - p_0|$"),
    ("e_q", "--", "$e_q = |q - q_m|$"),
    ("e_tau", "-.", r"$e_\tau = |\tau|$"),
)


def _gains(gains: Gains, separator: str = ", ") -> str:
    damped = f"{separator}damping {gains.damping:g}" if gains.damping else ""
    if gains.step_control == "line_search":
        if not gains.adapt:
            return (
                f"line search{separator}"
                + (f"damping {gains.damping:g}" if gains.damping else "undamped")
                + ("\n" if separator == "\n" else " ")
                + "(fixed)"
            )
        return "line search" + damped
    return f"$k_P$ = {gains.kp:g}{separator}$k_S$ = {gains.ks:g}" + damped


def _style(method: str) -> dict[str, Any]:
    if method == "priority":
        return {"color": COLORS[method], "ls": ":", "lw": 1.3}
    return {"color": COLORS[method], "ls": "-", "lw": 2.2}


def _finish(axis: Axes, title: str, xlabel: str, ylabel: str, legend: _Place | None = "best") -> None:
    axis.set_title(title, fontsize=10)
    axis.set_xlabel(xlabel)
    axis.set_ylabel(ylabel)
    axis.grid(alpha=0.3)
    if legend is not None:
        axis.legend(fontsize=8, loc=legend, handlelength=3.5)  # long enough to tell "-." from "-"


def _convergence(title: str, study: PaperStudy, pairs: Sequence[Gains]) -> Figure:
    """The normalised norms of eq. (35) against iteration, one panel per gain pair, and e_q(r ks)."""
    method = pairs[0].method
    figure = Figure(figsize=(16, 4.8), layout="constrained")
    axes = figure.subplots(1, len(pairs) + 1)
    for axis, gains in zip(axes, pairs, strict=False):
        run, twin = study.runs[gains.label], study.runs[Gains("priority", gains.kp, gains.ks).label]
        for name, style, label in _NORMS:
            axis.plot(normalised(getattr(run, name)), style, color=COLORS[method], lw=2, label=label)
        axis.plot(normalised(twin.e_tau), ":", color="black", lw=1.3, label=r"task priority, $e_\tau$")
        axis.set_ylim(-0.03, 1.05)
        # The panel spans this method's run; a longer task-priority twin is cut at its edge.
        axis.set_xlim(0, 1.05 * run.result.iterations)
        stop = "converged" if run.result.converged else "stopped"
        _finish(
            axis,
            f"{NAMES[method]}, {_gains(gains)}\n{stop} after {run.result.iterations} iterations, "
            f"$|\\tau|$ = {run.torque_norm:.4f} N m",
            "iteration r",
            "norm / its maximum (-)",
            "upper right",
        )
    shape = axes[-1]
    for gains, width in zip(pairs, (3.0, 1.6), strict=True):
        run = study.runs[gains.label]
        shape.plot(run.pseudo_time, normalised(run.e_q), color=COLORS[method], lw=width, label=_gains(gains))
        if method != "best":
            twin = study.runs[Gains("priority", gains.kp, gains.ks).label]
            shape.plot(twin.pseudo_time, normalised(twin.e_q), ":", color="black", lw=1.3)
    if method != "best":
        shape.plot([], [], ":", color="black", lw=1.3, label="task priority, same gains")
    shape.set_ylim(-0.03, 1.05)
    shape.set_xlim(0, 1.05 * max(study.runs[gains.label].pseudo_time[-1] for gains in pairs))
    _finish(
        shape,
        f"form of $e_q$ against $r\\,k_S$: the curves are at most {study.gap(method):.3f} apart",
        "pseudo-time $r\\,k_S$ (-)",
        "$e_q$ / its maximum (-)",
    )
    figure.suptitle(title)
    return figure


def fig3(study: PaperStudy) -> Figure:
    """Fig. 3: approach (a) at the paper's two gain pairs, task priority beside it."""
    return _convergence(
        "Fig. 3: approach (a), best projection eq. (29), from $q^0$ to $p_0$ = (1.2, 0.9) m, "
        "f = (0, 1) N, A = I",
        study,
        FIG3,
    )


def fig4(study: PaperStudy) -> Figure:
    """Fig. 4: approach (b) at the paper's two gain pairs, task priority at the same gains."""
    return _convergence(
        "Fig. 4: approach (b), gradient projection eq. (28), same setting; "
        "black dotted: task priority (= (a)) at the same gains",
        study,
        FIG4,
    )


def _arm(axis: Axes, q: np.ndarray, label: str, color: str, printed: bool) -> np.ndarray:
    """Draw the arm at q; returns its points (5, 2)."""
    points = joint_positions(q, PAPER_LINKS)
    style: dict[str, Any] = (
        {"ls": "--", "lw": 1.5, "marker": "x"} if printed else {"ls": "-", "lw": 2.6, "marker": "o"}
    )
    axis.plot(points[:, 0], points[:, 1], color=color, ms=5, label=label, **style)
    return points


def _check_text(check: PrintedCheck, name: str) -> str:
    where = "on $p_0$" if check.on_target else f"{check.position_error:.2f} m off $p_0$"
    return f"{name} ({', '.join(check.printed.digits)}): $|\\tau|$ = {check.torque_norm:.3f} N m, {where}"


def fig5(study: PaperStudy) -> Figure:
    """Fig. 5: q_M, q_m, q' and q'' as printed (dashed), beside where our runs are (solid)."""
    printed = {check.printed.name: check for check in study.checks}
    readings = {check.printed.name: check for check in study.readings}
    # Our two (b) end points, by the run that reached each.
    made_by = {
        name: next(g for g in FIG4 if np.array_equal(study.runs[g.label].q, study.points[name]))
        for name in ("q'", "q''")
    }
    figure = Figure(figsize=(13, 13), layout="constrained")
    axes = figure.subplots(2, 2).ravel()
    panels = (
        ("$q_M$, printed as the absolute maximum; our start $q^0$ and the true maximum", "q_M"),
        ("$q_m$, the absolute minimum", "q_m"),
        ("$q'$, where (b) stabilised", "q'"),
        ("$q''$, where (b) stabilised", "q''"),
    )
    drawn = []
    for axis, (title, name) in zip(axes, panels, strict=True):
        if name == "q_M":
            drawn.append(
                _arm(axis, study.points["q0"], _check_text(printed["q0"], "start $q^0$"), "tab:green", False)
            )
            truth = f"true maximum (ground truth): $|\\tau|$ = {study.maximum.torque_norm:.4f} N m"
            drawn.append(_arm(axis, study.maximum.q, truth, "tab:purple", False))
        else:
            run = study.runs[FIG3[0].label] if name == "q_m" else study.runs[made_by[name].label]
            label = (
                f"ours: {NAMES[run.gains.method]}, {_gains(run.gains)}, $|\\tau|$ = {run.torque_norm:.4f} N m"
            )
            if name == "q_m":
                label += "\n(task priority: the same; the true minimum)"
            drawn.append(_arm(axis, run.q, label, COLORS[run.gains.method], False))
        drawn.append(_arm(axis, printed[name].printed.q, _check_text(printed[name], "printed"), "grey", True))
        if name in readings:
            drawn.append(
                _arm(
                    axis, readings[name].printed.q, _check_text(readings[name], "reading"), "tab:orange", True
                )
            )
        if name == "q''":
            # q'' is the one printed end point of (b) that is on p0: iterating it by
            # (b) shows whether the paper's run can have stopped there.
            settled = study.settled[name]
            moved = float(angular_distance(settled.q, printed[name].printed.q))
            text = (
                f"printed {name} iterated by {NAMES[settled.gains.method]}, {_gains(settled.gains)}:\n"
                f"stops {moved:.3f} rad away, $|\\tau|$ = {settled.torque_norm:.4f} N m"
            )
            drawn.append(_arm(axis, settled.q, text, "grey", False))
        axis.plot(*TARGET, marker="*", color="gold", mec="black", ms=17, ls="none", label="target $p_0$")
        axis.plot(0.0, 0.0, marker="s", color="dimgrey", ms=9, ls="none")
        _finish(axis, title, "x (m)", "y (m)", legend=None)
        axis.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.13))
    low, high = (
        np.min([d.min(axis=0) for d in drawn], axis=0) - 0.2,
        np.max([d.max(axis=0) for d in drawn], axis=0) + 0.2,
    )
    for axis in axes:
        axis.set_xlim(low[0], high[0])
        axis.set_ylim(low[1], high[1])
        axis.set_aspect("equal")
    figure.suptitle(
        "Fig. 5: configurations of the 4R arm at $p_0$ = (1.2, 0.9) m; dashed: as printed, solid: ours"
    )
    return figure


def fig6(study: PaperStudy) -> Figure:
    """Fig. 6: |tau + d tau| against ks at q0, q' and q'', and the best ks along the (b) run."""
    figure = Figure(figsize=(13, 10), layout="constrained")
    axes = figure.subplots(2, 2).ravel()
    start_error = next(check for check in study.checks if check.printed.name == "q0").position_error
    titles = {
        "q0": f"at $q^0$ (primary error {start_error:.2f} m, left out: $k_P$ = {FIG6_KP:g})",
        "q'": "at $q'$ = our (b) end point nearest the printed $q'$",
        "q''": "at $q''$ = our other (b) end point",
    }
    for axis, (name, title) in zip(axes, titles.items(), strict=False):
        for method in METHODS:
            best = study.best_steps[name][method]
            where = "no decrease for any $k_S$" if best.ks is None else f"best $k_S$ = {best.ks:.3f}"
            axis.plot(
                STEP_SIZES, study.curves[name][method], label=f"{NAMES[method]}: {where}", **_style(method)
            )
            if best.ks is not None:
                axis.plot(
                    best.ks, best.torque_norm, "o", color=COLORS[method], ms=7 if method != "priority" else 4
                )
        start = study.best_steps[name]["best"].start
        axis.axhline(
            start, color="grey", lw=0.8, ls="--", label=f"$|\\tau|$ = {start:.4f} N m before the step"
        )
        q = ", ".join(f"{v:.3f}" for v in study.points[name])
        _finish(axis, f"{title}\nq = ({q})", "$k_S$ (-)", "$|\\tau + d\\tau|$ (N m)")
    axis = axes[-1]
    for method in METHODS:
        ks = np.array([np.nan if v is None else v for v in study.along[method]], dtype=np.float64)
        axis.plot(
            study.along_iterations,
            ks,
            label=NAMES[method],
            marker="." if method == "gradient" else None,
            **_style(method),
        )
    axis.set_yscale("log")
    _finish(
        axis,
        f"best $k_S$ along the (b) run {FIG4[0].label.split('@')[1]} from $q^0$\n"
        "(gaps: no $k_S$ of (b) decreases $|\\tau|$ there)",
        "iteration r of the run",
        "best $k_S$ (-)",
    )
    figure.suptitle(
        f"Fig. 6: $|\\tau + d\\tau|$ against the step size, $d\\tau = J_S\\,dq$ (linear), $k_P$ = {FIG6_KP:g}"
    )
    return figure


def workspace(study: WorkspaceStudy) -> Figure:
    """The workspace study: where (a) and (b) find the global minimum, and how far off they stop."""
    statistics = study.statistics()
    methods = [s.gains.method for s in statistics]
    figure = Figure(figsize=(14, 11.5), layout="constrained")
    axes = figure.subplots(2, 2)
    # The maps: the first setting of (a) and of (b) in the study.
    for axis, index in ((axes[0, 0], methods.index("best")), (axes[0, 1], methods.index("gradient"))):
        share = study.found_global(index).mean(axis=1)
        points = axis.scatter(
            *study.targets.T, c=share, cmap="viridis", vmin=0, vmax=1, s=30, edgecolor="k", lw=0.3
        )
        stats = statistics[index]
        unstable = study.runs.spectral_radius[index] > 1.0
        if unstable.any():
            label = "global minimum an unstable fixed point (no run can settle there)"
            axis.plot(*study.targets[unstable].T, "x", color="tab:red", ms=9, mew=1.5, ls="none", label=label)
            # Below the map, clear of every target (inside, it hid the ones near its corner).
            axis.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1), frameon=False)
        fixed = (
            f"{stats.minimum_fixed_rate:.0%} of the global minima are fixed points of the method"
            if stats.gains.step_control == "fixed"
            else f"{stats.converged_rate:.1%} of the runs converge"
        )
        axis.set_aspect("equal")
        axis.set_title(
            f"{NAMES[stats.gains.method]}, {_gains(stats.gains)}\nshare of the starts that find the global "
            f"minimum, per target (all runs: {stats.global_rate:.1%})\n{fixed}",
            fontsize=10,
        )
        axis.set_xlabel("target x (m)")
        axis.set_ylabel("target y (m)")
        figure.colorbar(points, ax=axis, label="share of starts within 1 % of min |τ| (-)", shrink=0.85)
    ratios = axes[1, 0]
    for index, stats in enumerate(statistics):
        values = np.sort(study.cost_ratio(index).ravel())
        style = _style(stats.gains.method)
        if stats.gains.method == "best" and (stats.gains.ks < 0.1 or not stats.gains.adapt):
            style = {
                **style,
                "ls": "-." if stats.gains.step_control == "line_search" and not stats.gains.damping else "--",
            }
        ratios.step(
            values,
            np.arange(1, values.size + 1) / values.size,
            where="post",
            label=f"{NAMES[stats.gains.method]}, {_gains(stats.gains)}",
            **style,
        )
    ratios.axvline(1.01, color="grey", lw=0.8, ls="--", label="1 % above the global minimum")
    ratios.set_xscale("log")
    ratios.set_xlim(0.995, 3.0)
    ticks = [1.0, 1.1, 1.25, 1.5, 2.0, 3.0]
    ratios.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ratios.minorticks_off()
    _finish(
        ratios,
        "cumulative share of runs by cost ratio (runs that end off the manifold count as infinite)",
        "cost ratio |τ| / min |τ| at the end of a run (-)",
        "share of runs (-)",
        "lower right",
    )
    bars = axes[1, 1]
    positions = np.arange(len(statistics))
    bars.bar(
        positions - 0.2,
        [s.global_rate for s in statistics],
        0.4,
        color="tab:green",
        label="found the global minimum",
    )
    bars.bar(
        positions + 0.2, [s.converged_rate for s in statistics], 0.4, color="darkgrey", label="converged"
    )
    for x, stats in zip(positions, statistics, strict=True):
        bars.text(
            x,
            1.03,
            f"median {stats.median_iterations:.0f} it.\nratio {stats.median_cost_ratio:.3f}",
            ha="center",
            fontsize=8,
        )
    names = [s.gains.method + "\n" + _gains(s.gains, separator="\n") for s in statistics]
    bars.set_xticks(positions, names)
    bars.set_ylim(0.0, 1.3)
    bars.set_yticks(np.linspace(0.0, 1.0, 6))
    _finish(bars, "per method and step", "", "share of runs (-)", None)
    # In a band of its own above the medians, clear of every bar (at the right, it covered one).
    bars.legend(fontsize=8, loc="upper center", ncol=2)
    figure.suptitle(
        f"Workspace study: {study.setting.targets} targets over the reachable disc x "
        f"{study.setting.starts} random starts each, f = (0, 1) N, A = I"
        + (", every method with the line search" if study.setting.gains[0].step_control != "fixed" else "")
    )
    return figure
