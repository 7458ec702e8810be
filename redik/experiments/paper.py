r"""Section 6 of the paper, reproduced: the runs behind Figs. 3-6 and its printed numbers.

The setting is the paper's: the planar 4R arm of Fig. 2 (``planar_4r``), the
primary task p(q) = p0 = (1.2, 0.9), the secondary task the static torques
tau = J_P^T f of the force f = (0, 1) at the tip, A = I, and the start
q0 = (2.43, -2.18, 0.70, -1.57). Approach (a) is ``method="best"``, eq. (29);
approach (b) is ``method="gradient"``, eq. (28); ``"priority"`` (eq. 16) runs
beside both.

The cost is c = 1/2 |tau|^2 with ds = -ks tau. The paper writes c = tau^T tau;
its statement that ks = 1.0 is the best step of (a) (Fig. 6) holds exactly
under the 1/2 convention, which is therefore the one its gains refer to.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import pinocchio as pin
from numpy.typing import ArrayLike

import redik
from redik.resolve.methods import Method

from .ground_truth import PAPER_LINKS, Extremum, joint_positions, static_torques, torque_extremum, wrap

#: The initial estimate q^0 of Section 6.
Q0 = np.array([2.43, -2.18, 0.70, -1.57])
#: The primary task's target p0.
TARGET = np.array([1.2, 0.9])
#: The force f at the end effector, as a 3-force of the world frame.
FORCE = np.array([0.0, 1.0, 0.0])
#: Iteration cap of the paper's runs: far above what the slowest of them needs.
MAX_ITER = 200_000
#: Range of ks in Fig. 6.
STEP_SIZES = np.linspace(0.0, 2.0, 401)
#: kp of the linear increments of Fig. 6: the secondary step alone (see :func:`torque_increments`).
FIG6_KP = 0.0
#: The step sizes at which the true, not the linearised, |tau| after a step is searched.
TRUE_STEP_SIZES = np.linspace(0.0, 8.0, 1601)


@dataclass(frozen=True)
class Gains:
    """A method with its primary and secondary gains, and how its solver steps."""

    method: Method
    kp: float
    ks: float
    step_control: Literal["fixed", "line_search"] = "fixed"
    """``"fixed"``: the paper's eq. (35) at these gains; ``"line_search"``: the gains start a line search."""
    damping: float = 0.0
    """The ``damping`` option of the solver (lambda of damped least squares)."""
    adapt: bool = True
    """With the line search: whether its damping adapts (``False``: the stack's ``damping`` throughout)."""

    @property
    def label(self) -> str:
        """Short name: ``best@0.5/0.25``, ``best+line_search`` or ``best+line_search(fixed)+damping0.1``."""
        if self.step_control == "line_search":
            label = f"{self.method}+line_search" + ("" if self.adapt else "(fixed)")
        else:
            label = f"{self.method}@{self.kp:g}/{self.ks:g}"
        return label + (f"+damping{self.damping:g}" if self.damping else "")

    @property
    def control(self) -> Literal["fixed"] | redik.LineSearch:
        """The solver's ``step_control``."""
        return redik.LineSearch(adapt=self.adapt) if self.step_control == "line_search" else "fixed"


#: Fig. 3: approach (a) at the paper's two gain pairs.
FIG3 = (Gains("best", 0.5, 0.25), Gains("best", 0.05, 0.025))
#: Fig. 4: approach (b) at the paper's two gain pairs.
FIG4 = (Gains("gradient", 0.05, 0.025), Gains("gradient", 0.005, 0.0025))


def with_method(gains: Sequence[Gains], method: Method) -> tuple[Gains, ...]:
    """The same gain pairs run by another method."""
    return tuple(Gains(method, g.kp, g.ks) for g in gains)


@dataclass(frozen=True)
class PrintedConfiguration:
    """A configuration as Section 6 prints it, digits included."""

    name: str
    digits: tuple[str, ...]
    """The four joint angles as printed, in radians."""
    torque_norm: float | None
    """The |tau| printed with it, if any."""
    claim: str
    """What the paper says it is."""

    @property
    def q(self) -> np.ndarray:
        """(4,) the printed angles."""
        return np.array([float(d) for d in self.digits])

    @property
    def rounding(self) -> np.ndarray:
        """(4,) half a unit of each angle's last printed digit."""
        return np.array([0.5 * 10.0 ** -len(d.partition(".")[2]) for d in self.digits])


