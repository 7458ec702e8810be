"""
The compiled core of redik: each submodule is a room of the package (see its Python home).
"""

from redik._native import (
    collision as collision,
    limits as limits,
    model as model,
    resolve as resolve,
    solvers as solvers,
    tasks as tasks,
    trajectory as trajectory
)


PINOCCHIO_VERSION: str = '4.1.0'

COMPILER: str = 'gcc 12.2.0'

COAL_VERSION: str = '3.0.3'

EIGEN_VERSION: str = '3.4.1'
