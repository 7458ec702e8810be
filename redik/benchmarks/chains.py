"""Planar N-R chains, generated as URDF, for the scaling study of ``redik bench``."""

from __future__ import annotations

import tempfile
from pathlib import Path

from ..errors import InvalidInput
from ..model.loading import load
from ..model.robot import Robot

#: Reach of every generated chain, the paper's 4R reach (1.0 + 0.9 + 0.8 + 0.7).
REACH = 3.4


def planar_chain_urdf(joints: int, reach: float = REACH) -> str:
    """URDF text of a planar arm of ``joints`` parallel revolute z-joints of equal length.

    Links are 1 kg slender rods, so torque and inertia tasks are defined;
    the tip frame is ``ee``, as on ``planar_4r``.
    """
    if joints < 1:
        raise InvalidInput(f"a chain needs at least one joint, got {joints}")
    length = reach / joints
    inertia = length * length / 12.0
    parts = [f'<?xml version="1.0"?>\n<robot name="planar_{joints}r">', '  <link name="link0"/>']
    for i in range(1, joints + 1):
        parts.append(
            f'  <link name="link{i}"><inertial><origin xyz="{length / 2:.12g} 0 0"/><mass value="1"/>'
            f'<inertia ixx="1e-4" ixy="0" ixz="0" iyy="{inertia:.12g}" iyz="0" izz="{inertia:.12g}"/>'
            f'</inertial><visual><origin xyz="{length / 2:.12g} 0 0"/>'
            f'<geometry><box size="{length:.12g} 0.03 0.02"/></geometry></visual></link>'
        )
        offset = 0.0 if i == 1 else length
        parts.append(
            f'  <joint name="joint{i}" type="revolute"><parent link="link{i - 1}"/><child link="link{i}"/>'
            f'<origin xyz="{offset:.12g} 0 0"/><axis xyz="0 0 1"/><limit lower="-12.566370614359172" '
            'upper="12.566370614359172" effort="100" velocity="10"/></joint>'
        )
    parts.append('  <link name="ee"/>')
    parts.append(
        f'  <joint name="ee_joint" type="fixed"><parent link="link{joints}"/><child link="ee"/>'
        f'<origin xyz="{length:.12g} 0 0"/></joint>'
    )
    parts.append("</robot>\n")
    return "\n".join(parts)


def planar_chain(joints: int, reach: float = REACH) -> Robot:
    """Load a generated planar chain, written once to the temporary directory."""
    folder = Path(tempfile.gettempdir()) / "redik-chains"
    folder.mkdir(exist_ok=True)
    path = folder / f"planar_{joints}r_{reach:g}.urdf"
    text = planar_chain_urdf(joints, reach)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)
    return load(path)
