"""``redik bench``: every performance figure of redik from one run on one machine.

Prints a Markdown report and writes ``bench.json``, ``step_times.png`` and
``scaling.png`` into ``--out``. Timings interleave their subjects (see
`redik.benchmarks.timing`), so the ratios hold even where the absolute
times drift.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import sys
from pathlib import Path
from typing import Any

DESCRIPTION = """\
Every performance figure of redik from one run on one machine: the step on
the Panda, its scaling over planar chains, batched solving, the IK benchmark
over the zoo, batched IK and, with the [bench] extra, Pink and Robotics
Toolbox beside them.

Prints a Markdown report and writes bench.json, step_times.png and scaling.png
into --out, which is checked before anything runs. Timings interleave their
subjects, so the ratios hold even where the absolute times drift.
"""


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Register ``redik bench``."""
    parser = commands.add_parser(
        "bench",
        help="time the step, the controller, the scaling, batched solving, IK, batched IK and the peers",
        description=DESCRIPTION,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--out", default="bench", help="output folder (default: bench)")
    parser.add_argument("--quick", action="store_true", help="a small version of everything, for tests")
    parser.add_argument("--targets", type=int, help="IK targets per arm (default: 1000, quick: 20)")
    parser.add_argument("--arms", nargs="+", metavar="ARM", help="IK benchmark arms (default: the whole zoo)")
    parser.add_argument(
        "--workers", type=int, default=0, help="processes for the batch (default: one per core)"
    )
    parser.add_argument("--no-peers", action="store_true", help="skip Pink and Robotics Toolbox")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(run=run)


def run(arguments: argparse.Namespace) -> int:
    """Run every stage, print the report, write the files."""
    from tqdm import tqdm

    from .._paths import output_folder
    from . import cold_start, collision, ik, ik_throughput, peers, throughput
    from .step import SCALING_JOINTS, panda_scene, scaling, slope, step_times
    from .tracking import controller_times

    out = output_folder(arguments.out, "--out")
    quick = arguments.quick
    rounds = 5 if quick else 15
    targets = arguments.targets or (20 if quick else 1000)
    arms = arguments.arms or (["panda", "ur5"] if quick else None)
    joints = SCALING_JOINTS[:3] if quick else SCALING_JOINTS
    workers = arguments.workers or throughput.default_workers()
    seeds = 200 if quick else 2000
    available = {} if arguments.no_peers else peers.available()
    present = [name for name, ok in available.items() if ok]
    skipped = {
        name: "--no-peers" if arguments.no_peers else "not installed: pip install '.[bench]'"
        for name in peers.available()
        if name not in present
    }
    for name, reason in skipped.items():
        print(f"redik bench: skipping the {name} comparison ({reason})", file=sys.stderr)
    load_before = _load_average()
    stages = ["cold start", "step", "controller", "scaling", "batch", "ik", "ik batch", "collision", *present]
    report: dict[str, Any] = {
        "date": datetime.date.today().isoformat(),
        "machine": machine(),
        "quick": quick,
        "skipped_peers": skipped,
    }
    scene = panda_scene()
    with tqdm(stages, desc="redik bench", unit="stage", disable=arguments.no_progress) as bar:
        for stage in bar:
            bar.set_postfix_str(stage)
            if stage == "cold start":
                runs_each = 1 if quick else 3
                report["cold_start"] = [
                    cold_start.cold_start(empty, runs=runs_each).summary() for empty in (True, False)
                ]
            elif stage == "step":
                report["step"] = _step_report(step_times(scene, rounds=rounds))
            elif stage == "controller":
                report["controller"] = _controller_report(controller_times(scene, rounds=rounds))
            elif stage == "scaling":
                times = scaling(joints, rounds=max(3, rounds // 2))
                report["scaling"] = _scaling_report(times, slope)
            elif stage == "batch":
                runs = [throughput.throughput(scene, seeds, 1)]
                if workers > 1:
                    runs.append(throughput.throughput(scene, seeds, workers))
                report["batch"] = [result.summary() for result in runs]
            elif stage == "ik batch":
                count, check = (500, 50) if quick else (20000, 500)
                ik_runs = ik_throughput.throughput(count, workers, check=check)
                report["ik_batch"] = [result.summary() for result in ik_runs]
            elif stage == "collision":
                figures = collision.step_times(collision.panda_scene(), rounds, available.get("pink", False))
                report["collision"] = collision.summary(figures)
            elif stage == "ik":
                results = ik.run(arms, targets=targets)
                report["ik"] = [result.summary() for result in results]
                report["ik_table"] = ik.table(results)
            elif stage == "pink":
                timings = peers.pink_step(scene, rounds=rounds)
                report["pink"] = {name: timing.summary() for name, timing in timings.items()}
                report["pink"]["ratio_pink_over_redik"] = (
                    timings["pink step (daqp)"].median / timings["redik.step best"].median
                )
            elif stage == "roboticstoolbox":
                report["roboticstoolbox"] = peers.rtb_ik(targets=targets).summary()
    report["warnings"] = warnings(report, max(load_before, _load_average()))
    for warning in report["warnings"]:
        print(f"redik bench: warning: {warning}", file=sys.stderr)
    (out / "bench.json").write_text(json.dumps(report, indent=2) + "\n")
    _plots(report, out)
    print(markdown(report))
    print(f"\nwrote {out / 'bench.json'}, {out / 'step_times.png'} and {out / 'scaling.png'}")
    return 0


#: Above this load average per core, other jobs compete for the cores the timings run on.
LOAD_PER_CORE = 0.5
#: Above this interquartile spread, relative to the median, a subject's blocks disagree.
SPREAD = 0.25


def _load_average() -> float:
    try:
        return float(os.getloadavg()[0])
    except OSError:  # no load average on this platform
        return 0.0


def warnings(report: dict[str, Any], load: float) -> list[str]:
    """What makes this run's figures less trustworthy: a busy machine, spread timings, skipped peers."""
    found = []
    cores = report["machine"]["cores"] or 1
    if load > LOAD_PER_CORE * cores:
        found.append(
            f"the load average reached {load:.1f} on {cores} cores: other jobs ran beside the timings, "
            "so absolute times are inflated and even ratios can be off; run again on a quiet machine"
        )
    for name, timing in report.get("step", {}).items():
        if isinstance(timing, dict) and "median_us" in timing:
            spread = (timing["p75_us"] - timing["p25_us"]) / timing["median_us"]
            if spread > SPREAD:
                found.append(
                    f"{name}: its repeated blocks disagree by {spread:.0%} (interquartile range over the "
                    f"median, above {SPREAD:.0%}); its ratios are unreliable"
                )
    found += [
        f"the {name} comparison was skipped ({reason})" for name, reason in report["skipped_peers"].items()
    ]
    return found


def machine() -> dict[str, Any]:
    """What the figures were measured on."""
    import numpy
    import pinocchio

    from .. import _native

    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "system": f"{platform.system()} {platform.release()}",
        "python": platform.python_version(),
        "pinocchio": pinocchio.__version__,
        "numpy": numpy.__version__,
        "core": f"C++ ({_native.COMPILER}), Pinocchio {_native.PINOCCHIO_VERSION}, "
        f"coal {_native.COAL_VERSION}, Eigen {_native.EIGEN_VERSION}",
    }


def _step_report(times: dict[str, Any]) -> dict[str, Any]:
    floor = times["pinocchio floor"].median
    report: dict[str, Any] = {name: timing.summary() for name, timing in times.items()}
    report["ratios"] = {
        **{
            f"{name} / floor": timing.median / floor
            for name, timing in times.items()
            if name != "pinocchio floor"
        },
        "redik.step best / gradient": times["redik.step best"].median / times["redik.step gradient"].median,
        "Stack.step best / gradient": times["Stack.step best"].median / times["Stack.step gradient"].median,
    }
    return report


def _controller_report(times: dict[str, Any]) -> dict[str, Any]:
    from .tracking import BUDGET_US

    floor = times["pinocchio floor"].median
    report: dict[str, Any] = {name: timing.summary() for name, timing in times.items()}
    report["ratios"] = {
        f"{name} / floor": timing.median / floor
        for name, timing in times.items()
        if name != "pinocchio floor"
    }
    report["ratios"]["Controller.update best / Stack.step best"] = (
        times["Controller.update best"].median / times["Stack.step best"].median
    )
    report["budget_us"] = BUDGET_US
    return report


def _scaling_report(times: dict[int, dict[str, Any]], slope: Any) -> dict[str, Any]:
    joints = sorted(times)
    report: dict[str, Any] = {
        str(count): {name: timing.summary() for name, timing in times[count].items()} for count in joints
    }
    # The fit looks at the larger chains, where the decompositions dominate.
    upper = [count for count in joints if count >= 16]
    upper = upper if len(upper) >= 2 else joints
    report["slopes"] = {
        name: slope(upper, [times[count][name].median for count in upper])
        for name in ("pinocchio floor", "Stack.step best", "Stack.step gradient")
    }
    report["slopes"]["fitted_over_joints"] = upper
    return report


def markdown(report: dict[str, Any]) -> str:
    """The report as Markdown tables."""
    machine_info = report["machine"]
    lines = [
        f"# redik bench, {report['date']}",
        "",
        *(f"> **Warning:** {warning}" for warning in report.get("warnings", [])),
        *([""] if report.get("warnings") else []),
        f"{machine_info['cpu']}, {machine_info['cores']} cores; Python {machine_info['python']}, "
        f"Pinocchio {machine_info['pinocchio']}; core {machine_info['core']}"
        + (" (quick run)" if report["quick"] else ""),
        "",
        "## Cold start (a new process: import redik, load('panda'), first step)",
        "",
        "| setting | runs | import (s) | load (s) | first step (s) | whole process (s) |",
        "| --- | --- | --- | --- | --- | --- |",
        *(
            f"| {run['setting']} | {run['runs']} | {run['import_s']:.2f} | {run['load_s']:.2f} "
            f"| {run['first_step_s']:.3f} | {run['total_s']:.2f} |"
            for run in report["cold_start"]
        ),
        "",
        "## Step on the Panda (PoseTask primary, StaticTorqueTask secondary)",
        "",
        "| subject | median (µs) | × floor |",
        "| --- | --- | --- |",
    ]
    step_report = report["step"]
    floor = step_report["pinocchio floor"]["median_us"]
    for name, figures in step_report.items():
        if name != "ratios":
            lines.append(f"| {name} | {figures['median_us']:.2f} | {figures['median_us'] / floor:.2f} |")
    ratios = step_report["ratios"]
    lines += [
        "",
        f"best / gradient: {ratios['redik.step best / gradient']:.2f} (redik.step), "
        f"{ratios['Stack.step best / gradient']:.2f} (Stack.step)",
    ]
    controller_report = report["controller"]
    lines += [
        "",
        "## Controller.update on the Panda (pose on a circle at 1 kHz, static-torque secondary)",
        "",
        "| subject | median (µs) | × floor |",
        "| --- | --- | --- |",
    ]
    floor = controller_report["pinocchio floor"]["median_us"]
    for name, figures in controller_report.items():
        if isinstance(figures, dict) and "median_us" in figures:
            lines.append(f"| {name} | {figures['median_us']:.2f} | {figures['median_us'] / floor:.2f} |")
    best = controller_report["Controller.update best"]["median_us"]
    budget = controller_report["budget_us"]
    lines += [
        "",
        f"update / step: {controller_report['ratios']['Controller.update best / Stack.step best']:.2f}; "
        f"budget {budget:.0f} µs: {'met' if best <= budget else 'missed'} ({best:.1f} µs)",
    ]
    scaling_report = report["scaling"]
    joints = [key for key in scaling_report if key != "slopes"]
    lines += [
        "",
        "## Scaling on planar N-R chains (Stack.step, µs)",
        "",
        "| joints | floor | best | gradient |",
        "| --- | --- | --- | --- |",
    ]
    for count in joints:
        row = {name: figures["median_us"] for name, figures in scaling_report[count].items()}
        lines.append(
            f"| {count} | {row['pinocchio floor']:.2f} | {row['Stack.step best']:.2f} "
            f"| {row['Stack.step gradient']:.2f} |"
        )
    slopes = scaling_report["slopes"]
    lines += [
        "",
        f"log-log slope over {slopes['fitted_over_joints']} joints: best {slopes['Stack.step best']:.2f}, "
        f"gradient {slopes['Stack.step gradient']:.2f}, floor {slopes['pinocchio floor']:.2f} "
        "(the decompositions are O(n^3))",
        "",
        "## Batched solving on the Panda",
        "",
        "| workers | seeds | seed-steps/s | solve() alongside | speed-up | identical to solve() |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for batch in report["batch"]:
        lines.append(
            f"| {batch['workers']} | {batch['seeds']} | {batch['seed_steps_per_second']:.0f} "
            f"| {batch['single_path_seed_steps_per_second']:.0f} | {batch['speedup_over_single_path']:.2f} "
            f"| {batch['identical_to_single_path']} |"
        )
    lines += ["", "## IK benchmark", "", report["ik_table"]]
    lines += [
        "",
        "## Batched IK on the Panda (ik_batch, the IK benchmark's protocol)",
        "",
        "| where | targets | IK/s | ik() alongside (IK/s) | speed-up | identical to ik() | success |",
        "| --- | --- | --- | --- | --- | --- | --- |",
    ]
    for run in report["ik_batch"]:
        lines.append(
            f"| {run['where']} | {run['targets']} | {run['ik_per_second']:.0f} "
            f"| {run['single_path_ik_per_second']:.0f} | {run['speedup_over_single_path']:.2f} "
            f"| {run['identical_to_single_path']} | {100 * run['success_rate']:.2f} % |"
        )
    if "collision" in report:
        lines += ["", "## Collision-aware step", "", collision_markdown(report["collision"])]
    if "pink" in report:
        pink = report["pink"]
        lines += [
            "",
            "## Peers",
            "",
            f"Pink step (frame + posture, daqp): {pink['pink step (daqp)']['median_us']:.1f} µs; "
            f"redik.step best: {pink['redik.step best']['median_us']:.1f} µs; "
            f"ratio {pink['ratio_pink_over_redik']:.1f}",
        ]
    if "roboticstoolbox" in report:
        rtb = report["roboticstoolbox"]
        mine = rtb["redik"]
        lines += [
            "",
            "Robotics Toolbox ik_LM on the Panda targets, timed in turn with redik.ik on each: "
            f"{100 * rtb['success_rate']:.1f} % at 1e-6, median {rtb['median_ms']:.3f} ms, "
            f"p95 {rtb['p95_ms']:.3f} ms; redik.ik {100 * mine['success_rate']:.1f} %, "
            f"median {mine['median_ms']:.3f} ms, p95 {mine['p95_ms']:.3f} ms; "
            f"ik_LM / redik.ik (medians) {rtb['ratio_median_peer_over_redik']:.2f}",
        ]
    return "\n".join(lines)


def collision_markdown(figures: dict[str, Any]) -> str:
    """The collision stage's figures (`redik.benchmarks.collision.markdown`)."""
    from .collision import markdown as collision_table

    return collision_table("capsules", figures)


def _plots(report: dict[str, Any], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    step_report = {name: figures for name, figures in report["step"].items() if name != "ratios"}
    figure, axes = plt.subplots(figsize=(8, 4.5))
    names = list(step_report)
    medians = [step_report[name]["median_us"] for name in names]
    errors = [
        [step_report[n]["median_us"] - step_report[n]["p25_us"] for n in names],
        [step_report[n]["p75_us"] - step_report[n]["median_us"] for n in names],
    ]
    axes.barh(names, medians, xerr=errors, color=["0.5", *["tab:blue", "tab:orange"] * 3][: len(names)])
    axes.invert_yaxis()
    axes.set_xlabel("time per call (µs), median and quartiles")
    axes.set_title(f"One step on the Panda, pose primary + static-torque secondary ({report['date']})")
    figure.tight_layout()
    figure.savefig(out / "step_times.png", dpi=120)
    plt.close(figure)

    scaling_report = report["scaling"]
    joints = [int(key) for key in scaling_report if key != "slopes"]
    figure, axes = plt.subplots(figsize=(6.5, 4.5))
    for name, style in (("Stack.step best", "o-"), ("Stack.step gradient", "s-"), ("pinocchio floor", "^--")):
        axes.loglog(joints, [scaling_report[str(n)][name]["median_us"] for n in joints], style, label=name)
    top = scaling_report[str(joints[-1])]["Stack.step best"]["median_us"]
    reference = [top * (n / joints[-1]) ** 3 for n in joints]
    axes.loglog(joints, reference, ":", color="0.4", label="n³ through the last point")
    axes.set_xticks(joints, [str(n) for n in joints])
    axes.minorticks_off()
    axes.set_xlabel("joints n of the planar chain")
    axes.set_ylabel("time per step (µs)")
    axes.set_title("Step time against the number of joints")
    axes.legend()
    axes.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    figure.savefig(out / "scaling.png", dpi=120)
    plt.close(figure)
