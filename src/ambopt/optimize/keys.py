"""The results keys the evaluation stages produce, declared, so that a problem file's
objective and constraint keys are checked when it is loaded, before the first
evaluation (a key that no stage produces used to make every design fail, or, in a
constraint, every design infeasible, only once the run was going).

Each section maps its keys (dotted, relative to the section) to their kind: ``num`` (a
number, or null when the quantity does not exist for a design), ``bool`` or ``str``.  In
a key, ``{bearing}`` stands for one item of the ``bearings`` list (``*``, an index or a
bearing name of the base config) and ``{constraint}`` for one actuator constraint (``*``,
an index or one of ``ACTUATOR_CONSTRAINTS`` of the base's actuator types).  A test runs
the shipped problems' designs through every stage and checks that what they produce is
declared here, and that everything declared here is produced by some stage.
"""

from __future__ import annotations

import difflib
from typing import Any

from ..analysis.power import COMPONENTS as LOSS_COMPONENTS

__all__ = [
    "ACTUATOR_CONSTRAINTS",
    "CONDITIONAL",
    "RESULT_KEYS",
    "check_key",
    "declared_keys",
]

_PEAKS = {
    "max_current_A": "num",
    "max_coil_current_A": "num",
    "max_voltage_V": "num",
    "max_flux_density_T": "num",
    "max_force_N": "num",
    "max_catcher_force_N": "num",
    "current_saturated": "bool",
    "voltage_saturated": "bool",
    "flux_saturated": "bool",
}
_RUN = {"status": "str", "method": "str", "model": "str", "duration_s": "num"}
_MODAL = {"max_real_part_per_s": "num", "stable": "bool", "max_amplification_factor": "num"}

RESULT_KEYS: dict[str, dict[str, str]] = {
    # the geometry stage
    "bearings": {
        "{bearing}.name": "str",
        "{bearing}.type": "str",
        "{bearing}.mass_kg": "num",
        "{bearing}.coil_resistance_ohm": "num",
        **{
            f"{{bearing}}.constraints.{{constraint}}.{k}": kind
            for k, kind in (
                ("name", "str"),
                ("value", "num"),
                ("limit", "num"),
                ("kind", "str"),
                ("unit", "str"),
                ("violation", "num"),
                ("satisfied", "bool"),
                ("reference", "str"),
            )
        },
    },
    # the stability stage
    "rotor": {
        k: "num"
        for k in (
            "mass_kg",
            "length_m",
            "n_nodes",
            "n_dof",
            "n_elements",
            "centre_of_mass_m",
            "polar_inertia_kg_m2",
            "transverse_inertia_kg_m2",
            "shaft_mass_kg",
            "attached_mass_kg",
        )
    },
    "modal": {**_MODAL, **{f"levitation.{k}": v for k, v in _MODAL.items()}},
    "levitation": {
        "success": "bool",
        **_RUN,
        "initial_position_m": "num",
        "settled": "bool",
        "required_lift_m": "num",
        "lift_margin_m": "num",
        "settling_time_s": "num",
        **_PEAKS,
    },
    # the unbalance-transient stage (the operating point)
    "unbalance_transient": {
        **_RUN,
        "speed_rpm": "num",
        "steady_amplitude_m": "num",
        "steady_state_reached": "bool",
        "final_window_amplitude_m": "num",
        "max_displacement_m": "num",
        "min_clearance_m": "num",
        "clearance_ratio": "num",
        "zone": "str",
        "max_excursion_ratio": "num",
        **{f"steady_coil_currents_A.{{bearing}}.{c}": "num" for c in ("+y", "+z", "-y", "-z")},
        **_PEAKS,
        "static_equilibrium_converged": "bool",
    },
    "power_loss_W": {
        **{k: "num" for k in (*LOSS_COMPONENTS, "total")},
        "ohmic_current": "str",
    },
    "thermal": {
        "bearing": "str",
        "hot_spot_C": "num",
        "hot_spot_F": "num",
        "hot_spot_region": "str",
        "limit_C": "num",
        "within_limit": "bool",
    },
    "sensitivity": {"peak": "num", "peak_db": "num", "zone": "str"},
}

#: declared keys that only some designs or problems produce: the two-stage problems'
#: levitation-controller modes, and a heteropolar bearing's coil currents
CONDITIONAL = frozenset(
    {f"modal.levitation.{k}" for k in _MODAL}
    | {
        f"unbalance_transient.steady_coil_currents_A.{{bearing}}.{c}"
        for c in ("+y", "+z", "-y", "-z")
    }
)

#: the feasibility conditions each actuator type reports (``bearings.*.constraints``)
ACTUATOR_CONSTRAINTS: dict[str, tuple[str, ...]] = {
    "heteropolar": ("coil_length", "coil_width", "coil_space_outside_poles", "stator_thickness",
                    "rotor_stack"),
    "homopolar": ("coil_length", "coil_width", "coil_space_outside_poles", "magnet_arc",
                  "outer_diameter", "actuator_length"),
}  # fmt: skip


def declared_keys() -> dict[str, str]:
    """Every declared key (section included) and its kind."""
    return {f"{s}.{k}": kind for s, keys in RESULT_KEYS.items() for k, kind in keys.items()}


def _matches(parts: list[str], template: list[str], names: dict[str, set[str]]) -> bool:
    if len(parts) != len(template):
        return False
    for p, t in zip(parts, template, strict=True):
        if t in ("{bearing}", "{constraint}"):
            allowed = names["bearing" if t == "{bearing}" else "constraint"]
            if p != "*" and not p.isdigit() and p not in allowed:
                return False
        elif p != t:
            return False
    return True


def check_key(key: str, bearings: list[dict[str, Any]]) -> tuple[str | None, str]:
    """The kind of a results key (``num``, ``bool``, ``str``), or None with the reason and
    the nearest declared keys.  ``bearings``: the base config's bearing tables."""
    names = {
        "bearing": {str(b.get("name")) for b in bearings},
        "constraint": {c for b in bearings for c in ACTUATOR_CONSTRAINTS.get(b.get("type"), ())},
    }
    parts = key.split(".")
    templates = [(t.split("."), kind) for t, kind in declared_keys().items()]
    for template, kind in templates:
        if _matches(parts, template, names):
            return kind, ""
    # right shape, unknown name: say which names there are
    for what in ("bearing", "constraint"):
        loose = {**names, what: _Any()}
        if any(_matches(parts, t, loose) for t, _ in templates):
            known = ", ".join(sorted(names[what])) or "none"
            return None, f"no stage produces {key!r}: the base config's {what}s are {known}"
    readable = [
        t.replace("{bearing}", "*").replace("{constraint}", "NAME") for t in declared_keys()
    ]
    near = difflib.get_close_matches(key, readable, n=3, cutoff=0.5)
    return None, f"no stage produces {key!r}" + (f"; nearest: {', '.join(near)}" if near else "")


class _Any:
    """A set that holds every name."""

    def __contains__(self, item: object) -> bool:
        return True
