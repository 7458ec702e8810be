"""redik in a physics simulator: a ``redik.Controller`` driving a MuJoCo arm in closed loop.

Every other run of redik integrates its own increments, so the robot is
exactly where the step put it. Here MuJoCo simulates the arm, with its
dynamics, its actuators' finite gains, gravity, a payload and the contacts
with the obstacles, and the tracking error comes back through the joints:

- ``MujocoArm`` builds the MuJoCo model from the robot's own URDF
  (``redik.sim.urdf``), with position servos or torque control, and the
  obstacles of a ``redik.Collisions`` as MuJoCo geoms;
- ``run`` closes the loop and returns a ``Record`` of what MuJoCo measured.

It needs the ``[mujoco]`` extra (``pip install "redik[mujoco]"``); ``import
redik`` never imports it.
"""

try:
    import mujoco  # noqa: F401  (checked first, for the error below)
except ImportError as _missing:
    raise ImportError(
        "redik.sim needs MuJoCo, which is not installed: pip install 'redik[mujoco]'"
    ) from _missing

from .arm import CONTROLS, Contact, Control, MujocoArm, Payload
from .loop import Record, run

__all__ = ["CONTROLS", "Contact", "Control", "MujocoArm", "Payload", "Record", "run"]