#: Every configuration Section 6 prints, with what it says about each.
PRINTED: tuple[PrintedConfiguration, ...] = (
    PrintedConfiguration("q0", ("2.43", "-2.18", "0.70", "-1.57"), None, "initial estimate, close to q_M"),
    PrintedConfiguration("q_M", ("2.42", "-2.29", "0.71", "-1.57"), 2.57, "absolute maximum of |tau|"),
    PrintedConfiguration("q_m", ("0.08", "1.142", "0.24", "-3.15"), 1.22, "absolute minimum of |tau|"),
    PrintedConfiguration("q'", ("1.61", "-2.06", "1.22", "-3.84"), None, "where (b) stabilised"),
    PrintedConfiguration("q''", ("1.03", "-3.44", "2.89", "-6.36"), None, "where (b) stabilised"),
)


@functools.cache
def paper_robot() -> redik.Robot:
    """The paper's 4R arm (Fig. 2), loaded once per process: the study builds its tasks hundreds of times."""
    return redik.load("planar_4r")


def paper_tasks(target: ArrayLike = TARGET) -> tuple[redik.PositionTask, redik.StaticTorqueTask]:
    """The primary task p(q) = target and the secondary task tau = J_P^T f on the 4R."""
    robot = paper_robot()
    hand = redik.PositionTask(robot, "ee", target=target, axes="xy")
    torque = redik.StaticTorqueTask(robot, "ee", force=FORCE)
    return hand, torque


def torque_minimum(target: ArrayLike = TARGET) -> Extremum:
    """The true absolute minimum of |tau| at a target (the independent ground truth)."""
    return torque_extremum(target, FORCE[:2], PAPER_LINKS)


def torque_maximum(target: ArrayLike = TARGET) -> Extremum:
    """The true absolute maximum of |tau| at a target."""
    return torque_extremum(target, FORCE[:2], PAPER_LINKS, maximum=True)


def angular_distance(q: ArrayLike, reference: ArrayLike) -> np.ndarray:
    """|q - reference| with each joint difference wrapped to (-pi, pi], over the last axis.

    Joint angles that differ by 2 pi are the same arm, so the paper's
    e_q = |q^r - q_m| is measured on the torus.
    """
    return np.linalg.norm(wrap(np.asarray(q) - np.asarray(reference)), axis=-1)


@dataclass(frozen=True)
class Run:
    """One run of eq. (35) with its convergence norms."""

    gains: Gains
    result: redik.Result
    e_p: np.ndarray
    """(r + 1,) |p^r - p0| in metres."""
    e_q: np.ndarray
    """(r + 1,) |q^r - q_m| in radians, to the true minimiser q_m."""
    e_tau: np.ndarray
    """(r + 1,) |tau^r| in N m."""

    @property
    def q(self) -> np.ndarray:
        """(4,) where the run stopped."""
        return self.result.q

    @property
    def torque_norm(self) -> float:
        """|tau| where the run stopped."""
        return float(self.e_tau[-1])

    @property
    def max_step(self) -> float:
        """The largest joint step |q^{r+1} - q^r| of the run, in radians."""
        steps = np.diff(self.result.history.q, axis=0)
        return float(np.linalg.norm(steps, axis=1).max(initial=0.0))

    @property
    def pseudo_time(self) -> np.ndarray:
        """(r + 1,) iteration times ks: the time of the flow that eq. (35) discretises."""
        return self.gains.ks * np.arange(self.e_q.size)


def run(gains: Gains, minimiser: ArrayLike, q0: ArrayLike = Q0, max_iter: int = MAX_ITER) -> Run:
    """Iterate eq. (35) with the paper's tasks until the step vanishes (tol 1e-10)."""
    hand, torque = paper_tasks()
    result = redik.solve(
        hand, torque, q0, method=gains.method, kp=gains.kp, ks=gains.ks, max_iter=max_iter, tol=1e-10
    )
    history = result.history
    return Run(
        gains,
        result,
        e_p=history.primary,
        e_q=angular_distance(history.q, minimiser),
        e_tau=np.sqrt(2.0 * history.cost),
    )


