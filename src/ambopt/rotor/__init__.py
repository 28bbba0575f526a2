"""Flexible rotor: 6-DOF Timoshenko shaft elements, disks, assembly, damping."""

from .assembly import DOF, DiskProps, RotorModel, build_rotor
from .damping import rayleigh_coefficients

__all__ = ["DOF", "DiskProps", "RotorModel", "build_rotor", "rayleigh_coefficients"]
