"""Everything ``redik paper`` writes: five figures and summary.json."""

from __future__ import annotations

import json
import sys
import time
from concurrent.futures import Executor
from pathlib import Path
from typing import Any

import numpy as np

from . import figures
from .paper import (
    FIG3,
    FIG4,
    FIG6_KP,
    PRINTED,
    PaperStudy,
    PrintedCheck,
    Run,
    angular_distance,
    paper_study,
    with_method,
)
from .workspace import FULL, FULL_LINE_SEARCH, QUICK, QUICK_LINE_SEARCH, WorkspaceStudy, run_study

#: The files of ``redik paper --out DIR``.
OUTPUTS = (
    "fig3.png",
    "fig4.png",
    "fig5.png",
    "fig6.png",
    "workspace.png",
    "workspace_line_search.png",
    "summary.json",
)


def _rounded(value: Any) -> Any:
    """``value`` with every float rounded to 12 significant digits.

    So that summary.json stores a rate of 199 in 500 as 0.398, not 0.39799999999999996;
    12 digits are far below any spread the study measures.
    """
    if isinstance(value, float):
        return float(f"{value:.12g}")
    if isinstance(value, dict):
        return {key: _rounded(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [_rounded(item) for item in value]
    return value


def _vector(values: np.ndarray) -> list[float]:
    return [round(float(v), 6) for v in values]


def _run(run: Run) -> dict[str, Any]:
    return {
        "method": run.gains.method,
        "kp": run.gains.kp,
        "ks": run.gains.ks,
        "q": _vector(run.q),
        "torque_norm": float(run.torque_norm),
        "iterations": run.result.iterations,
        "converged": run.result.converged,
        "primary_error": float(run.e_p[-1]),
        "max_step": run.max_step,
        "e_q": float(run.e_q[-1]),
    }


def _extremum(q: np.ndarray, torque_norm: float) -> dict[str, Any]:
    return {"q": _vector(q), "torque_norm": torque_norm}


def paper_summary(study: PaperStudy) -> dict[str, Any]:
    """The numbers behind Figs. 3-6 and the reproduction table."""
    printed = {p.name: p for p in PRINTED}

    def checked(check: PrintedCheck) -> dict[str, Any]:
        return {
            "q": list(check.printed.digits),
            "claim": check.printed.claim,
            "printed_torque_norm": check.printed.torque_norm,
            "position": _vector(check.position),
            "position_error": check.position_error,
            "rounding_bound": check.rounding_bound,
            "on_target": check.on_target,
            "torque_norm": check.torque_norm,
        }

    return {
        "setting": {
            "robot": "planar_4r (links 1.0, 0.9, 0.8, 0.7 m)",
            "q0": _vector(study.points["q0"]),
            "target": [1.2, 0.9],
            "force": [0.0, 1.0],
            "weighting": "A = I",
            "cost": "c = 1/2 |tau|^2, ds = -ks tau",
            "tol": 1e-10,
        },
        "ground_truth": {
            "minimum": _extremum(study.minimum.q, study.minimum.torque_norm),
            "maximum": _extremum(study.maximum.q, study.maximum.torque_norm),
        },
        "printed": {check.printed.name: checked(check) for check in study.checks},
        "readings": {check.printed.name: checked(check) for check in study.readings},
        "settled": {
            name: {**_run(run), "moved": float(angular_distance(run.q, printed[name].q))}
            for name, run in study.settled.items()
        },
        "runs": {label: _run(run) for label, run in study.runs.items()},
        "figures": {
            "fig3": [g.label for g in (*FIG3, *with_method(FIG3, "priority"))],
            "fig4": [g.label for g in (*FIG4, *with_method(FIG4, "priority"))],
        },
        "e_q_shape_gap": {method: study.gap(method) for method in ("best", "gradient", "priority")},
        "priority_vs_best_max_joint_gap": {g.label: study.priority_gap(g) for g in (*FIG3, FIG4[1])},
        "step_size": {
            "kp": FIG6_KP,
            "points": {
                name: {
                    "q": _vector(study.points[name]),
                    "torque_norm": steps["best"].start,
                    "best_ks": {m: step.ks for m, step in steps.items()},
                    "best_torque_norm": {m: step.torque_norm for m, step in steps.items()},
                }
                for name, steps in study.best_steps.items()
            },
            "q0_gradient_best_ks_by_kp": {f"{kp:g}": ks for kp, ks in study.q0_best_ks_by_kp.items()},
            "true_step_best_ks_of_a": {
                name: {"ks": ks, "torque_norm": norm} for name, (ks, norm) in study.true_best_steps.items()
            },
            "along_run": {
                "run": FIG4[0].label,
                "iterations": study.along_iterations.tolist(),
                "best_ks": study.along,
            },
        },
    }


def workspace_summary(study: WorkspaceStudy) -> dict[str, Any]:
    """The workspace object of summary.json: one entry per method, plus every pair of gains."""
    statistics = study.statistics()
    first: dict[str, dict[str, float | str]] = {}
    for stats in statistics:
        first.setdefault(stats.gains.method, stats.as_dict())
    methods = [s.gains.method for s in statistics]
    best, priority = methods.index("best"), methods.index("priority")
    return {
        "targets": study.setting.targets,
        "starts_per_target": study.setting.starts,
        "max_iter": study.setting.max_iter,
        **first,
        "all_gains": {stats.gains.label: stats.as_dict() for stats in statistics},
        "global_rate_by_starts": {
            stats.gains.label: study.global_rate_by_starts(g) for g, stats in enumerate(statistics)
        },
        "best_priority_same_end_rate": dict(
            zip(("all", "converged"), study.agreement(best, priority), strict=True)
        ),
        "ground_truth_minimum_range": [float(study.runs.minimum.min()), float(study.runs.minimum.max())],
        "elapsed_seconds": round(study.elapsed, 1),
    }


def write_report(
    out: str | Path, *, quick: bool = False, executor: Executor | None = None, progress: bool = True
) -> dict[str, Any]:
    """Run the paper's study and the workspace study; write `OUTPUTS` into ``out``.

    Returns the summary that summary.json holds.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    stage = _Stages(progress, total=5)
    stage("Section 6: the runs from q0, the printed configurations, the ground truth at p0")
    paper = paper_study()
    stage("Figs. 3-6")
    for name, figure in (
        ("fig3.png", figures.fig3(paper)),
        ("fig4.png", figures.fig4(paper)),
        ("fig5.png", figures.fig5(paper)),
        ("fig6.png", figures.fig6(paper)),
    ):
        figure.savefig(out / name, dpi=110)
    studies: dict[str, WorkspaceStudy] = {}
    for name, setting, what in (
        ("workspace", QUICK if quick else FULL, "the paper's fixed gains"),
        ("workspace_line_search", QUICK_LINE_SEARCH if quick else FULL_LINE_SEARCH, "a line search"),
    ):
        stage(
            f"the workspace study with {what}: {setting.targets} targets x {setting.starts} starts x "
            f"{len(setting.gains)} method settings"
        )
        # The line search's study reuses the ground truth of the first: the same targets.
        studies[name] = run_study(
            setting, executor=executor, progress=progress, truth=studies.get("workspace")
        )
    stage("the workspace maps and summary.json")
    for name, study in studies.items():
        figures.workspace(study).savefig(out / f"{name}.png", dpi=110)
    summary = {
        **paper_summary(paper),
        "quick": quick,
        **{name: workspace_summary(study) for name, study in studies.items()},
    }
    (out / "summary.json").write_text(json.dumps(_rounded(summary), indent=2) + "\n")
    stage.done()
    return summary


class _Stages:
    """One line on stderr per stage of the report, with the time the one before took."""

    def __init__(self, enabled: bool, total: int) -> None:
        self.enabled = enabled
        self.total = total
        self.count = 0
        self.began = time.perf_counter()
        self.last = self.began

    def __call__(self, message: str) -> None:
        self._report()
        self.count += 1
        if self.enabled:
            print(f"[{self.count}/{self.total}] {message} ...", file=sys.stderr, flush=True)

    def done(self) -> None:
        self._report()
        if self.enabled:
            print(f"done in {time.perf_counter() - self.began:.1f} s", file=sys.stderr, flush=True)

    def _report(self) -> None:
        now = time.perf_counter()
        if self.enabled and self.count:
            print(f"      ({now - self.last:.1f} s)", file=sys.stderr, flush=True)
        self.last = now
