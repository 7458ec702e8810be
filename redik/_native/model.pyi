"""The robot, its kinematics and the SE(3) logarithm (redik.model)."""

from typing import Annotated

import numpy
from numpy.typing import NDArray


class Robot:
    """A Pinocchio model handed over from Python (see redik.model.robot)."""

    def __init__(self, serialized: str) -> None:
        """The robot of the text of pinocchio.Model.saveToString()."""

    @property
    def nq(self) -> int: ...

    @property
    def nv(self) -> int: ...

    @property
    def njoints(self) -> int: ...

    @property
    def nframes(self) -> int: ...

    @property
    def mass(self) -> float:
        """The total mass, kg."""

    @property
    def lower(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """(nq,) lower position limits, -inf where unbounded."""

    @property
    def upper(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """(nq,) upper position limits, inf where unbounded."""

    @property
    def limit_index(self) -> Annotated[NDArray[numpy.int64], dict(shape=(None,), order='C')]:
        """
        (nv,) the q coordinate whose limits bound each tangent coordinate, or -1.
        """

    @property
    def periodic(self) -> Annotated[NDArray[numpy.bool_], dict(shape=(None,), order='C')]:
        """(nq,) revolute coordinates whose range spans a full turn."""

    @property
    def velocity_limit(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """(nv,) the URDF's joint speeds, inf where none."""

    @property
    def supports(self) -> Annotated[NDArray[numpy.bool_], dict(shape=(None, None), order='F')]:
        """(njoints, nv) which tangent coordinates move each body."""

    def frame_joint(self, frame: int) -> int:
        """The joint that moves a frame."""

    def integrate(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], dq: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)]) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """q (+) dq (nq,)."""

    def difference(self, q0: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], q1: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)]) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """q1 (-) q0 (nv,)."""

    def neutral(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """The neutral configuration (nq,)."""

    def normalized(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)], tol: float) -> bool:
        """
        Whether the (cos, sin) pairs and quaternions of q have unit norm, to tol.
        """

class Kinematics:
    """One thread's kinematics pass (see redik.model.kinematics)."""

    def __init__(self, robot: Robot) -> None: ...

    def compute(self, q: Annotated[NDArray[numpy.float64], dict(shape=(None,), writable=False)]) -> None:
        """The pass at q: forward kinematics and joint Jacobians."""

    @property
    def q(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]: ...

    @property
    def stamp(self) -> int:
        """Changes at every compute(), of any Kinematics."""

    def placement(self, frame: int) -> Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]:
        """The frame's world placement, homogeneous (4, 4)."""

    def joint_placement(self, joint: int) -> Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]:
        """The world placement of a joint's body (4, 4)."""

    def jacobian(self, frame: int, local: bool = False) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
        """The frame Jacobian (6, nv): world-aligned, or the body twist's."""

    def joint_jacobians(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
        """Every joint's Jacobian in the world frame, side by side (6, nv)."""

    def jacobian_derivative(self, frame: int) -> NDArray[numpy.float64]:
        """
        dJ/dq of the world-aligned frame Jacobian, (nv, nv, 6): [k, i, :] = dJ[:, i]/dq_k.
        """

    def gravity(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')]:
        """g(q) (nv,)."""

    def gravity_jacobian(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
        """dg/dq (nv, nv)."""

    def com(self) -> Annotated[NDArray[numpy.float64], dict(shape=(3), order='C')]:
        """The centre of mass (3,)."""

    def com_jacobian(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
        """dcom/dq (3, nv)."""

    def mass_matrix(self) -> Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]:
        """M(q) (nv, nv)."""

def log3(rotation: Annotated[NDArray[numpy.float64], dict(shape=(3, 3), order='F')]) -> Annotated[NDArray[numpy.float64], dict(shape=(3), order='C')]:
    """The rotation vector w (3,) with rotation = exp3(w), |w| in [0, pi]."""

def log6_and_jacobian(placement: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(6), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(6, 6), order='F')]]:
    """log6 (6,) and Jlog6 (6, 6) of a homogeneous transform (4, 4)."""

def rigid_inverse(placement: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')]) -> Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')] | None:
    """
    The inverse of a finite rigid transform (4, 4), or None if it is not one.
    """

def pose_error(target_inverse: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')], placement: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')], jacobian_world: Annotated[NDArray[numpy.float64], dict(shape=(None, None), writable=False)]) -> tuple[Annotated[NDArray[numpy.float64], dict(shape=(None,), order='C')], Annotated[NDArray[numpy.float64], dict(shape=(None, None), order='F')]]:
    """
    log6(T^-1 M) (6,) and Jlog6(T^-1 M) J_local (6, nv), from the world-aligned frame Jacobian.
    """

def pose_residual_rate(target_inverse: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')], placement: Annotated[NDArray[numpy.float64], dict(shape=(4, 4), order='F')], velocity: Annotated[NDArray[numpy.float64], dict(shape=(6), order='C')]) -> Annotated[NDArray[numpy.float64], dict(shape=(6), order='C')]:
    """
    How fast log6(T^-1 M) changes (6,) when the target moves at (dp_T/dt, w_T) and M stays.
    """
