"""Robots: the Pinocchio model cut to a chain, its kinematics, weighting and the zoo of arms."""

from . import zoo
from .kinematics import Kinematics
from .robot import Robot, load

__all__ = ["Kinematics", "Robot", "load", "zoo"]
