"""The analysis settings and the system config, with its cross-checks."""

from __future__ import annotations

import math
from typing import Annotated, Literal

from pydantic import (
    Field,
    StrictBool,
    model_validator,
)

from ..conventions import Conventions
from .bearings import Bearing, MagneticMaterial, Sensor
from .control import ControlLoop
from .conventions import ConventionsConfig
from .loads import Catcher, OperatingConfig, Runout, StaticLoad, Unbalance
from .losses import LossesConfig, ThermalConfig
from .rotor import Disk, Material, PointMass, RotorConfig
from .support import SupportConfig
from .transient import TransientConfig
from .units import _NUMBER, Name, PositiveFloat, _Strict


class ReductionConfig(_Strict):
    """Reduced closed-loop models with error control (``analysis.reduction``).

    The fast transient path and the stability stage integrate and solve a reduced model:
    the rotor's lateral modes plus static corrections at the force DOFs (modal truncation).
    Its order is the smallest whose errors against the full model all meet ``tolerance``:
    the closed-loop eigenvalues with |λ| ≤ 2π ``band_hz`` (relative), the unbalance
    harmonic response at the bearing, sensor, unbalance and response nodes over
    ``n_speeds`` speeds of the speed range plus the operating speed (``n_speeds = 1``:
    the operating speed alone; relative to the largest amplitude at each speed), and the
    sensitivity functions on ``n_frequencies`` log-spaced frequencies up to ``band_hz``
    (relative to their peak).  ``auto = false`` keeps every lateral mode
    up to ``transient.max_mode_frequency_hz`` without a check (the behaviour before the
    error control).  ``balanced = true`` also reports a balanced truncation of the whole
    closed loop at the operating speed, with its Hankel-singular-value bound.
    """

    auto: StrictBool = True
    # 1e-3: a tenth of a percent on the response amplitude and the sensitivity peak,
    # below the model's own uncertainty (material data, the FE mesh at 1e-3 to 1e-2) and
    # two orders above the round-off of the solves (the full model's quantities hold 7 to
    # 10 digits, hence the floor of 1e-5); on eigenvalues it bounds the damping
    # ratio's error to about 1e-3 (AF 8 moves by 1.6 %)
    tolerance: Annotated[float, _NUMBER, Field(ge=1e-5, lt=1, allow_inf_nan=False)] = 1.0e-3
    band_hz: PositiveFloat | None = None  # default: analysis.sensitivity_max_frequency_hz
    n_speeds: Annotated[int, _NUMBER, Field(ge=1, le=200)] = 5
    # 40 log-spaced points, 12 per decade from 1 Hz to 2 kHz: the sensitivity functions of
    # these loops change on the scale of an octave away from the lightly damped modes,
    # whose positions the eigenvalue check covers
    n_frequencies: Annotated[int, _NUMBER, Field(ge=10, le=2000)] = 40
    balanced: StrictBool = False


class AnalysisConfig(_Strict):
    """What `analyze` computes and reports."""

    n_modes: Annotated[int, _NUMBER, Field(ge=1, le=200)] = 8
    max_frequency_hz: PositiveFloat | None = None
    eigensolver: Literal["auto", "dense", "sparse"] = "auto"
    campbell: StrictBool = True
    n_mode_shape_plots: Annotated[int, _NUMBER, Field(ge=0, le=12)] = 4
    n_response_speeds: Annotated[int, _NUMBER, Field(ge=10, le=5000)] = 300
    # None: the bearing, sensor and unbalance nodes; an empty list ran into an IndexError
    response_nodes: (
        Annotated[list[Annotated[int, _NUMBER, Field(ge=1)]], Field(min_length=1)] | None
    ) = None
    sensitivity_min_frequency_hz: PositiveFloat = 1.0
    sensitivity_max_frequency_hz: PositiveFloat = 2000.0
    n_sensitivity_frequencies: Annotated[int, _NUMBER, Field(ge=20, le=5000)] = 400
    reduction: ReductionConfig = ReductionConfig()