def normalised(values: np.ndarray) -> np.ndarray:
    """values / max(values): the paper's normalisation of e_p, e_q and e_tau."""
    return values / np.max(values)


def shape_difference(first: Run, second: Run, samples: int = 2001) -> float:
    """How far apart the two normalised e_q curves are, against iteration * ks.

    Two runs with the same kp/ks ratio discretise the same flow with different
    steps, so "the same form of e_q" means the same curve of time
    t = r * ks. Returns the largest gap between the normalised curves over the
    times both runs cover (0 = identical, 1 = as far apart as possible).
    """
    end = min(first.pseudo_time[-1], second.pseudo_time[-1])
    times = np.linspace(0.0, end, samples)
    curves = [np.interp(times, r.pseudo_time, normalised(r.e_q)) for r in (first, second)]
    return float(np.max(np.abs(curves[0] - curves[1])))


def torque_increments(
    q: ArrayLike, method: Method, step_sizes: ArrayLike = STEP_SIZES, kp: float = FIG6_KP
) -> np.ndarray:
    """|tau + d tau| with the linear increment d tau = J_S dq, for each ks (Fig. 6).

    ``kp = 0`` isolates the secondary step: with a primary error (as at q0)
    the primary part kp J_PA^+ dp adds a ks-independent term to each method's
    d tau. It does not move the best ks of (a), which is exactly 1 for any kp
    (the term is orthogonal to the attainable range U U^T); it moves that of (b).
    """
    hand, torque = paper_tasks()
    q = np.asarray(q, dtype=float)
    tau, jacobian = torque.residual(q), torque.jacobian(q)
    norms = []
    for ks in np.asarray(step_sizes, dtype=float):
        dq = redik.step(hand, torque, q, method=method, kp=kp, ks=float(ks)).dq
        norms.append(np.linalg.norm(tau + jacobian @ dq))
    return np.array(norms)


@dataclass(frozen=True)
class BestStep:
    """The step size of a method that decreases |tau + d tau| most, at one q."""

    ks: float | None
    """The minimising ks >= 0, or ``None`` where no ks decreases |tau| at all."""
    torque_norm: float
    """|tau + d tau| at that ks (|tau| itself when ``ks`` is None)."""
    start: float
    """|tau| at q, the value at ks = 0 without a primary step."""

    @property
    def decrease(self) -> float:
        """|tau| - min over ks of |tau + d tau|."""
        return self.start - self.torque_norm


#: A decrease below this share of |tau| is no decrease (rounding of a stationary point).
NO_DECREASE = 1e-9


def best_step(q: ArrayLike, method: Method, kp: float = FIG6_KP) -> BestStep:
    """The ks >= 0 that minimises |tau + J_S dq(ks)| (Fig. 6), in closed form.

    Every method's dq is affine in ks (ds = -ks tau enters linearly), so
    tau + J_S dq = a + ks b and the minimiser is max(0, -a.b / |b|^2).
    """
    hand, torque = paper_tasks()
    q = np.asarray(q, dtype=float)
    tau, jacobian = torque.residual(q), torque.jacobian(q)
    at_zero, at_one = (redik.step(hand, torque, q, method=method, kp=kp, ks=ks).dq for ks in (0.0, 1.0))
    offset = tau + jacobian @ at_zero
    slope = jacobian @ (at_one - at_zero)
    start = float(np.linalg.norm(tau))
    ks = max(0.0, float(-(offset @ slope) / (slope @ slope))) if slope @ slope > 0.0 else 0.0
    value = float(np.linalg.norm(offset + ks * slope))
    if start - value <= NO_DECREASE * start:
        return BestStep(None, min(value, start), start)
    return BestStep(ks, value, start)


