"""Time transients of the closed loop, linear and nonlinear (reference §§ 4.2.4–4.4).

Model: the transient plant (``transient.plant``): the linearized closed loop plus
correction inputs through which the nonlinear elements act: actuator forces from the
magnetic circuits with B–H saturation (at the relative rotor displacement and the
filtered coil currents), amplifier voltage clipping and current limit around the
current loop (eqs. 41–45), catcher contact with friction, gravity (−z), static loads,
unbalance at a constant or ramped speed, sensor runout and noise.  ``linear`` switches
every correction off (linearized forces, no limits, no catchers).

Two paths:

* ``reference``: the full model, scipy ``solve_ivp`` (Radau) at tight tolerances; the
  nonlinear elements are the Python actuator models (``actuator.state``), the
  ``SaturatingAmplifier`` law and ``catcher.contact_force``; the Jacobian is A(Ω) plus
  finite differences of the corrections through the few outputs they read.  The current
  limit holds |i| ≤ i_sat by zeroing an outward di/dt.
* ``fast``: the reduced plant, the compiled ETD2 kernel (``transient.kernels``) with fixed step;
  the current limit is a projection after each step.

The quantities the reference and the design studies use (levitation success eq. 166,
settling time, steady amplitude, D_max and its ISO 14839-2 zone) are computed by
``levitation_metrics`` and ``unbalance_metrics``.

The package, one job per module: ``plant`` (the closed loop and its input layout),
``reduction`` (the Rayleigh–Ritz basis), ``kernels`` (the compiled circuit solver and ETD2
integrator), ``state`` (flags, speed law, results), ``inputs`` (the corrections in Python),
``equilibrium`` (initial states), ``fast`` and ``reference`` (the two paths), ``dispatch`` (either),
``metrics`` and ``studies`` (the configured runs).
"""

from __future__ import annotations

from .dispatch import simulate
from .equilibrium import rigid_offset_state, static_equilibrium
from .fast import etd_matrices, run_fast, run_fast_until_steady
from .inputs import py_inputs
from .metrics import flux_at_max_current, levitation_metrics, steady_amplitude, unbalance_metrics
from .plant import CircuitTable, TransientPlant, build_plant, circuit_table
from .reduction import force_dofs, reduce_plant, reduced_plant, reduction_basis
from .reference import run_reference
from .state import STATUS, Flags, Speed, TransientResult
from .studies import (
    TransientStudy,
    harmonic_offset,
    levitation,
    min_clearance,
    plant_for,
    run_up,
    settle_time,
    slowest_decay,
    unbalance_transient,
)

__all__ = [
    "STATUS",
    "CircuitTable",
    "Flags",
    "Speed",
    "TransientPlant",
    "TransientResult",
    "TransientStudy",
    "build_plant",
    "circuit_table",
    "etd_matrices",
    "flux_at_max_current",
    "force_dofs",
    "harmonic_offset",
    "levitation",
    "levitation_metrics",
    "min_clearance",
    "plant_for",
    "py_inputs",
    "reduce_plant",
    "reduced_plant",
    "reduction_basis",
    "rigid_offset_state",
    "run_fast",
    "run_fast_until_steady",
    "run_reference",
    "run_up",
    "settle_time",
    "simulate",
    "slowest_decay",
    "static_equilibrium",
    "steady_amplitude",
    "unbalance_metrics",
    "unbalance_transient",
]
