"""``redik paper``: reproduce Section 6 of the paper and the workspace study."""

from __future__ import annotations

import argparse
from typing import Any


def add_parser(commands: Any) -> None:
    """Add the ``paper`` subcommand to the ``redik`` command line."""
    parser = commands.add_parser(
        "paper",
        help="reproduce the paper's 4R study (Figs. 3-6) and the workspace study",
        description=(
            "Run the paper's Section 6 on the planar 4R arm and the study over its workspace; "
            "write fig3.png, fig4.png, fig5.png, fig6.png, workspace.png and summary.json."
        ),
    )
    parser.add_argument("--out", default="paper", help="output directory (default: %(default)s)")
    parser.add_argument("--quick", action="store_true", help="a small workspace study, for tests")
    parser.add_argument(
        "--workers", type=int, default=None, help="processes of the workspace study (default: all cores)"
    )
    parser.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    parser.set_defaults(run=_run)


def _run(arguments: argparse.Namespace) -> int:
    from pathlib import Path

    from ..errors import InvalidInput
    from .report import OUTPUTS, write_report
    from .workspace import default_executor

    if arguments.workers is not None and arguments.workers < 1:
        raise InvalidInput(f"--workers must be at least 1, got {arguments.workers}")
    executor = None if arguments.workers is None else default_executor(arguments.workers)
    try:
        summary = write_report(
            arguments.out, quick=arguments.quick, executor=executor, progress=not arguments.no_progress
        )
    finally:
        if executor is not None:
            executor.shutdown()
    out = Path(arguments.out)
    print(f"wrote {', '.join(str(out / name) for name in OUTPUTS)}")
    workspace = summary["workspace"]
    print(f"workspace: {workspace['targets']} targets x {workspace['starts_per_target']} starts")
    for label, stats in workspace["all_gains"].items():
        print(
            f"  {label:<22} global {stats['global_rate']:6.1%}  converged {stats['converged_rate']:6.1%}  "
            f"median iterations {stats['median_iterations']:7.0f}  "
            f"median cost ratio {stats['median_cost_ratio']:.4f}"
        )
    return 0
