"""Types of the compiled kernels (C++ in native/); each is documented where redik calls it."""

from collections.abc import Callable

import numpy as np

compiler: str
LAPACK_FROM: int

# redik.resolve.linalg
def qr_pivoted(a: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...
def rank_revealing(m: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]: ...
def min_norm_solve(
    q: np.ndarray, r_factor: np.ndarray, perm: np.ndarray, rank: int, b: np.ndarray, damping: float
) -> np.ndarray: ...
def least_squares(
    m: np.ndarray, b: np.ndarray, damping: float, tol: float
) -> tuple[np.ndarray, np.ndarray, int]: ...
def cholesky_solve(a: np.ndarray, b: np.ndarray) -> np.ndarray: ...

# redik.resolve.methods
def null_projector(null: np.ndarray, weighting: np.ndarray, weighted: bool) -> np.ndarray: ...
def weighted_pseudoinverse(
    jacobian: np.ndarray,
    wanted: np.ndarray,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    tol: float,
) -> tuple[np.ndarray, np.ndarray, int]: ...
def best_projection(
    jacobian: np.ndarray, null: np.ndarray, wanted: np.ndarray, damping: float, tol: float
) -> tuple[np.ndarray, np.ndarray, int]: ...
def gradient_projection(
    jacobian: np.ndarray, projector: np.ndarray, wanted: np.ndarray, damping: float, tol: float
) -> np.ndarray: ...
def task_priority(
    jacobian: np.ndarray, projector: np.ndarray, wanted: np.ndarray, damping: float, tol: float
) -> np.ndarray: ...
def reduce_null(jacobian: np.ndarray, null: np.ndarray, tol: float) -> tuple[np.ndarray, int]: ...
def resolve(
    jacobians: np.ndarray,
    wanted: np.ndarray,
    dims: np.ndarray,
    method: int,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    rtol: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]: ...
def primary_decomposition(
    jacobian: np.ndarray, weighting: np.ndarray, weighted: bool, damping: float, rtol: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

# redik.resolve.saturation and redik.resolve.damped
def most_critical(
    total: np.ndarray, saturated: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[int, float]: ...
def saturate(
    jacobians: np.ndarray,
    wanted: np.ndarray,
    dims: np.ndarray,
    method: int,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    rtol: float,
    lower: np.ndarray,
    upper: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool]: ...
def damped_step(
    jacobian: np.ndarray,
    residual: np.ndarray,
    damping: float,
    lower: np.ndarray,
    upper: np.ndarray,
    dq: np.ndarray,
) -> None: ...

# redik.resolve.active_set
def constrain(
    jacobians: np.ndarray,
    wanted: np.ndarray,
    dims: np.ndarray,
    method: int,
    weighting: np.ndarray,
    weighted: bool,
    damping: float,
    rtol: float,
    lower: np.ndarray,
    upper: np.ndarray,
    rows: np.ndarray,
    bounds: np.ndarray,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, bool, np.ndarray, np.ndarray]: ...

# redik.resolve._kernel
class Workspace:
    def __init__(
        self,
        dims: np.ndarray,
        weights: np.ndarray,
        gains: np.ndarray,
        method: int,
        weighted: bool,
        damping: float,
        rtol: float,
        limited: bool,
        nv: int,
        count: int = 1,
    ) -> None: ...
    def iterate(
        self,
        jacobians: np.ndarray,
        residuals: np.ndarray,
        weighting: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        rows: np.ndarray,
        bounds: np.ndarray,
        active: np.ndarray,
    ) -> float: ...
    def iterate_batch(
        self,
        jacobians: np.ndarray,
        residuals: np.ndarray,
        weighting: np.ndarray,
        lower: np.ndarray,
        upper: np.ndarray,
        active: np.ndarray,
    ) -> None: ...
    @property
    def increments(self) -> np.ndarray: ...
    @property
    def summary(self) -> np.ndarray: ...
    @property
    def saturated(self) -> np.ndarray: ...
    @property
    def step_norms(self) -> np.ndarray: ...
    @property
    def bad_rows(self) -> np.ndarray: ...
    @property
    def count(self) -> int: ...

def set_threads(threads: int) -> None: ...
def threads() -> int: ...

# redik.model.lie
def log3(rotation: np.ndarray) -> np.ndarray: ...
def log6_and_jacobian(placement: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...
def pose_error(
    target_inverse: np.ndarray,
    placement: np.ndarray,
    jacobian_world: np.ndarray,
    residual: np.ndarray,
    jacobian: np.ndarray,
) -> None: ...
def pose_residual_rate(
    target_inverse: np.ndarray, placement: np.ndarray, velocity: np.ndarray, rate: np.ndarray
) -> None: ...
def rigid_inverse(placement: np.ndarray, inverse: np.ndarray) -> bool: ...

# redik.limits
def tangent_bounds(
    q: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    index: np.ndarray,
    step_lower: np.ndarray,
    step_upper: np.ndarray,
) -> None: ...
def clamp(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> None: ...
def wrap(q: np.ndarray, lower: np.ndarray, upper: np.ndarray, periodic: np.ndarray) -> None: ...
def narrow(lower: np.ndarray, upper: np.ndarray, low: np.ndarray, high: np.ndarray) -> None: ...

# redik.tasks
def torque_contract(
    jacobian: np.ndarray, derivative: np.ndarray, wrench: np.ndarray, torque: np.ndarray, out: np.ndarray
) -> None: ...
def manipulability_contract(derivative: np.ndarray, cofactor: np.ndarray) -> np.ndarray: ...

# redik.model.collision.distances
class PairKernel:
    def __init__(
        self,
        placements: np.ndarray,
        results: np.ndarray,
        segments: np.ndarray,
        radii: np.ndarray,
        boxes: np.ndarray,
        geometries: np.ndarray,
        joints: np.ndarray,
        supports: np.ndarray,
        motion: np.ndarray,
        slack: float,
    ) -> None: ...
    def cull(self, threshold: float, margin: float = ...) -> None: ...
    def select(self, pairs: np.ndarray) -> None: ...
    @property
    def selected(self) -> np.ndarray: ...
    def read(self, within: float) -> tuple[np.ndarray, np.ndarray, int]: ...
    def witness(
        self, jacobian: np.ndarray, pairs: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...
    def know(self, margin: float) -> tuple[int, bool]: ...
    def damper(
        self, jacobian: np.ndarray, margin: float, influence: float, xi: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...
    def uncertified(self, dq: np.ndarray, margin: float) -> int: ...
    def absorb(self) -> int: ...
    def motion_fraction(self, margin: float, influence: float) -> tuple[float, int]: ...
    def landed(self) -> tuple[bool, int]: ...
    @property
    def map(self) -> np.ndarray: ...
    @property
    def lower(self) -> np.ndarray: ...
    @property
    def distance(self) -> np.ndarray: ...
    @property
    def measured(self) -> np.ndarray: ...
    @property
    def reach(self) -> np.ndarray: ...

# redik.solvers.reach
class FrameKinematics:
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def threadsafe(self) -> bool: ...

class Chain(FrameKinematics):
    def __init__(
        self,
        kinds: np.ndarray,
        axes: np.ndarray,
        q_index: np.ndarray,
        v_index: np.ndarray,
        placements: np.ndarray,
        support: np.ndarray,
        frame: np.ndarray,
        neutral: np.ndarray,
        nv: int,
    ) -> None: ...

class PythonKinematics(FrameKinematics):
    def __init__(
        self,
        frame: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
        integrate: Callable[[np.ndarray, np.ndarray], np.ndarray],
        neutral: np.ndarray,
        nv: int,
    ) -> None: ...

def frame_kinematics(kinematics: FrameKinematics, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...
def integrate(kinematics: FrameKinematics, q: np.ndarray, dq: np.ndarray) -> np.ndarray: ...

class PythonClearance:
    def __init__(
        self,
        begin: Callable[[np.ndarray], None],
        keeps: Callable[[np.ndarray], bool],
        clear: Callable[[np.ndarray], bool],
        nq: int,
    ) -> None: ...

_Attempt = tuple[np.ndarray, float, int, bool, np.ndarray, np.ndarray]

class Reach:
    def __init__(
        self,
        kinematics: FrameKinematics,
        lower: np.ndarray,
        upper: np.ndarray,
        index: np.ndarray,
        periodic: np.ndarray,
        tol: float,
    ) -> None: ...
    def descend(
        self, q: np.ndarray, target: np.ndarray, max_iter: int, clearance: PythonClearance | None = None
    ) -> _Attempt: ...
    def solve(
        self,
        q: np.ndarray,
        target: np.ndarray,
        max_iter: int,
        restarts: int,
        seed: int,
        clearance: PythonClearance | None = None,
    ) -> tuple[np.ndarray, bool, np.ndarray, np.ndarray, int, int, float, float]: ...
    def errors(self, q: np.ndarray, target: np.ndarray) -> tuple[float, float]: ...
    def solve_batch(
        self,
        starts: np.ndarray,
        targets: np.ndarray,
        max_iter: int,
        restarts: int,
        seeds: np.ndarray,
        threads: int = 0,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...
