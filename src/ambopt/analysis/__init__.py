"""Analyses: pure functions from a system model to frozen results."""

from .campbell import CampbellResult, campbell, mac_matrix, synchronous_crossings
from .modal import ModalResult, complex_modes, modal_analysis, modes_at_speed

__all__ = [
    "CampbellResult",
    "ModalResult",
    "campbell",
    "complex_modes",
    "mac_matrix",
    "modal_analysis",
    "modes_at_speed",
    "synchronous_crossings",
]