def true_best_step(q: ArrayLike, method: Method = "best", *, on_target: bool = False) -> tuple[float, float]:
    """The ks in :data:`TRUE_STEP_SIZES` minimising the true |tau| after the secondary step, and that |tau|.

    Fig. 6 (and :func:`best_step`) measures the linear increment d tau = J_S dq,
    for which ks = 1 is exactly the best step of (a). The true configuration
    after the step is another matter: at q (kp = 0, the step of ks = 1 scaled
    by ks) this returns the ks minimising |tau(q (+) ks dq)|, the hand moving
    off its target. With ``on_target``, q is first brought onto p0, and each
    trial is corrected back onto it by Gauss-Newton steps of the primary alone,
    as a line search does (:mod:`redik.solvers.runs`).
    """
    hand, torque = paper_tasks()
    model = hand.robot.model
    q = np.asarray(q, dtype=float)
    corrector = redik.Stack([hand], kp=1.0)

    def corrected(point: np.ndarray) -> np.ndarray:
        for _ in range(50):
            step = corrector.step(point)
            if step.residual_norms[0] <= 1e-12:
                break
            point = pin.integrate(model, point, step.dq)
        return point

    if on_target:
        q = corrected(q)
    dq = redik.step(hand, torque, q, method=method, kp=0.0, ks=1.0).dq
    norms = []
    for ks in TRUE_STEP_SIZES:
        trial = pin.integrate(model, q, ks * dq)
        norms.append(np.linalg.norm(torque.residual(corrected(trial) if on_target else trial)))
    best = int(np.argmin(norms))
    return float(TRUE_STEP_SIZES[best]), float(norms[best])


@dataclass(frozen=True)
class PrintedCheck:
    """A printed configuration checked against the primary task and its printed |tau|."""

    printed: PrintedConfiguration
    position: np.ndarray
    """(2,) p(q) of the printed q."""
    position_error: float
    """|p(q) - p0| in metres."""
    rounding_bound: float
    """The largest |p - p0| that rounding q to the printed digits can cause."""
    torque_norm: float
    """|tau| of the printed q (on p0 or not)."""

    @property
    def on_target(self) -> bool:
        """p(q) = p0 up to the rounding of the printed digits."""
        return self.position_error <= self.rounding_bound


def check_printed(printed: PrintedConfiguration) -> PrintedCheck:
    """Evaluate a printed configuration with the independent planar kinematics.

    Rounding angle i moves it by at most half a unit of its last digit, and
    joint i moves the tip by |p - o_i| per radian, so rounding alone puts the
    tip at most sum_i rounding_i |p - o_i| away from where it should be.
    """
    points = joint_positions(printed.q, PAPER_LINKS)
    levers = np.linalg.norm(points[-1] - points[:-1], axis=1)
    return PrintedCheck(
        printed,
        position=points[-1],
        position_error=float(np.linalg.norm(points[-1] - TARGET)),
        rounding_bound=float(printed.rounding @ levers),
        torque_norm=float(np.linalg.norm(static_torques(printed.q, FORCE[:2], PAPER_LINKS))),
    )


#: Readings of the two printed configurations that are not on p0 (see the README).
READINGS: tuple[PrintedConfiguration, ...] = (
    PrintedConfiguration(
        "q_m",
        ("-0.08", "1.42", "0.24", "-3.15"),
        1.22,
        "q_m with the sign of q1 restored and 1.142 read as 1.42",
    ),
    PrintedConfiguration(
        "q'", ("1.61", "-2.06", "0.01", "-3.84"), None, "q' with q3 = 1.22 replaced by our run's 0.01"
    ),
)

#: The method that iterates each printed final configuration: the one the paper says
#: reached it, at its smallest gains (the paper does not say which pair reached q', q'').
PRODUCED_BY = {"q_m": Gains("best", 0.05, 0.025), "q'": FIG4[1], "q''": FIG4[1]}


