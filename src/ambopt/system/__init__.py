"""System assembly: rotor, bearings, sensors and (later) electronics and support."""

from .model import BearingModel, System, build_system

__all__ = ["BearingModel", "System", "build_system"]
