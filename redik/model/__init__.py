"""Robots: the Pinocchio model cut to a chain, its kinematics and the zoo of arms."""

from . import zoo
from .kinematics import Kinematics
from .loading import load, load_string
from .robot import Robot

__all__ = ["Kinematics", "Robot", "load", "load_string", "zoo"]
