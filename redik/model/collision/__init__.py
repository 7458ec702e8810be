"""Collision geometry: obstacles, the robot's collision pairs, and their distances with gradients."""

from .distances import CollisionPairs, Distances
from .obstacle import Obstacle

__all__ = ["CollisionPairs", "Distances", "Obstacle"]