@dataclass(frozen=True)
class PaperStudy:
    """Everything behind Figs. 3-6 and the reproduction table."""

    minimum: Extremum
    """The true absolute minimum of |tau| at p0 (ground truth)."""
    maximum: Extremum
    """The true absolute maximum of |tau| at p0."""
    runs: dict[str, Run]
    """Every run from q0, by :attr:`Gains.label`."""
    checks: tuple[PrintedCheck, ...]
    """The printed configurations, checked."""
    readings: tuple[PrintedCheck, ...]
    """Our readings of the printed configurations that are off p0, checked."""
    settled: dict[str, Run]
    """Each printed final configuration, iterated by the method that produced it."""
    points: dict[str, np.ndarray]
    """The configurations of Fig. 6: ``q0``, ``q'`` and ``q''`` (our (b) end points)."""
    best_steps: dict[str, dict[Method, BestStep]]
    """Best ks per point of ``points`` and method, at kp = FIG6_KP."""
    curves: dict[str, dict[Method, np.ndarray]]
    """|tau + d tau| over STEP_SIZES per point and method."""
    along_iterations: np.ndarray
    """Iterates of the (b) run of FIG4[0] at which the best ks is taken."""
    along: dict[Method, list[float | None]]
    """Best ks of each method at those iterates."""
    q0_best_ks_by_kp: dict[float, float | None]
    """Best ks of (b) at q0 for kp = FIG6_KP and the kp of each (a) and (b) run."""
    true_best_steps: dict[str, tuple[float, float]]
    """(a)'s best ks for the true |tau| after the step and that |tau| (:func:`true_best_step`),
    at q0 (``"q0"``) and from q0 brought onto p0 with every trial corrected (``"q0 on p0"``)."""

    def gap(self, method: Method) -> float:
        """:func:`shape_difference` of the method's two gain pairs (FIG3's, or FIG4's for (b))."""
        pairs = FIG4 if method == "gradient" else FIG3
        first, second = (self.runs[g.label] for g in with_method(pairs, method))
        return shape_difference(first, second)

    def priority_gap(self, gains: Gains) -> float:
        """Largest |q_best - q_priority| over the whole run from q0 at the same gains."""
        best = self.runs[Gains("best", gains.kp, gains.ks).label].result.history.q
        priority = self.runs[Gains("priority", gains.kp, gains.ks).label].result.history.q
        if best.shape != priority.shape:
            return float("inf")
        return float(np.abs(best - priority).max())


def paper_study(along_every: int = 5) -> PaperStudy:
    """Run Section 6: every run from q0, the printed numbers, and the step sizes of Fig. 6."""
    minimum, maximum = torque_minimum(), torque_maximum()
    # Beyond the figures: (a) at (b)'s smallest gains, and (b) at (a)'s gains, which the
    # paper calls unstable ("a stabile convergence was obtained with smaller values").
    schedule = {
        *FIG3,
        *FIG4,
        *with_method(FIG3 + FIG4, "priority"),
        *with_method(FIG4, "best"),
        *with_method(FIG3[:1], "gradient"),
    }
    runs = {g.label: run(g, minimum.q) for g in sorted(schedule, key=lambda g: (g.method, -g.ks))}
    printed = {p.name: p for p in PRINTED}
    settled = {name: run(gains, minimum.q, q0=printed[name].q) for name, gains in PRODUCED_BY.items()}
    # Fig. 6's q' is the end point of (b) nearest the printed q'; q'' is the other one.
    ends = sorted((runs[g.label].q for g in FIG4), key=lambda q: float(angular_distance(q, printed["q'"].q)))
    points = {"q0": Q0, "q'": ends[0], "q''": ends[1]}
    methods: tuple[Method, ...] = ("best", "gradient", "priority")
    best_steps = {name: {m: best_step(q, m) for m in methods} for name, q in points.items()}
    curves = {name: {m: torque_increments(q, m) for m in methods} for name, q in points.items()}
    history = runs[FIG4[0].label].result.history.q
    along_iterations = np.arange(0, len(history), along_every)
    along = {m: [best_step(history[r], m).ks for r in along_iterations] for m in methods}
    kps = sorted({FIG6_KP, *(g.kp for g in FIG3 + FIG4)})
    q0_best_ks_by_kp = {kp: best_step(Q0, "gradient", kp=kp).ks for kp in kps}
    true_best_steps = {"q0": true_best_step(Q0), "q0 on p0": true_best_step(Q0, on_target=True)}
    return PaperStudy(
        minimum,
        maximum,
        runs,
        tuple(check_printed(p) for p in PRINTED),
        tuple(check_printed(p) for p in READINGS),
        settled,
        points,
        best_steps,
        curves,
        along_iterations,
        along,
        q0_best_ks_by_kp,
        true_best_steps,
    )
