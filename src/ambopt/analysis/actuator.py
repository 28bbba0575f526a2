"""Per-bearing actuator report: linear coefficients, bias flux, load capacity, coil,
mass, feasibility, and the force–current map behind the saturation plots."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from ..actuators.capacity import LoadCapacity, force_map, load_capacity
from ..actuators.protocol import Actuator
from ..system.model import BearingModel, System

__all__ = ["ActuatorResult", "actuator_report"]


@dataclass(frozen=True)
class ActuatorResult:
    """What results.json's `bearings` section says about one bearing (SI)."""

    name: str
    node: int  # 1-based
    type: str
    stiffness: np.ndarray  # 2×2 as used in K, N/m
    damping: np.ndarray  # 2×2 as used in C, N·s/m
    position_stiffness: float | None = None
    current_stiffness: float | None = None
    bias_flux_density: float | None = None
    load: LoadCapacity | None = None
    mass: float | None = None
    coil_resistance: float | None = None
    coil_inductance: float | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """One entry of the `bearings` section."""
        d = {
            "name": self.name,
            "node": self.node,
            "type": self.type,
            "stiffness_N_per_m": self.stiffness.tolist(),
            "damping_N_s_per_m": self.damping.tolist(),
            "position_stiffness_N_per_m": self.position_stiffness,
            "current_stiffness_N_per_A": self.current_stiffness,
            "bias_flux_density_T": self.bias_flux_density,
            "load_capacity_N": None if self.load is None else self.load.force,
            "mass_kg": self.mass,
            "coil_resistance_ohm": self.coil_resistance,
            "coil_inductance_H": self.coil_inductance,
        }
        if self.load is not None:
            d["load_capacity"] = self.load.to_dict()
        d.update(self.extra)
        return d


def _maps(act: Actuator, i_max: float) -> dict[str, Any]:
    g = act.air_gap
    disp = np.array([-0.5, -0.25, 0.0, 0.25, 0.5]) * g
    bias = getattr(act, "bias_current", None)
    top = bias if bias is not None else i_max
    currents = (
        np.linspace(-1.5 * top, 1.5 * top, 61) if bias is None else np.linspace(-top, top, 61)
    )
    F, B = force_map(act, disp, currents, axis=1)
    return {
        "axis": "z",
        "displacements_m": disp.tolist(),
        "currents_A": currents.tolist(),
        "force_N": F.tolist(),
        "max_flux_density_T": B.tolist(),
        "saturation_T": act.saturation_flux_density(),
    }


def _pole_densities(act: Actuator, load: LoadCapacity) -> dict[str, Any]:
    s0 = act.state(0.0, 0.0, 0.0, 0.0)
    s1 = act.state(0.0, 0.0, 0.0, load.current)
    return {
        "labels": list(act.pole_labels),
        "bias_T": np.abs(s0.gap_flux_density).tolist(),
        "at_load_capacity_T": np.abs(s1.gap_flux_density).tolist(),
        "control_current_A": load.current,
    }


@lru_cache(maxsize=32)
def _actuator_data(act: Actuator) -> tuple[LoadCapacity, dict[str, Any]]:
    """Load capacity and maps of an actuator (cached: identical bearings share them)."""
    load = load_capacity(act, axis=1, n_scan=61)
    extra: dict[str, Any] = {
        "constraints": [c.to_dict() for c in act.constraints()],
        "feasible": all(c.satisfied for c in act.constraints()),
        "saturation_flux_density_T": act.saturation_flux_density(),
        "force_map": _maps(act, max(2 * load.current, 1.0)),
        "pole_flux_density": _pole_densities(act, load),
    }
    extra.update(act.report_extra())
    if act.geometry is not None:
        extra["geometry"] = act.report_geometry()
    return load, extra


def _one(b: BearingModel) -> ActuatorResult:
    base = dict(name=b.name, node=b.node + 1, type=b.type, stiffness=b.k, damping=b.c)
    act = b.actuator
    if act is None:
        return ActuatorResult(**base)
    load, shared = _actuator_data(act)
    extra = dict(shared)
    extra["ideal_pd"] = {
        "proportional_A_per_m": b.proportional_A_per_m,
        "derivative_A_s_per_m": b.derivative_A_s_per_m,
    }
    return ActuatorResult(
        **base,
        position_stiffness=act.position_stiffness,
        current_stiffness=act.current_stiffness,
        bias_flux_density=act.bias_flux_density,
        load=load,
        mass=act.mass,
        coil_resistance=act.coil_resistance,
        coil_inductance=act.coil_inductance,
        extra=extra,
    )


def actuator_report(system: System) -> list[ActuatorResult]:
    """The actuator report of every bearing of a system."""
    return [_one(b) for b in system.bearings]
