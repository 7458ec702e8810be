"""Section 6 of the paper: each claim of its text, asserted on our runs.

Claims that do not hold in our runs stay asserted as the paper states them,
marked ``xfail(strict=True)`` with the numbers we measure: they are findings
(see README, "Reproducing the paper"), and they fail loudly if they start to hold.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import redik
from redik.experiments import paper
from redik.experiments.paper import FIG3, FIG4, Gains, with_method
from redik.experiments.report import OUTPUTS
from tests.conftest import PAPER_FORCE, PAPER_Q0, PAPER_TARGET

# Two normalised e_q curves "have the same form" when, against pseudo-time
# r * ks, they are nowhere more than a tenth of their range apart. Fixed
# before any run was looked at.
SAME_FORM = 0.1


@pytest.fixture(scope="module")
def study() -> paper.PaperStudy:
    return paper.paper_study()


def test_the_setting_is_the_papers() -> None:
    np.testing.assert_array_equal(paper.Q0, PAPER_Q0)
    np.testing.assert_array_equal(paper.TARGET, PAPER_TARGET)
    np.testing.assert_array_equal(paper.FORCE, PAPER_FORCE)
    hand, torque = paper.paper_tasks()
    assert hand.axes == "xy" and torque.robot is hand.robot and hand.robot.nq == 4


@pytest.mark.parametrize("gains", FIG3 + with_method(FIG3, "priority"), ids=lambda g: g.label)
def test_a_stabilises_at_the_absolute_minimum_at_both_gain_pairs(
    study: paper.PaperStudy, gains: Gains
) -> None:
    run = study.runs[gains.label]
    assert run.result.converged
    assert run.e_p[-1] < 1e-10
    assert run.torque_norm == pytest.approx(study.minimum.torque_norm, abs=1e-9)
    assert round(run.torque_norm, 2) == 1.22
    assert run.e_q[-1] < 1e-6  # at q_m itself, not at another configuration of the same |tau|


def test_a_gives_e_q_the_same_form_at_both_gain_pairs(study: paper.PaperStudy) -> None:
    assert study.gap("best") <= SAME_FORM


@pytest.mark.parametrize("gains", FIG4, ids=lambda g: g.label)
def test_b_stabilises_without_finding_the_absolute_minimum(study: paper.PaperStudy, gains: Gains) -> None:
    run = study.runs[gains.label]
    assert run.result.converged and run.e_p[-1] < 1e-10
    assert run.torque_norm > 1.01 * study.minimum.torque_norm
    assert run.e_q[-1] > 1.0


def test_b_results_depend_on_the_gains(study: paper.PaperStudy) -> None:
    first, second = (study.runs[g.label] for g in FIG4)
    assert paper.angular_distance(first.q, second.q) > 0.5
    assert abs(first.torque_norm - second.torque_norm) > 0.1


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="finding: against r*ks the two e_q curves of (b) are at most 0.071 apart, closer than (a)'s "
    "0.086; (b)'s end points differ (|tau| 1.341 and 1.801) but lie at nearly the same distance from q_m",
)
def test_b_shows_the_gain_dependence_in_the_form_of_e_q(study: paper.PaperStudy) -> None:
    assert study.gap("gradient") > SAME_FORM


def test_finding_the_e_q_curves_of_b_are_closer_than_those_of_a(study: paper.PaperStudy) -> None:
    assert study.gap("gradient") == pytest.approx(0.071, abs=0.0005)
    assert study.gap("best") == pytest.approx(0.086, abs=0.0005)
    ends = [study.runs[g.label] for g in FIG4]
    assert sorted(round(run.torque_norm, 3) for run in ends) == [1.341, 1.801]


def test_ks_one_is_the_best_step_of_a_at_q0(study: paper.PaperStudy) -> None:
    for method in ("best", "priority"):
        best = study.best_steps["q0"][method]
        assert best.ks == pytest.approx(1.0, abs=1e-9)
        curve = study.curves["q0"][method]
        assert paper.STEP_SIZES[np.argmin(curve)] == pytest.approx(1.0)
        assert best.decrease > 0.1 * best.start


def test_ks_one_is_best_only_for_the_linearised_step(study: paper.PaperStudy) -> None:
    """After the true step, the best ks of (a) at q0 is elsewhere: 4.89 off p0, 1.45 kept on it."""
    ks, torque_norm = study.true_best_steps["q0"]
    assert ks == pytest.approx(4.89, abs=0.01) and torque_norm == pytest.approx(0.6727, abs=1e-4)
    ks, torque_norm = study.true_best_steps["q0 on p0"]
    assert ks == pytest.approx(1.45, abs=0.01) and torque_norm == pytest.approx(1.2337, abs=1e-4)


def test_best_step_of_b_lies_elsewhere_and_moves_with_q(study: paper.PaperStudy) -> None:
    at_q0 = study.best_steps["q0"]["gradient"].ks
    assert at_q0 is not None and abs(at_q0 - 1.0) > 0.1
    along_b = [ks for ks in study.along["gradient"] if ks is not None]
    assert max(along_b) - min(along_b) > 0.5
    along_a = np.array(study.along["best"], dtype=float)
    np.testing.assert_allclose(along_a, 1.0, atol=1e-9)


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="finding: our best ks of (b) at q0 is 0.814 at kp = 0 and 0.808 to 0.814 at the paper's kp "
    "(0.005 to 0.5); the paper prints 0.28 without its kp",
)
def test_best_step_of_b_at_q0_is_the_printed_value(study: paper.PaperStudy) -> None:
    assert any(ks == pytest.approx(0.28, abs=0.005) for ks in study.q0_best_ks_by_kp.values())


def test_finding_the_best_step_of_b_at_q0_is_0_814(study: paper.PaperStudy) -> None:
    assert study.q0_best_ks_by_kp[paper.FIG6_KP] == pytest.approx(0.814, abs=0.0005)
    for ks in study.q0_best_ks_by_kp.values():
        assert ks is not None and 0.8075 <= ks <= 0.8145


@pytest.mark.parametrize("point", ["q'", "q''"])
def test_at_a_rest_point_of_b_no_ks_of_b_decreases_tau_while_a_still_does(
    study: paper.PaperStudy, point: str
) -> None:
    start = study.best_steps[point]["best"].start
    gradient = study.best_steps[point]["gradient"]
    assert gradient.ks is None
    assert np.min(study.curves[point]["gradient"]) >= start * (1.0 - 1e-9)
    for method in ("best", "priority"):
        best = study.best_steps[point][method]
        assert best.ks == pytest.approx(1.0, abs=1e-9)
        assert best.decrease > 0.02 * start


def test_q_prime_is_our_b_end_point_nearest_the_printed_one(study: paper.PaperStudy) -> None:
    printed = next(p for p in paper.PRINTED if p.name == "q'").q
    # It matches the printed q' in q1, q2 and q4 to the printed digits; q3 is the typo.
    np.testing.assert_allclose(paper.wrap(study.points["q'"] - printed)[[0, 1, 3]], 0.0, atol=0.005)


def test_task_priority_is_best_projection_for_identity_weighting(study: paper.PaperStudy) -> None:
    for gains in (*FIG3, FIG4[1]):
        assert study.priority_gap(gains) < 1e-9
    for point in study.points:
        best, priority = study.best_steps[point]["best"], study.best_steps[point]["priority"]
        assert best.torque_norm == pytest.approx(priority.torque_norm, rel=1e-12)


def test_printed_configurations_against_p0_and_their_printed_torques(study: paper.PaperStudy) -> None:
    checks = {check.printed.name: check for check in study.checks}
    assert {name for name, check in checks.items() if check.on_target} == {"q_M", "q''"}
    assert checks["q_M"].torque_norm == pytest.approx(2.57, abs=0.005)
    # The printed q_m and q' are off p0 by far more than their rounding allows.
    for name in ("q_m", "q'"):
        assert checks[name].position_error > 5 * checks[name].rounding_bound
    for reading in study.readings:
        assert reading.on_target
    # q'' as printed is a rest point of (b): iterating it moves it by less than its rounding.
    settled = study.settled["q''"]
    assert settled.result.converged
    assert paper.angular_distance(settled.q, checks["q''"].printed.q) < 0.01


@pytest.mark.xfail(
    strict=True,
    raises=AssertionError,
    reason="finding: the true maximum of |tau| at p0 is 2.988 at q = (3.00, -2.32, -0.53, -0.04); "
    "q_M (|tau| = 2.572) is not even a local maximum",
)
def test_q_M_is_the_absolute_maximum(study: paper.PaperStudy) -> None:
    assert study.maximum.torque_norm == pytest.approx(2.57, abs=0.005)


def test_finding_the_maximum_at_p0_is_2_988_elsewhere(study: paper.PaperStudy) -> None:
    assert study.maximum.torque_norm == pytest.approx(2.988, abs=0.0005)
    np.testing.assert_allclose(study.maximum.q, [3.00, -2.32, -0.53, -0.04], atol=0.005)
    printed = next(p for p in paper.PRINTED if p.name == "q_M").q
    assert float(paper.angular_distance(study.maximum.q, printed)) > 0.5


def test_a_is_numerically_steadier_than_b_at_the_same_gains(study: paper.PaperStudy) -> None:
    # "A stabile convergence was obtained [by (b)] with smaller values of kp, ks": at
    # (a)'s gains (b) takes a step of more than half a turn, which is no increment at
    # all (the joint angle aliases); (a) never does.
    a, b = study.runs["best@0.5/0.25"], study.runs["gradient@0.5/0.25"]
    assert a.max_step < np.pi < b.max_step


def test_shape_difference_separates_different_flows(study: paper.PaperStudy) -> None:
    # The measure must be able to fail: (a) and (b) at the same gains are different flows.
    same_gains = [study.runs[g.label] for g in (Gains("best", 0.05, 0.025), FIG4[0])]
    assert paper.shape_difference(*same_gains) > SAME_FORM


def test_best_step_matches_the_sampled_curve() -> None:
    hand, torque = paper.paper_tasks()
    for method in ("best", "gradient"):
        curve = paper.torque_increments(PAPER_Q0, method, kp=0.05)
        best = paper.best_step(PAPER_Q0, method, kp=0.05)
        assert best.ks is not None
        assert best.torque_norm <= curve.min() + 1e-12
        assert abs(paper.STEP_SIZES[np.argmin(curve)] - best.ks) <= paper.STEP_SIZES[1]
        dq = redik.step(hand, torque, PAPER_Q0, method=method, kp=0.05, ks=best.ks).dq
        tau = torque.residual(PAPER_Q0) + torque.jacobian(PAPER_Q0) @ dq
        assert np.linalg.norm(tau) == pytest.approx(best.torque_norm, rel=1e-12)


def _command(*arguments: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "redik", "paper", *arguments], capture_output=True, text=True, timeout=1800
    )


@pytest.mark.slow
def test_redik_paper_quick_writes_every_file(tmp_path: Path) -> None:
    out = tmp_path / "paper"
    finished = _command("--out", str(out), "--quick", "--no-progress")
    assert finished.returncode == 0, finished.stderr
    for name in OUTPUTS:
        assert (out / name).stat().st_size > 0, name
    for name in OUTPUTS[:-1]:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["quick"] is True
    for label, run in summary["runs"].items():
        assert {"q", "torque_norm", "iterations", "converged", "method", "kp", "ks"} <= run.keys(), label
        assert len(run["q"]) == 4
    assert summary["runs"]["best@0.5/0.25"]["torque_norm"] == pytest.approx(1.2170364, abs=1e-6)
    for point in ("q0", "q'", "q''"):
        assert set(summary["step_size"]["points"][point]["best_ks"]) == {"best", "gradient", "priority"}
    assert summary["step_size"]["points"]["q0"]["best_ks"]["best"] == pytest.approx(1.0)
    workspace = summary["workspace"]
    assert workspace["targets"] >= 1 and workspace["starts_per_target"] >= 1
    for method in ("best", "gradient", "priority"):
        stats = workspace[method]
        assert 0.0 <= stats["global_rate"] <= 1.0
        assert stats["median_iterations"] >= 1
        assert stats["median_cost_ratio"] >= 1.0 - 1e-9
    assert "wrote" in finished.stdout and "global" in finished.stdout


def test_redik_paper_is_in_the_command_line() -> None:
    finished = subprocess.run(
        [sys.executable, "-m", "redik", "--help"], capture_output=True, text=True, timeout=60
    )
    assert finished.returncode == 0 and "paper" in finished.stdout
    help_text = _command("--help")
    assert help_text.returncode == 0 and "--quick" in help_text.stdout and "--out" in help_text.stdout
    # argparse wraps the description: compare without the line breaks.
    described = " ".join(help_text.stdout.split())
    for name in OUTPUTS:
        assert name in described, f"redik paper --help does not list {name}"


def test_redik_paper_rejects_bad_workers(tmp_path: Path) -> None:
    finished = _command("--out", str(tmp_path), "--workers", "0")
    assert finished.returncode == 2
    assert "--workers must be at least 1" in finished.stderr
    assert "Traceback" not in finished.stderr


def test_the_slow_gradient_run_needs_the_cap_the_paper_page_states() -> None:
    # docs/paper.md: at (0.005, 0.0025), (b) converges in 4 319 iterations; the default cap stops it early.
    hand, torque = paper.paper_tasks()
    settings = dict(method="gradient", kp=0.005, ks=0.0025, tol=1e-10)
    capped = redik.solve(hand, torque, paper.Q0, **settings)
    assert not capped.converged and capped.iterations == 1000
    assert round(float(np.linalg.norm(torque.residual(capped.q))), 4) == 1.7913
    enough = redik.solve(hand, torque, paper.Q0, max_iter=4319, **settings)
    assert enough.converged and enough.iterations == 4319
    assert round(float(np.linalg.norm(torque.residual(enough.q))), 4) == 1.8010
    assert not redik.solve(hand, torque, paper.Q0, max_iter=4318, **settings).converged
