"""``redik bench --quick``: every stage runs and reports what it measured.

Timings are never asserted (the machine is shared; under load a ratio to the
floor fell to 0.32): what is asserted is that each figure exists, is positive,
and that the batch matched the single path.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

from redik import cli
from redik.benchmarks import peers
from redik.benchmarks.chains import planar_chain, planar_chain_urdf
from redik.benchmarks.step import slope
from redik.benchmarks.timing import measure

# redik bench --quick in this process and new processes for its cold start.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> dict:
    out = tmp_path_factory.mktemp("bench")
    assert cli.main(["bench", "--quick", "--out", str(out), "--no-progress", "--arms", "panda"]) == 0
    for name in ("step_times.png", "scaling.png"):
        assert (out / name).stat().st_size > 10_000
    return json.loads((out / "bench.json").read_text())


def test_cold_start_stage_times_a_new_process(report: dict) -> None:
    empty, warm = report["cold_start"]
    assert (empty["setting"], warm["setting"]) == ("empty bytecode cache", "warm")
    for run in (empty, warm):
        parts = run["import_s"] + run["load_s"] + run["first_step_s"]
        assert 0.0 < parts < run["total_s"]


def test_step_stage_times_every_method_against_the_floor(report: dict) -> None:
    step = report["step"]
    for method in ("best", "gradient", "priority"):
        for kind in ("redik.step", "Stack.step"):
            assert step[f"{kind} {method}"]["median_us"] > 0
            assert step["ratios"][f"{kind} {method} / floor"] > 0.0
    assert math.isfinite(step["ratios"]["redik.step best / gradient"])


def test_controller_stage_times_each_method_against_the_floor(report: dict) -> None:
    controller = report["controller"]
    for method in ("best", "gradient", "priority"):
        assert controller[f"Controller.update {method}"]["median_us"] > 0
        assert controller["ratios"][f"Controller.update {method} / floor"] > 0.0
    assert math.isfinite(controller["ratios"]["Controller.update best / Stack.step best"])
    assert controller["budget_us"] == 30.0


def test_scaling_stage_fits_a_slope(report: dict) -> None:
    assert {"4", "8", "16"} <= set(report["scaling"])
    assert math.isfinite(report["scaling"]["slopes"]["Stack.step best"])


def test_batch_stage_matches_the_single_path(report: dict) -> None:
    assert report["batch"][0]["workers"] == 1
    for batch in report["batch"]:
        assert batch["identical_to_single_path"] is True
        assert batch["seed_steps_per_second"] > 0


def test_ik_stage(report: dict) -> None:
    (panda,) = report["ik"]
    assert panda["arm"] == "panda" and panda["targets"] == 20
    assert 0.0 <= panda["success_rate"] <= 1.0


def test_ik_batch_stage_matches_separate_ik_calls(report: dict) -> None:
    runs = report["ik_batch"]
    assert runs[0]["where"] == "threads" and runs[0]["targets"] == 500
    for run in runs:
        assert run["identical_to_single_path"] is True
        assert run["ik_per_second"] > 0 and run["single_path_ik_per_second"] > 0
        assert run["success_rate"] >= 0.99


def test_peer_stages(report: dict) -> None:
    """The peers come with the [bench] extra; CI (REDIK_REQUIRE_PEERS=1) must have them."""
    missing = [name for name, present in peers.available().items() if not present]
    if missing and os.environ.get("REDIK_REQUIRE_PEERS") != "1":
        pytest.skip(f"peers not installed ({', '.join(missing)}): pip install '.[bench]'")
    assert not missing
    rtb = report["roboticstoolbox"]
    assert rtb["targets"] == 20 and rtb["redik"]["targets"] == 20
    assert 0.0 <= rtb["success_rate"] <= 1.0 and 0.0 <= rtb["redik"]["success_rate"] <= 1.0
    assert rtb["ratio_median_peer_over_redik"] > 0
    assert report["pink"]["ratio_pink_over_redik"] > 0


def test_generated_chains_have_the_reach_of_the_papers_arm() -> None:
    robot = planar_chain(8)
    assert (robot.nq, robot.nv) == (8, 8)
    assert robot.frame_placement([0.0] * 8, "ee").translation.tolist() == pytest.approx([3.4, 0.0, 0.0])
    assert planar_chain_urdf(8) == Path(robot.urdf_path).read_text()


def test_slope_recovers_a_power_law() -> None:
    joints = [4, 8, 16, 32]
    assert slope(joints, [2.0 * n**3 for n in joints]) == pytest.approx(3.0)


def test_measure_interleaves_and_reports_quartiles() -> None:
    calls: list[str] = []
    timings = measure(
        {"a": lambda: calls.append("a"), "b": lambda: calls.append("b")}, rounds=3, block_seconds=1e-3
    )
    assert set(timings) == {"a", "b"}
    for timing in timings.values():
        assert 0 < timing.low <= timing.median <= timing.high
    assert "a" in calls and "b" in calls


def test_collision_stage_times_the_step_and_its_coal_share(report: dict) -> None:
    figures = report["collision"]
    assert figures["pairs"] > 0 and 0 < figures["near"] <= figures["pairs"]
    assert 0.0 < figures["coal_share"] < 1.0
    # The pairs that coal measures in a step: the near ones at least (twice: at q and where it lands).
    assert figures["near"] <= figures["coal_pairs"] < 2 * figures["pairs"]
    if peers.available()["pink"]:
        assert figures["ratio_pink_over_redik"] > 0


def test_the_report_warns_of_a_busy_machine_spread_blocks_and_skipped_peers() -> None:
    from redik.benchmarks.command import warnings

    quiet = {"median_us": 10.0, "p25_us": 9.5, "p75_us": 10.5}
    report = {"machine": {"cores": 2}, "step": {"a": quiet}, "skipped_peers": {}}
    assert warnings(report, load=0.4) == []
    spread = {**report, "step": {"a": quiet, "b": {"median_us": 10.0, "p25_us": 8.0, "p75_us": 12.0}}}
    (only,) = warnings(spread, load=0.4)
    assert only.startswith("b:") and "40%" in only
    assert "load average reached 3.0 on 2 cores" in warnings(report, load=3.0)[0]
    skipped = {**report, "skipped_peers": {"pink": "--no-peers"}}
    assert warnings(skipped, load=0.4) == ["the pink comparison was skipped (--no-peers)"]


def test_the_quick_report_lists_its_warnings(report: dict) -> None:
    for name in report["skipped_peers"]:
        assert any(name in warning for warning in report["warnings"])