class SystemConfig(_Strict):
    """One design: rotor, attached masses, bearings, sensors, support, operating point."""

    name: Name = Field(min_length=1)
    description: str = ""
    conventions: ConventionsConfig = ConventionsConfig()
    materials: dict[str, Material] = Field(min_length=1)
    magnetic_materials: dict[str, MagneticMaterial] = Field(default_factory=dict)
    rotor: RotorConfig
    disks: list[Disk] = Field(default_factory=list)
    point_masses: list[PointMass] = Field(default_factory=list)
    bearings: list[Bearing] = Field(default_factory=list)
    sensors: list[Sensor] = Field(default_factory=list)
    unbalances: list[Unbalance] = Field(default_factory=list)
    runouts: list[Runout] = Field(default_factory=list)
    catchers: list[Catcher] = Field(default_factory=list)
    static_loads: list[StaticLoad] = Field(default_factory=list)
    support: SupportConfig = SupportConfig()
    support_cases: dict[str, SupportConfig] = Field(
        default_factory=dict,
        description="alternative supports analysed side by side (stability, unbalance response)",
    )
    operating: OperatingConfig = OperatingConfig()
    analysis: AnalysisConfig = AnalysisConfig()
    transient: TransientConfig | None = None
    losses: LossesConfig | None = None
    thermal: ThermalConfig | None = None

    @property
    def readings(self) -> Conventions:
        """The reference's conventions in force (preset plus overrides)."""
        return self.conventions.resolve()

    @property
    def n_nodes(self) -> int:
        """Number of FE nodes of the shaft mesh."""
        return len(self.rotor.mesh_nodes())

    @model_validator(mode="after")
    def _cross_checks(self) -> SystemConfig:
        problems = [p for check in CROSS_CHECKS for p in check(self)]
        if problems:
            raise ValueError("; ".join(problems))
        return self


# ---------------------------------------------------------------- cross-checks
# Each takes a config whose tables are valid on their own and returns its problems, one
# line each, naming the field, the value and what is allowed.


def _gaps(cfg: SystemConfig) -> list[float]:
    return [b.air_gap_m for b in cfg.bearings if hasattr(b, "air_gap_m")]


def references(cfg: SystemConfig) -> list[str]:
    """Names that must refer to something defined: materials, magnetic materials, the
    bearing of a sensor, the AMB axis of a runout, the channels of a support entry."""
    problems: list[str] = []
    names = set(cfg.materials)
    for i, s in enumerate(cfg.rotor.sections):
        if s.material not in names:
            problems.append(
                f"rotor.sections.{i}.material: unknown material {s.material!r} "
                f"(defined: {sorted(names)})"
            )
    for i, d in enumerate(cfg.disks):
        if d.material is not None and d.material not in names:
            problems.append(
                f"disks.{i}.material: unknown material {d.material!r} (defined: {sorted(names)})"
            )
    mnames = set(cfg.magnetic_materials)
    for i, b in enumerate(cfg.bearings):
        for key in ("stator_material", "rotor_material"):
            m = getattr(b, key, None)
            if m is not None and m not in mnames:
                problems.append(
                    f"bearings.{i}.{key}: unknown magnetic material {m!r} "
                    f"(defined in magnetic_materials: {sorted(mnames)})"
                )
    bnames = [b.name for b in cfg.bearings]
    for i, s in enumerate(cfg.sensors):
        if s.bearing not in bnames:
            problems.append(
                f"sensors.{i}.bearing: unknown bearing {s.bearing!r} (defined: {bnames})"
            )
    labels = {
        f"{b.name}.{ax}"
        for b in cfg.bearings
        if isinstance(getattr(b, "control", None), ControlLoop)
        for ax in "yz"
    }
    amb_labels = {f"{b.name}.{ax}" for b in cfg.bearings if b.type != "linear" for ax in "yz"}
    for i, r in enumerate(cfg.runouts):
        if r.channel not in amb_labels:
            problems.append(
                f"runouts.{i}.channel: {r.channel!r} is no AMB axis (defined: {sorted(amb_labels)})"
            )
    supports = [("support", cfg.support)]
    supports += [(f"support_cases.{k}", v) for k, v in cfg.support_cases.items()]
    for where, sup in supports:
        for i, e in enumerate(sup.entries):
            for key in ("row", "col"):
                if getattr(e, key) not in labels:
                    problems.append(
                        f"{where}.entries.{i}.{key}: {getattr(e, key)!r} is no controlled "
                        f"channel (defined: {sorted(labels)})"
                    )
    if cfg.support.type == "flexible" and not labels:
        problems.append("support: a flexible support needs AMBs with a loop control")
    return problems


