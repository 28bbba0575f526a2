"""Magnetic bearing actuators: B–H curves, magnetic circuits, heteropolar and homopolar
AMBs (forces, stiffnesses, coils, geometry, mass, feasibility), load capacity."""

from .bh import MU0, FroehlichBH, LinearBH, PiecewiseLinearBH, hiperco50
from .build import build_actuator, curve_of
from .capacity import LoadCapacity, force_map, load_capacity
from .circuit import Branch, IronSegment, solve_circuit
from .geometry import Constraint, HeteropolarGeometry, HomopolarGeometry, pole_face_area
from .heteropolar import HeteropolarAMB
from .homopolar import HomopolarAMB

__all__ = [
    "MU0",
    "Branch",
    "Constraint",
    "FroehlichBH",
    "HeteropolarAMB",
    "HeteropolarGeometry",
    "HomopolarAMB",
    "HomopolarGeometry",
    "IronSegment",
    "LinearBH",
    "LoadCapacity",
    "PiecewiseLinearBH",
    "build_actuator",
    "curve_of",
    "force_map",
    "hiperco50",
    "load_capacity",
    "pole_face_area",
    "solve_circuit",
]
