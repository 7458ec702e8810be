"""Cold start: what a new process pays to import redik, load the Panda and take its first step.

Each measurement is a fresh interpreter (a subprocess) running the newcomer's
first script: ``import redik``, ``redik.load("panda")``, then one
[`redik.step`][redik.solvers.calls.step] of a pose task with a static-torque secondary. The compiled
kernels come built with the package, so nothing is compiled at run time; what a
first run can still lack is Python's bytecode cache. The *empty cache* runs
point ``PYTHONPYCACHEPREFIX`` at a new empty folder, so that every Python
module on the way (redik, numpy, Pinocchio's bindings, example-robot-data) is
compiled from source, as on a fresh install that wrote no bytecode; the *warm*
runs use the caches that are there.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass

import numpy as np

# Run in the child: times from the start of the script, in seconds.
_SCRIPT = """
import json, time
start = time.perf_counter()
import redik
imported = time.perf_counter()
robot = redik.load("panda", tip="panda_hand_tcp")
loaded = time.perf_counter()
import numpy as np, pinocchio as pin
goal = robot.frame_placement(robot.random_configuration(0), "panda_hand_tcp")
primary = redik.PoseTask(robot, "panda_hand_tcp", goal)
secondary = redik.StaticTorqueTask(robot, "panda_hand_tcp", force=[0.0, 0.0, -20.0])
redik.step(primary, secondary, robot.random_configuration(1))
stepped = time.perf_counter()
print(json.dumps({"import": imported - start, "load": loaded - imported, "first_step": stepped - loaded}))
"""


@dataclass(frozen=True)
class ColdStart:
    """Median seconds over the runs of one setting."""

    setting: str
    """``"empty bytecode cache"`` or ``"warm"``."""
    runs: int
    import_s: float
    """``import redik``."""
    load_s: float
    """``redik.load("panda")``."""
    first_step_s: float
    """Building the tasks and the first ``redik.step``."""
    total_s: float
    """The whole process, from its launch to its exit (interpreter start-up included)."""

    def summary(self) -> dict[str, float | int | str]:
        """JSON-ready figures."""
        return {
            "setting": self.setting,
            "runs": self.runs,
            "import_s": self.import_s,
            "load_s": self.load_s,
            "first_step_s": self.first_step_s,
            "total_s": self.total_s,
        }


def _run_once(empty_cache: bool) -> dict[str, float]:
    environment = dict(os.environ)
    with tempfile.TemporaryDirectory(prefix="redik-pycache-") as cache:
        if empty_cache:
            environment["PYTHONPYCACHEPREFIX"] = cache
        start = time.perf_counter()
        # Run from an empty folder: the current one may hold a source tree of redik.
        completed = subprocess.run(
            [sys.executable, "-c", _SCRIPT], env=environment, cwd=cache, capture_output=True, text=True,
            check=True,
        )  # fmt: skip
        total = time.perf_counter() - start
    figures: dict[str, float] = json.loads(completed.stdout.strip().splitlines()[-1])
    figures["total"] = total
    return figures


def cold_start(empty_cache: bool, runs: int = 3) -> ColdStart:
    """The median of ``runs`` fresh processes, with an empty bytecode cache or the caches there are."""
    samples = [_run_once(empty_cache) for _ in range(runs)]

    def median(key: str) -> float:
        return float(np.median([sample[key] for sample in samples]))

    return ColdStart(
        "empty bytecode cache" if empty_cache else "warm",
        runs,
        median("import"),
        median("load"),
        median("first_step"),
        median("total"),
    )
