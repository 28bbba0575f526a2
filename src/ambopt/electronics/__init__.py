"""Electronics: transfer-function blocks (sensor, controller, filters, amplifier) and
their well-conditioned state-space realization."""

from .blocks import (
    actuator_low_pass,
    amplifier,
    amplifier_loop_gains,
    lead_lag,
    low_pass,
    notch,
    pd_controller,
    sensor,
)
from .tf import StateSpace, TransferFunction, realize, series

__all__ = [
    "StateSpace",
    "TransferFunction",
    "actuator_low_pass",
    "amplifier",
    "amplifier_loop_gains",
    "lead_lag",
    "low_pass",
    "notch",
    "pd_controller",
    "realize",
    "sensor",
    "series",
]