def node_ranges(cfg: SystemConfig) -> list[str]:
    """Every node number within the mesh (1 … n_nodes)."""
    problems: list[str] = []
    n = cfg.n_nodes
    for group, items in (
        ("disks", cfg.disks),
        ("point_masses", cfg.point_masses),
        ("bearings", cfg.bearings),
        ("sensors", cfg.sensors),
        ("unbalances", cfg.unbalances),
        ("catchers", cfg.catchers),
        ("static_loads", cfg.static_loads),
    ):
        for i, item in enumerate(items):
            if item.node > n:
                problems.append(f"{group}.{i}.node: {item.node} is out of range 1..{n}")
    for k in cfg.analysis.response_nodes or []:
        if k > n:
            problems.append(f"analysis.response_nodes: {k} is out of range 1..{n}")
    ru = cfg.transient.run_up if cfg.transient is not None else None
    if ru is not None and ru.node is not None and ru.node > n:
        problems.append(f"transient.run_up.node: {ru.node} is out of range 1..{n}")
    return problems


def unique_names(cfg: SystemConfig) -> list[str]:
    """Unique bearing, sensor and catcher names; one radial bearing per node."""
    problems: list[str] = []
    for group, items in (
        ("bearings", cfg.bearings),
        ("sensors", cfg.sensors),
        ("catchers", cfg.catchers),
    ):
        nm = [x.name for x in items if x.name]
        dup = sorted({x for x in nm if nm.count(x) > 1})
        if dup:
            problems.append(f"{group}: duplicate names {dup} (each name must be unique)")
    seen: dict[int, str] = {}
    for i, b in enumerate(cfg.bearings):
        if b.node in seen:
            problems.append(
                f"bearings.{i}.node: node {b.node} already carries bearing "
                f"{seen[b.node]!r} (one radial bearing per node)"
            )
        seen.setdefault(b.node, b.name)
    return problems


def clearances(cfg: SystemConfig) -> list[str]:
    """A catcher's clearance below the smallest air gap; a levitation start within the
    clearance."""
    problems: list[str] = []
    gaps = _gaps(cfg)
    if gaps:
        for i, c in enumerate(cfg.catchers):
            if not c.clearance_m < min(gaps):
                problems.append(
                    f"catchers.{i}.clearance_m: {c.clearance_m:g} m must be below the "
                    f"smallest AMB air gap {min(gaps):g} m (the catcher keeps the rotor "
                    "off the stator)"
                )
    dr = cfg.transient.drop if cfg.transient is not None else None
    if dr is not None and dr.enabled:
        if not cfg.catchers:
            problems.append("transient.drop: a drop needs at least one catcher ([[catchers]])")
        for i, c in enumerate(cfg.catchers):
            if c.ball_bearing is None:
                problems.append(
                    f"catchers.{i}.ball_bearing: required by transient.drop (the drop "
                    "models the catcher as a ball bearing; docs/drop.md)"
                )
        if dr.failed_amplifiers is not None:
            from ..config.control import ControlLoop

            looped = [b.name for b in cfg.bearings
                      if isinstance(getattr(b, "control", None), ControlLoop)]  # fmt: skip
            chans = {f"{name}.{a}" for name in looped for a in "yz"}
            for j, lab in enumerate(dr.failed_amplifiers):
                if lab not in chans:
                    problems.append(
                        f"transient.drop.failed_amplifiers.{j}: {lab!r} is no loop-controlled "
                        f"channel (allowed: {', '.join(sorted(chans)) or 'none'})"
                    )
        for i, c in enumerate(cfg.catchers):
            bb = c.ball_bearing
            if bb is not None:
                bore = 2 * (c.journal_radius_m + c.clearance_m)
                if abs(bb.bore_m - bore) > 1e-3 * bore:
                    problems.append(
                        f"catchers.{i}.ball_bearing.bore_m: {bb.bore_m:g} m must be the "
                        f"journal's diameter plus twice the clearance, {bore:g} m "
                        "(2 × (journal_radius_m + clearance_m), within 0.1 %)"
                    )
        speed = dr.speed_rpm if dr.speed_rpm is not None else cfg.operating.speed_rpm
        if dr.stop_speed_rpm > 0 and not dr.stop_speed_rpm < speed:
            problems.append(
                f"transient.drop.stop_speed_rpm: {dr.stop_speed_rpm:g} rpm must be below the "
                f"drop speed {speed:g} rpm (allowed: 0 … {speed:g} rpm; 0 runs the full "
                "duration_s)"
            )
        if dr.duration_s < 10 * dr.record_interval_s:
            problems.append(
                f"transient.drop.duration_s: {dr.duration_s:g} s must cover at least 10 "
                f"record intervals ({10 * dr.record_interval_s:g} s; allowed: ≥ 10 × "
                "record_interval_s)"
            )
        room = min((c.clearance_m for c in cfg.catchers), default=None)
        if room is not None and math.hypot(*dr.initial_position_m) > room * (1 + 1e-9):
            problems.append(
                f"transient.drop.initial_position_m: the start lies beyond the clearance "
                f"{room:g} m (allowed: 0 … {room:g} m off centre)"
            )
    lv = cfg.transient.levitation if cfg.transient is not None else None
    if lv is not None and lv.initial_position_m is not None:
        room = min(c.clearance_m for c in cfg.catchers) if cfg.catchers else None
        room = room if room is not None else (min(gaps) if gaps else None)
        r0 = math.hypot(*lv.initial_position_m)
        if room is not None and r0 > room * (1 + 1e-9):
            problems.append(
                f"transient.levitation.initial_position_m: the start {r0:g} m off centre "
                f"lies beyond the clearance {room:g} m (allowed: 0 … {room:g} m)"
            )
    return problems


def rotor_mass(cfg: SystemConfig) -> list[str]:
    """The rotor has mass somewhere (an all-massless rotor divided by zero)."""
    dens = {k: m.density_kg_per_m3 for k, m in cfg.materials.items()}
    massive = (
        any(dens.get(sec.material, 1.0) > 0 for sec in cfg.rotor.sections)
        or any(
            (d.mass_kg or 0.0) > 0 or (d.material is not None and dens.get(d.material, 1.0) > 0)
            for d in cfg.disks
        )
        or any(p.mass_kg > 0 for p in cfg.point_masses)
    )
    if massive:
        return []
    return [
        "materials: every section, disk and point mass is massless; the rotor needs "
        "mass (a density > 0, or a disk or point mass with mass_kg > 0)"
    ]


def ordered_ranges(cfg: SystemConfig) -> list[str]:
    """The sensitivity frequency range and the run-up's speeds in order."""
    problems: list[str] = []
    a = cfg.analysis
    if not a.sensitivity_min_frequency_hz < a.sensitivity_max_frequency_hz:
        problems.append(
            "analysis.sensitivity_min_frequency_hz: must be below "
            f"sensitivity_max_frequency_hz ({a.sensitivity_min_frequency_hz:g} >= "
            f"{a.sensitivity_max_frequency_hz:g} Hz)"
        )
    ru = cfg.transient.run_up if cfg.transient is not None else None
    if ru is not None and not ru.start_rpm < ru.end_rpm:
        problems.append("transient.run_up: need start_rpm < end_rpm")
    return problems


def transient_speeds(cfg: SystemConfig) -> list[str]:
    """An unbalance transient turns: its own speed, or the operating speed, above 0."""
    tr = cfg.transient
    ut = tr.unbalance if tr is not None else None
    runs = tr is not None and bool(cfg.unbalances) and (ut is None or ut.enabled)
    if runs and (ut is None or ut.speed_rpm is None) and cfg.operating.speed_rpm <= 0:
        return [
            "transient.unbalance.speed_rpm: the unbalance transient runs at the operating "
            "speed, which is 0 rpm: give transient.unbalance.speed_rpm > 0, or a speed"
        ]
    return []


#: the system-level checks, in the order their problems are listed
CROSS_CHECKS = (
    references,
    node_ranges,
    unique_names,
    clearances,
    rotor_mass,
    ordered_ranges,
    transient_speeds,
)
