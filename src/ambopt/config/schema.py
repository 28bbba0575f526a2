"""Pydantic schema of an ambopt system config (one design = one config).

Every quantity is SI and every key names its unit (``length_m``, ``mass_kg``,
``youngs_modulus_Pa``).  Node numbers in configs and results are 1-based, as in
the reference dissertation; the numerical core works 0-based.

Unknown keys are rejected (``extra="forbid"``) and every bound is stated in the
field so that a validation error names both the field path and the allowed range.
"""

from __future__ import annotations

import math
from itertools import pairwise
from typing import Annotated, Literal

import numpy as np
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    StrictBool,
    Tag,
    field_validator,
    model_validator,
)

from ..conventions import Conventions
from .conventions import ConventionsConfig

__all__ = [
    "AnalysisConfig",
    "Bearing",
    "Catcher",
    "DampingConfig",
    "Disk",
    "HeteropolarBearing",
    "HomopolarBearing",
    "IdealPD",
    "LeadLagFilter",
    "LevitationConfig",
    "LinearBearing",
    "LowPassFilter",
    "MagneticMaterial",
    "Material",
    "NotchFilter",
    "OperatingConfig",
    "PointMass",
    "RationalFilter",
    "RotorConfig",
    "RunUpConfig",
    "Runout",
    "Sensor",
    "ShaftSection",
    "StaticLoad",
    "SupportConfig",
    "SystemConfig",
    "TransientConfig",
    "Unbalance",
    "UnbalanceTransientConfig",
]


def _number(v: object) -> object:
    """Refuse booleans and strings where a number belongs (TOML's ``true`` or ``"5"`` would
    otherwise be coerced to 1 or 5); numbers, NumPy's included, pass on to the field."""
    if isinstance(v, bool | str) or type(v).__name__ == "bool_":
        raise ValueError(f"must be a number, not a {type(v).__name__}")
    return v


_NUMBER = BeforeValidator(_number)
PositiveFloat = Annotated[float, _NUMBER, Field(gt=0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, _NUMBER, Field(ge=0, allow_inf_nan=False)]
FiniteFloat = Annotated[float, _NUMBER, Field(allow_inf_nan=False)]
# speeds, rpm: at most 1e6 rpm (above the fastest AMB machines, micro turbines and
# spindles at a few 1e5 rpm); a larger number is an input slip (1e300 diverged silently)
MAX_RPM = 1.0e6
SpeedRpm = Annotated[float, _NUMBER, Field(ge=0, le=MAX_RPM, allow_inf_nan=False)]
PositiveSpeedRpm = Annotated[float, _NUMBER, Field(gt=0, le=MAX_RPM, allow_inf_nan=False)]


# The largest magnitude each quantity may take, by the unit its field name ends with
# (longest suffix first), as (suffix, ceiling, what it is and why).  Generous: one to
# three orders of magnitude above the largest value of the quantity in any machine or
# material; what they catch is a slip (a value in mm where m belong, an exponent typed
# twice, 1e300), which overflowed the circuit and the integrators or ran and reported
# nonsense.  Fields without a unit suffix are counts, ratios and gains (at most 1e12);
# transfer-function coefficients (``num``, ``den``) only need polynomial values that stay
# finite up to 1e9 rad/s (1e100).
UNIT_CEILINGS: tuple[tuple[str, float, str], ...] = (
    ("_W_per_kg", 1e6, "W/kg (core-loss coefficients; electrical steels below 1e2)"),
    ("_W_per_m2K", 1e7, "W/(m² K) (boiling water near 1e5)"),
    ("_W_per_mK", 1e4, "W/(m K) (diamond 2.2e3)"),
    ("_m2_per_s", 1.0, "m²/s (kinematic viscosity; glycerol 1e-3)"),
    ("_m_per_s2", 1e4, "m/s² (accelerations; 1000 g)"),
    ("_m_per_s", 1e4, "m/s (speeds; surface speeds below 1e3)"),
    ("_kg_per_m3", 1e5, "kg/m³ (the densest element, osmium, 2.26e4)"),
    ("_kg_m2", 1e8, "kg m² (inertias)"),
    ("_kg_m", 1e6, "kg m (unbalance: 1000 t at 1 m)"),
    ("_kg", 1e7, "kg (masses)"),
    ("_Pa", 1e13, "Pa (moduli; diamond 1.2e12)"),
    ("_A_s_per_m", 1e8, "A s/m (derivative gains)"),
    ("_A_per_m", 1e8, "A/m (coercivities, NdFeB 1e6; proportional gains)"),
    ("_A_per_V", 1e6, "A/V (amplifier gains)"),
    ("_V_per_m", 1e9, "V/m (sensor gains; 8 V/mm is 8e3)"),
    ("_H_per_m", 10.0, "H/m (permeabilities; μ0 × 1e6 is 1.26)"),
    ("_N_s_per_m", 1e12, "N s/m (damping)"),
    ("_N_per_m", 1e15, "N/m (stiffnesses; a rigid support near 1e12)"),
    ("_N", 1e9, "N (forces)"),
    ("_rad_per_s", 1e10, "rad/s (frequencies)"),
    ("_hz", 1e9, "Hz (frequencies)"),
    ("_deg", 360.0, "degrees (angles within one turn either way)"),
    ("_ohm_m", 1.0, "Ω m (resistivities; copper 1.7e-8, silicon steel 5e-7)"),
    ("_ohm", 1e9, "Ω (resistances)"),
    ("_C", 1e4, "°C (temperatures)"),
    ("_T", 100.0, "T (flux densities; iron saturates near 2)"),
    ("_H", 1e4, "H (inductances)"),
    ("_V", 1e6, "V (voltages)"),
    ("_A", 1e5, "A (currents)"),
    ("_m2", 1e4, "m² (areas)"),
    ("_m", 100.0, "m (lengths: two orders above the longest AMB rotor)"),
    ("_s", 1e6, "s (times)"),
)
_COEFFICIENT_CEILING = 1e100
_DIMENSIONLESS_CEILING = 1e12
_ABSOLUTE_ZERO_C = -273.15


def _ceiling(name: str) -> tuple[float, str]:
    """The ceiling of a field by its name's unit suffix (see ``UNIT_CEILINGS``)."""
    if name in ("num", "den"):
        return _COEFFICIENT_CEILING, "(transfer-function coefficients)"
    for suffix, top, what in UNIT_CEILINGS:
        if name.endswith(suffix):
            return top, what
    return _DIMENSIONLESS_CEILING, "(counts, ratios and gains)"


def _numbers(v: object):
    if isinstance(v, bool):
        return
    if isinstance(v, int | float):
        yield v
    elif isinstance(v, list | tuple):
        for x in v:
            yield from _numbers(x)


class _Strict(BaseModel):
    """Base: unknown keys forbidden, values immutable, NaN/inf refused, and every number
    within the ceiling of its unit (``UNIT_CEILINGS``); temperatures above absolute zero."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="after")
    @classmethod
    def _within_ceiling(cls, v: object, info) -> object:
        why = beyond_ceiling(info.field_name or "", v)
        if why:
            raise ValueError(why)
        return v


def beyond_ceiling(name: str, value: object) -> str:
    """Why ``value`` (a number or a nested list of them) is out of the range that the unit
    of the field ``name`` allows (``UNIT_CEILINGS``; °C above absolute zero), or ''."""
    top, what = _ceiling(name)
    for x in _numbers(value):
        if abs(x) > top:
            return f"{x:g} is beyond the ceiling: |value| <= {top:g} {what}"
        if name.endswith("_C") and x < _ABSOLUTE_ZERO_C:
            return f"{x:g} °C is below absolute zero (-273.15 °C)"
    return ""


class Material(_Strict):
    """Isotropic linear-elastic material.

    Give ``shear_modulus_Pa`` or ``poisson_ratio`` (or both); the missing one is
    derived from E = 2 G (1 + ν).  ν is also used by the Cowper shear coefficient.
    """

    density_kg_per_m3: NonNegFloat = Field(description="kg/m³ (0 for a massless shaft)")
    youngs_modulus_Pa: PositiveFloat
    shear_modulus_Pa: PositiveFloat | None = None
    poisson_ratio: Annotated[float, _NUMBER, Field(gt=-1.0, lt=0.5)] | None = None

    @model_validator(mode="after")
    def _elastic_pair(self) -> Material:
        if self.shear_modulus_Pa is None and self.poisson_ratio is None:
            raise ValueError("give shear_modulus_Pa (> 0) or poisson_ratio (-1 < ν < 0.5)")
        if self.shear_modulus_Pa is not None:
            nu = self.youngs_modulus_Pa / (2.0 * self.shear_modulus_Pa) - 1.0
            if not -1.0 < nu < 0.5:
                raise ValueError(
                    f"E/(2G) - 1 = {nu:.4g} is no Poisson ratio: need "
                    "shear_modulus_Pa > youngs_modulus_Pa / 3 (i.e. -1 < ν < 0.5)"
                )
        return self

    @property
    def G(self) -> float:
        """Shear modulus, Pa."""
        if self.shear_modulus_Pa is not None:
            return self.shear_modulus_Pa
        assert self.poisson_ratio is not None
        return self.youngs_modulus_Pa / (2.0 * (1.0 + self.poisson_ratio))

    @property
    def nu(self) -> float:
        """Poisson ratio (given, or derived from E and G)."""
        if self.poisson_ratio is not None:
            return self.poisson_ratio
        return self.youngs_modulus_Pa / (2.0 * self.G) - 1.0


class ShaftSection(_Strict):
    """A cylindrical (optionally hollow) length of shaft of one material.

    ``mass_outer_diameter_m`` lets a section carry non-structural material
    (lamination stacks, sleeves, magnets): it adds mass and inertia of the same
    density out to that diameter without adding stiffness.
    """

    name: str = ""
    length_m: PositiveFloat
    outer_diameter_m: PositiveFloat
    inner_diameter_m: NonNegFloat = 0.0
    material: str
    n_elements: Annotated[int, _NUMBER, Field(ge=1, le=2000)] | None = None
    mass_outer_diameter_m: PositiveFloat | None = None

    @model_validator(mode="after")
    def _diameters(self) -> ShaftSection:
        if self.inner_diameter_m >= self.outer_diameter_m:
            raise ValueError(
                f"inner_diameter_m ({self.inner_diameter_m}) must be < outer_diameter_m "
                f"({self.outer_diameter_m})"
            )
        if self.mass_outer_diameter_m is not None and (
            self.mass_outer_diameter_m <= self.inner_diameter_m
        ):
            raise ValueError("mass_outer_diameter_m must be > inner_diameter_m")
        return self


class DampingConfig(_Strict):
    """Structural damping of the shaft.

    ``rayleigh``: C = α M + β K_shaft from two (ζ, ω) pairs (reference § 4.4).
    ``modal``: ratios applied to the elastic modes of the free-free, non-spinning
    shaft (degenerate pairs share one ratio; the last ratio is repeated).
    """

    model: Literal["none", "rayleigh", "modal"] = "none"
    pairs: list[tuple[Annotated[float, _NUMBER, Field(ge=0, lt=1)], PositiveFloat]] = Field(
        default_factory=list,
        description="rayleigh: [[zeta, omega_rad_per_s], [zeta, omega_rad_per_s]]",
    )
    ratios: list[Annotated[float, _NUMBER, Field(ge=0, lt=1)]] = Field(default_factory=list)

    @model_validator(mode="after")
    def _consistent(self) -> DampingConfig:
        if self.model == "rayleigh":
            if len(self.pairs) != 2:
                raise ValueError("rayleigh damping needs exactly two pairs [zeta, omega_rad_per_s]")
            if math.isclose(self.pairs[0][1], self.pairs[1][1], rel_tol=1e-9):
                raise ValueError("rayleigh damping needs two different frequencies")
        elif self.pairs:
            raise ValueError("pairs is only used with model = 'rayleigh'")
        if self.model == "modal" and not self.ratios:
            raise ValueError("modal damping needs ratios = [zeta_1, zeta_2, ...]")
        if self.model != "modal" and self.ratios:
            raise ValueError("ratios is only used with model = 'modal'")
        return self


class RotorConfig(_Strict):
    """The shaft: sections and mesh, element options, structural damping."""

    sections: list[ShaftSection] = Field(min_length=1)
    node_positions_m: list[FiniteFloat] | None = Field(
        default=None,
        description="explicit mesh: increasing positions from 0 to the total length that "
        "include every section boundary (then sections give no n_elements)",
    )
    mass_matrix: Literal["consistent", "lumped"] = "consistent"
    shear_coefficient: Literal["cowper"] | PositiveFloat = "cowper"
    shear_deformation: StrictBool = True
    rotary_inertia: StrictBool = True
    gyroscopic: StrictBool = True
    damping: DampingConfig = DampingConfig()

    @property
    def length_m(self) -> float:
        """Total shaft length, m."""
        return float(sum(s.length_m for s in self.sections))

    @model_validator(mode="after")
    def _mesh(self) -> RotorConfig:
        if self.node_positions_m is None:
            return self
        given = [i for i, s in enumerate(self.sections) if s.n_elements is not None]
        if given:
            raise ValueError(
                f"sections {given} give n_elements although node_positions_m is set; use one"
            )
        nodes = self.node_positions_m
        if len(nodes) < 2:
            raise ValueError("node_positions_m needs at least 2 positions")
        if any(b <= a for a, b in pairwise(nodes)):
            raise ValueError("node_positions_m must increase strictly")
        total = self.length_m
        tol = 1e-9 * max(total, 1.0)
        if abs(nodes[0]) > tol or abs(nodes[-1] - total) > tol:
            raise ValueError(
                f"node_positions_m must run from 0 to the total section length {total:.9g} m"
            )
        x = 0.0
        for i, s in enumerate(self.sections[:-1]):
            x += s.length_m
            if min(abs(n - x) for n in nodes) > tol:
                raise ValueError(f"node_positions_m lacks the end of section {i} at {x:.9g} m")
        return self

    def mesh_nodes(self) -> list[float]:
        """Node positions along the axis, m (from the sections or the explicit list)."""
        if self.node_positions_m is not None:
            return list(self.node_positions_m)
        nodes = [0.0]
        x = 0.0
        for s in self.sections:
            n = s.n_elements or 1
            for k in range(1, n + 1):
                nodes.append(x + s.length_m * k / n)
            x += s.length_m
        return nodes


class Disk(_Strict):
    """A rigid disk at a node, by its inertias or by its geometry.

    By inertias: ``mass_kg``, ``polar_inertia_kg_m2``, ``transverse_inertia_kg_m2``
    (about its own centre).  By geometry: ``outer_diameter_m``, ``inner_diameter_m``,
    ``width_m`` and ``material`` (a name from ``materials``).
    """

    name: str = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    mass_kg: NonNegFloat | None = None
    polar_inertia_kg_m2: NonNegFloat | None = None
    transverse_inertia_kg_m2: NonNegFloat | None = None
    outer_diameter_m: PositiveFloat | None = None
    inner_diameter_m: NonNegFloat | None = None
    width_m: PositiveFloat | None = None
    material: str | None = None

    @model_validator(mode="after")
    def _one_way(self) -> Disk:
        inert = (self.mass_kg, self.polar_inertia_kg_m2, self.transverse_inertia_kg_m2)
        geom = (self.outer_diameter_m, self.width_m, self.material)
        by_inertia = any(v is not None for v in inert)
        by_geometry = any(v is not None for v in geom) or self.inner_diameter_m is not None
        if by_inertia and by_geometry:
            raise ValueError("give a disk either by inertias or by geometry, not both")
        if by_inertia and any(v is None for v in inert):
            raise ValueError(
                "a disk by inertias needs mass_kg, polar_inertia_kg_m2 and transverse_inertia_kg_m2"
            )
        if not by_inertia:
            if any(v is None for v in geom):
                raise ValueError(
                    "a disk by geometry needs outer_diameter_m, width_m and material "
                    "(inner_diameter_m defaults to 0)"
                )
            assert self.outer_diameter_m is not None
            if (self.inner_diameter_m or 0.0) >= self.outer_diameter_m:
                raise ValueError("inner_diameter_m must be < outer_diameter_m")
        return self


class PointMass(_Strict):
    """A concentrated mass without rotary inertia at a node."""

    name: str = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    mass_kg: NonNegFloat


class LinearBearing(_Strict):
    """A linear spring–damper between a rotor node and ground (y, z directions).

    Force on the rotor: F = −k·u − c·u̇ with the 2×2 matrices [[yy, yz], [zy, zz]].
    Negative stiffness is allowed (an uncontrolled biased AMB has one).
    """

    type: Literal["linear"] = "linear"
    name: str
    node: Annotated[int, _NUMBER, Field(ge=1)]
    kyy_N_per_m: FiniteFloat
    kzz_N_per_m: FiniteFloat
    kyz_N_per_m: FiniteFloat = 0.0
    kzy_N_per_m: FiniteFloat = 0.0
    cyy_N_s_per_m: FiniteFloat = 0.0
    czz_N_s_per_m: FiniteFloat = 0.0
    cyz_N_s_per_m: FiniteFloat = 0.0
    czy_N_s_per_m: FiniteFloat = 0.0


class MagneticMaterial(_Strict):
    """B–H curve of an iron (see ``ambopt.actuators.bh``).

    ``linear``: ``permeability_H_per_m`` (and optionally ``saturation_T``, the flux
    density treated as the limit).  ``piecewise``: the reference's eq. 16/29 curve
    (defaults μ₁ = 500 μ₀, μ₂ = 40 μ₀, B₁ = 2.0 T, B₂ = 2.3 T; flat above B₂ unless
    ``saturated_slope_H_per_m`` > 0).  ``froehlich``: B = μ₀H + J_s H/(H_k + |H|).
    ``hiperco50``: a Froehlich curve shaped like annealed Hiperco 50.
    """

    model: Literal["linear", "piecewise", "froehlich", "hiperco50"]
    permeability_H_per_m: PositiveFloat | None = None
    saturation_T: PositiveFloat | None = None
    mu1_H_per_m: PositiveFloat = 500 * 4e-7 * math.pi
    mu2_H_per_m: PositiveFloat = 40 * 4e-7 * math.pi
    b1_T: PositiveFloat = 2.0
    b2_T: PositiveFloat = 2.3
    saturated_slope_H_per_m: NonNegFloat = 0.0
    js_T: PositiveFloat | None = None
    hk_A_per_m: PositiveFloat | None = None
    knee_T: PositiveFloat | None = None

    @model_validator(mode="after")
    def _complete(self) -> MagneticMaterial:
        if self.model == "linear" and self.permeability_H_per_m is None:
            raise ValueError("a linear magnetic material needs permeability_H_per_m > 0")
        if self.model == "piecewise" and not self.b1_T < self.b2_T:
            raise ValueError(f"need b1_T < b2_T (got {self.b1_T} and {self.b2_T})")
        if self.model == "froehlich" and (self.js_T is None or self.hk_A_per_m is None):
            raise ValueError("a froehlich magnetic material needs js_T > 0 and hk_A_per_m > 0")
        return self


class IdealPD(_Strict):
    """Instantaneous PD feedback from bearing-node displacement to control current.

    i = −(P u + D u̇) in each axis: the bearing then acts as k = K_i P + k_pos,
    c = K_i D.  A stand-in until the closed-loop electronics (sensors, filters,
    amplifiers with their dynamics) are modelled.
    """

    model: Literal["ideal_pd"] = "ideal_pd"
    proportional_A_per_m: NonNegFloat
    derivative_A_s_per_m: NonNegFloat = 0.0


class LeadLagFilter(_Strict):
    """Lead or lag, gain · (s/ω_z + 1)/(s/ω_p + 1) (reference eqs. 48/50)."""

    type: Literal["lead_lag"]
    gain: FiniteFloat = 1.0
    zero_rad_per_s: PositiveFloat
    pole_rad_per_s: PositiveFloat

    def to_tf(self):
        """The filter's transfer function."""
        from ..electronics import blocks as bl

        return bl.lead_lag(self.gain, self.zero_rad_per_s, self.pole_rad_per_s)


class NotchFilter(_Strict):
    """Notch at ω_c with damping ζ (reference eq. 52); unit gain away from ω_c."""

    type: Literal["notch"]
    center_rad_per_s: PositiveFloat
    damping: NonNegFloat

    def to_tf(self):
        """The filter's transfer function."""
        from ..electronics import blocks as bl

        return bl.notch(self.center_rad_per_s, self.damping)


class LowPassFilter(_Strict):
    """Low pass of ``order`` at ω_c: Butterworth or ``repeated`` first-order poles, times
    ``gain``."""

    type: Literal["low_pass"]
    cutoff_rad_per_s: PositiveFloat
    order: Annotated[int, _NUMBER, Field(ge=1, le=12)] = 1
    kind: Literal["butterworth", "repeated"] = "butterworth"
    gain: FiniteFloat = 1.0

    def to_tf(self):
        """The filter's transfer function."""
        from ..electronics import blocks as bl
        from ..electronics.tf import TransferFunction

        tf = bl.low_pass(self.cutoff_rad_per_s, self.order, self.kind)
        return tf * TransferFunction.of([self.gain], [1.0]) if self.gain != 1.0 else tf


class RationalFilter(_Strict):
    """Any proper rational filter: ``num`` and ``den`` in descending powers of s."""

    type: Literal["rational"]
    num: list[FiniteFloat] = Field(min_length=1)
    den: list[FiniteFloat] = Field(min_length=1)

    @model_validator(mode="after")
    def _proper(self) -> RationalFilter:
        if len(self.num) > len(self.den):
            raise ValueError("rational filter must be proper: len(num) <= len(den)")
        if not any(self.den):
            raise ValueError("den must not be zero")
        return self

    def to_tf(self):
        """The filter's transfer function."""
        from ..electronics.tf import TransferFunction

        return TransferFunction.of(self.num, self.den)


# a filter of the controller path: each kind takes its own fields only (a notch with a
# ``gain`` or a lead-lag with an ``order`` is refused, where one model of all of them
# ignored what its kind does not use)
FilterConfig = Annotated[
    LeadLagFilter | NotchFilter | LowPassFilter | RationalFilter, Field(discriminator="type")
]


class ControlLoop(_Strict):
    """One axis chain, used for both axes of the bearing: sensor → [filters] → PD →
    amplifier → (optional actuator low-pass) → current (reference §§ 2.3, 4.1).

    The injection point of the sensitivity function (ISO 14839-3) is between the
    sensor and the controller.
    """

    model: Literal["loop"] = "loop"
    sensor_gain_V_per_m: PositiveFloat
    sensor_time_constant_s: NonNegFloat = 0.0
    proportional: NonNegFloat
    derivative_s: NonNegFloat = 0.0
    proportional_time_constant_s: NonNegFloat = 0.0
    derivative_time_constant_s: NonNegFloat = 0.0
    derivative_filter_order: Annotated[int, _NUMBER, Field(ge=0, le=4)] = 2
    filters: list[FilterConfig] = Field(default_factory=list)
    amplifier_gain_A_per_V: PositiveFloat
    amplifier_bandwidth_rad_per_s: PositiveFloat
    amplifier_voltage_limit_V: PositiveFloat | None = None
    amplifier_current_limit_A: PositiveFloat | None = None
    actuator_natural_frequency_rad_per_s: PositiveFloat | None = None
    actuator_damping_ratio: NonNegFloat = 0.7

    @model_validator(mode="after")
    def _proper(self) -> ControlLoop:
        if (
            self.derivative_s > 0
            and self.proportional_time_constant_s == 0
            and (self.derivative_time_constant_s == 0 or self.derivative_filter_order == 0)
        ):
            raise ValueError(
                "a derivative gain needs a filter: set derivative_time_constant_s > 0 "
                "(with derivative_filter_order >= 1) or proportional_time_constant_s > 0"
            )
        return self


class _AMBBase(_Strict):
    name: str
    node: Annotated[int, _NUMBER, Field(ge=1)]
    turns: Annotated[int, _NUMBER, Field(ge=1, le=100000)]
    air_gap_m: PositiveFloat
    gap_area_m2: PositiveFloat
    flux_derate: Annotated[float, _NUMBER, Field(gt=0, le=1)] | None = Field(
        default=None,
        description="d_B of eq. 24 (default: the conventions' flux_derate, 1.0 corrected)",
    )
    stator_material: str
    rotor_material: str
    coil_resistance_ohm: PositiveFloat | None = None
    coil_inductance_H: PositiveFloat | None = None
    control: IdealPD | ControlLoop | None = Field(default=None, discriminator="model")
    control_z: IdealPD | ControlLoop | None = Field(
        default=None,
        discriminator="model",
        description="a different control for the z axis (default: `control` for both)",
    )

    @model_validator(mode="after")
    def _axis_controls(self) -> _AMBBase:
        if self.control_z is not None:
            if self.control is None:
                raise ValueError("control_z needs a control (for the y axis) too")
            if self.control_z.model != self.control.model:
                raise ValueError(
                    f"control_z must be of the same model as control ({self.control.model!r})"
                )
        return self

    def axis_control(self, axis: int) -> IdealPD | ControlLoop | None:
        """The control of axis 0 (y) or 1 (z)."""
        return self.control_z if axis == 1 and self.control_z is not None else self.control


class HeteropolarGeometryConfig(_Strict):
    """Design-level dimensions of an 8-pole heteropolar stator (reference § 9.1.2)."""

    rotor_radius_m: PositiveFloat
    pole_width_m: PositiveFloat
    coil_space_radius_m: PositiveFloat
    stator_outer_radius_m: PositiveFloat
    journal_radius_m: NonNegFloat = 0.0
    wire_diameter_m: PositiveFloat = 0.00129
    packing_factor: Annotated[float, _NUMBER, Field(gt=0, le=1)] = 0.85
    stator_density_kg_per_m3: PositiveFloat = 7770.0
    coil_density_kg_per_m3: PositiveFloat = 8910.0
    copper_resistivity_ohm_m: PositiveFloat = 1.68e-8

    @model_validator(mode="after")
    def _order(self) -> HeteropolarGeometryConfig:
        if not self.journal_radius_m < self.rotor_radius_m:
            raise ValueError("journal_radius_m must be < rotor_radius_m")
        if not self.coil_space_radius_m < self.stator_outer_radius_m:
            raise ValueError("coil_space_radius_m must be < stator_outer_radius_m")
        return self


class HeteropolarBearing(_AMBBase):
    """Heteropolar radial AMB: four bias-plus-control flux loops (reference § 2.1.2).

    Either a circuit (``stator_path_m``, ``rotor_path_m`` and optional areas, which
    default to the gap area; the reference's Table 3 form) or a ``geometry`` from
    which the paths, mass, coil and feasibility follow.  ``turns``: for the 8-pole layout
    the turns of each pole coil (the N of the reference's Tables 9-10); for the C-core the
    turns of the loop (N/2 on each of its two coils).

    Each loop's coils carry I_b + i_c (the loop facing the control direction) or
    I_b − i_c (the opposite loop), i_c the amplifier's control current.  ``coil_drive``:
    ``bias_plus_control`` lets I_b − i_c go negative (a bipolar amplifier; a reversed
    current attracts as a positive one does, which is how the reference's Fig. 97 coil
    currents come out), ``unipolar`` clips each coil current at zero (a one-quadrant
    amplifier).  The amplifier's current limit is the limit of each coil's current, so
    the control current saturates at ±(limit − I_b).
    """

    type: Literal["heteropolar"]
    layout: Literal["c_core", "8_pole"] = "8_pole"
    bias_current_A: PositiveFloat
    coil_drive: Literal["bias_plus_control", "unipolar"] = "bias_plus_control"
    stator_path_m: PositiveFloat | None = None
    rotor_path_m: PositiveFloat | None = None
    stator_area_m2: PositiveFloat | None = None
    rotor_area_m2: PositiveFloat | None = None
    geometry: HeteropolarGeometryConfig | None = None

    @model_validator(mode="after")
    def _one_way(self) -> HeteropolarBearing:
        paths = (self.stator_path_m, self.rotor_path_m, self.stator_area_m2, self.rotor_area_m2)
        if self.geometry is not None and any(v is not None for v in paths):
            raise ValueError("give the circuit paths or a geometry, not both")
        if self.geometry is None and (self.stator_path_m is None or self.rotor_path_m is None):
            raise ValueError("without a geometry, stator_path_m and rotor_path_m are needed")
        if self.geometry is not None and self.geometry.pole_width_m**2 > 100 * self.gap_area_m2:
            raise ValueError("pole_width_m is implausibly large for gap_area_m2")
        for ctl in (self.control, self.control_z):
            lim = getattr(ctl, "amplifier_current_limit_A", None)
            if lim is not None and not self.bias_current_A < lim:
                raise ValueError(
                    f"bias_current_A = {self.bias_current_A:g} A must be below the coil "
                    f"current limit amplifier_current_limit_A = {lim:g} A (each coil "
                    "carries I_b ± i_c)"
                )
        return self


class HomopolarGeometryConfig(_Strict):
    """Design-level dimensions of the 4-pole homopolar AMB (reference § 8.1, Table 6)."""

    rotor_radius_m: PositiveFloat
    pole_length_m: PositiveFloat
    coil_space_radius_m: PositiveFloat
    stator_radius_ratio: Annotated[float, _NUMBER, Field(gt=1)] = 1.1
    back_iron_thickness_m: PositiveFloat = 0.01
    wire_diameter_m: PositiveFloat = 0.00129
    packing_factor: Annotated[float, _NUMBER, Field(gt=0, le=1)] = 0.85
    axial_gap_ratio: Annotated[float, _NUMBER, Field(ge=0, lt=1)] = 0.1
    stator_density_kg_per_m3: PositiveFloat = 7770.0
    coil_density_kg_per_m3: PositiveFloat = 8910.0
    magnet_density_kg_per_m3: PositiveFloat = 7400.0
    back_iron_density_kg_per_m3: PositiveFloat = 7850.0
    copper_resistivity_ohm_m: PositiveFloat = 1.68e-8
    rotor_flux_area_m2: PositiveFloat | None = None
    max_outer_diameter_m: PositiveFloat | None = None
    max_length_m: PositiveFloat | None = None


class HomopolarBearing(_AMBBase):
    """Permanent-magnet-biased homopolar radial AMB (reference § 2.1.1).

    Iron paths may be given directly (Table 1 form: ``pole_path_m``,
    ``rotor_path_m``/``rotor_area_m2``, ``back_iron_path_m``/``back_iron_area_m2``),
    derived from ``geometry``, or left out (ideal iron).  Explicit paths override
    the derived ones.  ``turns`` is per pole coil.
    """

    type: Literal["homopolar"]
    magnet_thickness_m: PositiveFloat
    magnet_area_m2: PositiveFloat
    magnet_length_m: PositiveFloat | None = None
    coercivity_A_per_m: PositiveFloat
    magnet_permeability_H_per_m: PositiveFloat
    pole_path_m: PositiveFloat | None = None
    rotor_path_m: PositiveFloat | None = None
    rotor_area_m2: PositiveFloat | None = None
    back_iron_path_m: PositiveFloat | None = None
    back_iron_area_m2: PositiveFloat | None = None
    geometry: HomopolarGeometryConfig | None = None

    @model_validator(mode="after")
    def _pairs(self) -> HomopolarBearing:
        for a, b in (("rotor_path_m", "rotor_area_m2"), ("back_iron_path_m", "back_iron_area_m2")):
            if self.geometry is None and (getattr(self, a) is None) != (getattr(self, b) is None):
                raise ValueError(f"give {a} and {b} together (or a geometry)")
        if self.geometry is not None and self.magnet_length_m is None:
            raise ValueError("a geometry needs magnet_length_m (for the magnet mass, eq. 132)")
        return self


def _bearing_type(v: object) -> str:
    if isinstance(v, dict):
        return str(v.get("type", "linear"))
    return str(getattr(v, "type", "linear"))


Bearing = Annotated[
    Annotated[LinearBearing, Tag("linear")]
    | Annotated[HeteropolarBearing, Tag("heteropolar")]
    | Annotated[HomopolarBearing, Tag("homopolar")],
    Discriminator(_bearing_type),
]


class Sensor(_Strict):
    """A displacement sensor pair (y and z) at a node, serving one bearing."""

    name: str
    node: Annotated[int, _NUMBER, Field(ge=1)]
    bearing: str


class TransferFunctionConfig(_Strict):
    """A rational transfer function: coefficients in descending powers of s."""

    num: list[FiniteFloat] = Field(min_length=1)
    den: list[FiniteFloat] = Field(min_length=1)

    @model_validator(mode="after")
    def _proper(self) -> TransferFunctionConfig:
        n = len(self.num) - next((i for i, c in enumerate(self.num) if c != 0), len(self.num))
        d = len(self.den) - next((i for i, c in enumerate(self.den) if c != 0), len(self.den))
        if d == 0:
            raise ValueError("den must not be zero")
        if n > d:
            raise ValueError("the transfer function must be proper: degree(num) <= degree(den)")
        return self


class ComplianceEntry(TransferFunctionConfig):
    """One entry G_ij (m/N) of the support compliance matrix: displacement of channel
    ``row`` per force on channel ``col``; channels are named 'BEARING.y' / 'BEARING.z'."""

    row: str
    col: str


class SupportConfig(_Strict):
    """Bearing support.  ``rigid`` (default) or ``flexible``: a MIMO dynamic compliance
    (reference § 5) between the AMB stators and ground, given as a ``diagonal``
    transfer function for every controlled channel and/or explicit ``entries``
    (cross-coupled terms allowed).  Input: the force on the stator; output: its
    displacement.  It must be stable (every support is)."""

    type: Literal["rigid", "flexible"] = "rigid"
    diagonal: TransferFunctionConfig | None = None
    entries: list[ComplianceEntry] = Field(default_factory=list)

    @model_validator(mode="after")
    def _given(self) -> SupportConfig:
        if self.type == "flexible" and self.diagonal is None and not self.entries:
            raise ValueError("a flexible support needs a diagonal transfer function or entries")
        if self.type == "rigid" and (self.diagonal is not None or self.entries):
            raise ValueError("a rigid support takes no compliance; set type = 'flexible'")
        tfs = [("diagonal", self.diagonal)] if self.diagonal is not None else []
        tfs += [(f"entries.{i}", e) for i, e in enumerate(self.entries)]
        for where, tf in tfs:  # the realization's poles are the entries' poles
            den = np.trim_zeros(np.asarray(tf.den, dtype=float), "f")
            poles = np.roots(den) if den.size > 1 else np.zeros(0)
            if poles.size and poles.real.max() >= 0:
                raise ValueError(
                    f"{where}.den: the support compliance must be stable (a pole at "
                    f"{poles[np.argmax(poles.real)]:.4g} rad/s is not in the left half plane)"
                )
        return self


class OperatingConfig(_Strict):
    """Operating speed and the speed range of speed-dependent analyses (rpm at the edge)."""

    speed_rpm: SpeedRpm = 0.0
    speed_range_rpm: tuple[SpeedRpm, PositiveSpeedRpm] | None = None
    n_speeds: Annotated[int, _NUMBER, Field(ge=2, le=1000)] = 31

    @field_validator("speed_range_rpm")
    @classmethod
    def _ordered(cls, v: tuple[float, float] | None) -> tuple[float, float] | None:
        if v is not None and not v[0] < v[1]:
            raise ValueError("speed_range_rpm must be [min, max] with 0 <= min < max")
        return v


class Unbalance(_Strict):
    """A mass unbalance m·e (kg·m) at a node, at a phase angle from +y towards +z."""

    name: str = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    amount_kg_m: NonNegFloat
    phase_deg: FiniteFloat = 0.0


class Runout(_Strict):
    """Sensor runout of one channel ('BEARING.y' or 'BEARING.z') as harmonics of the spin
    frequency: ``harmonics = [[order, amplitude_m, phase_deg], ...]`` (reference Table 2)."""

    channel: str
    harmonics: list[
        tuple[
            Annotated[int, _NUMBER, Field(ge=1, le=50)],
            NonNegFloat,
            Annotated[float, _NUMBER, Field(ge=-360, le=360, allow_inf_nan=False)],
        ]
    ] = Field(min_length=1)


class Catcher(_Strict):
    """A catcher (touchdown) bearing at a node (reference § 4.3.1): radial clearance to the
    journal, contact stiffness and damping, Coulomb friction and the journal radius."""

    name: str = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    clearance_m: PositiveFloat
    stiffness_N_per_m: PositiveFloat = 1.0e8
    damping_N_s_per_m: NonNegFloat = 2.0e4
    friction: Annotated[float, _NUMBER, Field(ge=0, le=2, allow_inf_nan=False)] = 0.1
    journal_radius_m: PositiveFloat
    slip_regularization_m_per_s: PositiveFloat = 1.0e-3


class StaticLoad(_Strict):
    """A constant force (F_y, F_z) in N on a node (for example a process load)."""

    name: str = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    force_N: tuple[FiniteFloat, FiniteFloat]


class LevitationConfig(_Strict):
    """Lift-off from rest: the rotor starts displaced as a rigid body by
    ``initial_position_m`` (default: down by the smallest catcher clearance), at rest,
    and spins at ``speed_rpm`` (default 0).  ``initial_electronics``: ``settled`` (sensors
    and controllers in steady state on the offset, amplifier currents zero: the controller
    runs before the amplifiers are enabled) or ``zero`` (every electronics state zero, so
    the sensor signal jumps at t = 0 and the derivative path kicks).  ``static_loads``:
    whether the configured static loads act during the lift (default no: a machine is
    levitated before its process load comes on, reference § 9.1.1; gravity always acts)."""

    enabled: StrictBool = True
    static_loads: StrictBool = False
    initial_position_m: tuple[FiniteFloat, FiniteFloat] | None = None
    duration_s: Annotated[float, _NUMBER, Field(gt=0, le=100, allow_inf_nan=False)] = 0.05
    speed_rpm: SpeedRpm = 0.0
    initial_electronics: Literal["settled", "zero"] = "settled"


class UnbalanceTransientConfig(_Strict):
    """Unbalance transient from the static equilibrium (gravity and static loads) at a
    constant speed (default: the operating speed) until steady state."""

    enabled: StrictBool = True
    speed_rpm: PositiveSpeedRpm | None = None  # an unbalance needs the rotor to turn
    duration_s: Annotated[float, _NUMBER, Field(gt=0, le=100, allow_inf_nan=False)] | None = None
    steady_revolutions: Annotated[int, _NUMBER, Field(ge=1, le=1000)] = 5
    # fast-path step of this run (default: transient.time_step_s); a run from the static
    # equilibrium stays near the operating point, where a coarser step keeps its accuracy
    time_step_s: Annotated[float, _NUMBER, Field(gt=0, le=1e-3, allow_inf_nan=False)] | None = None


class RunUpConfig(_Strict):
    """Linear speed ramp for a waterfall diagram (FFT spectra against speed)."""

    start_rpm: SpeedRpm
    end_rpm: PositiveSpeedRpm
    duration_s: Annotated[float, _NUMBER, Field(gt=0, le=1000, allow_inf_nan=False)]
    node: Annotated[int, _NUMBER, Field(ge=1)] | None = None
    n_spectra: Annotated[int, _NUMBER, Field(ge=4, le=500)] = 40


class TransientConfig(_Strict):
    """Time transients (reference §§ 4.2.4-4.4): model, integrator and runs.

    ``model = "nonlinear"`` evaluates the actuator forces from the magnetic circuits (B-H
    saturation), limits the amplifiers and lets the rotor touch the catchers; ``"linear"``
    keeps the linearized forces, no limits and no catchers (the reference's linear code).
    ``method = "fast"`` integrates a reduced model with a compiled fixed-step exponential
    integrator; ``"reference"`` the full model with scipy's Radau at tight tolerances.
    """

    model: Literal["nonlinear", "linear"] = "nonlinear"
    method: Literal["fast", "reference"] = "fast"
    compare_linear: StrictBool = False
    gravity_m_per_s2: NonNegFloat = 9.80665
    time_step_s: Annotated[float, _NUMBER, Field(gt=0, le=1e-3, allow_inf_nan=False)] = 1.0e-5
    max_mode_frequency_hz: PositiveFloat = 1.0e4
    record_interval_s: Annotated[float, _NUMBER, Field(gt=0, le=0.1, allow_inf_nan=False)] = 5.0e-5
    sensor_noise_m: NonNegFloat = 0.0
    include_runout: StrictBool = Field(
        default=False,
        description="add the configured sensor runouts to the sensor signals (at standstill "
        "a runout is a constant sensor offset)",
    )
    seed: Annotated[int, _NUMBER, Field(ge=0)] = 0
    levitation: LevitationConfig | None = None
    unbalance: UnbalanceTransientConfig | None = None
    run_up: RunUpConfig | None = None

    @model_validator(mode="after")
    def _steps(self) -> TransientConfig:
        if self.record_interval_s < self.time_step_s:
            raise ValueError("record_interval_s must be >= time_step_s")
        return self


class CoreLossConfig(_Strict):
    """Bertotti core-loss coefficients of a laminated iron (see ``ambopt.losses``):
    p = k_h f B^α + π² d² f² B² / (6 ρ_e ρ_m) + k_e (f B)^1.5 in W/kg."""

    hysteresis_coefficient_W_per_kg: NonNegFloat
    hysteresis_exponent: Annotated[float, _NUMBER, Field(ge=1, le=3)] = 2.0
    excess_coefficient_W_per_kg: NonNegFloat = 0.0
    lamination_thickness_m: PositiveFloat
    resistivity_ohm_m: PositiveFloat
    density_kg_per_m3: PositiveFloat


class LossesConfig(_Strict):
    """Power losses at the steady operating point (reference § 6.1; docs/losses.md).

    ``stator_core`` / ``rotor_core``: a built-in core-loss material (``silicon_steel``:
    M-19 catalog fit; ``hiperco50``: estimate from material constants), ``auto`` (by the
    bearing's magnetic material: a ``hiperco50`` curve or a name containing "hiperco" →
    hiperco50, otherwise silicon steel) or custom coefficients.
    """

    enabled: StrictBool = True
    ohmic_current: Literal["rms", "max"] = "rms"
    stator_core: Literal["auto", "silicon_steel", "hiperco50"] | CoreLossConfig = "auto"
    rotor_core: Literal["auto", "silicon_steel", "hiperco50"] | CoreLossConfig = "auto"
    hysteresis_eta: PositiveFloat = 4.6e-4
    hysteresis_exponent: Annotated[float, _NUMBER, Field(ge=1, le=3)] = 1.6
    rotor_lamination_depth_m: PositiveFloat | None = Field(
        default=None,
        description="radial depth of the rotor's laminated sleeve (default: rotor radius minus "
        "journal radius for a heteropolar geometry, else the pole width)",
    )
    gas_density_kg_per_m3: PositiveFloat = 1.184
    gas_kinematic_viscosity_m2_per_s: PositiveFloat = 1.562e-5


class ThermalBoundaryConfig(_Strict):
    """A thermal boundary: ``fixed`` temperature, ``convection`` with a given h, or
    ``free`` convection (Churchill-Chu, eqs. 112-114, iterated at the film temperature)."""

    kind: Literal["fixed", "convection", "free"]
    temperature_C: Annotated[float, _NUMBER, Field(gt=-273.15, lt=2000, allow_inf_nan=False)] = 25.0
    h_W_per_m2K: NonNegFloat | None = None

    @model_validator(mode="after")
    def _h(self) -> ThermalBoundaryConfig:
        if self.kind == "convection" and self.h_W_per_m2K is None:
            raise ValueError("a convection boundary needs h_W_per_m2K")
        return self


class ThermalConfig(_Strict):
    """2-D FEM of each bearing's stator sector (reference § 6.2; docs/thermal.md).

    Defaults: housing at 25 °C; pole faces in forced convection from the spin speed
    (rotating-gap correlation) to air at ``ambient_C`` plus the windage as a heat flux;
    other faces in free convection (Churchill-Chu over the stack length).
    """

    enabled: StrictBool = True
    ambient_C: Annotated[float, _NUMBER, Field(gt=-273.15, lt=2000, allow_inf_nan=False)] = 25.0
    housing: ThermalBoundaryConfig = ThermalBoundaryConfig(kind="fixed")
    free_surfaces: ThermalBoundaryConfig | None = None
    pole_face_h_W_per_m2K: NonNegFloat | None = Field(
        default=None, description="override of the rotating-gap convection coefficient"
    )
    iron_conductivity_W_per_mK: PositiveFloat | None = None
    copper_conductivity_W_per_mK: PositiveFloat = 390.0
    insulation_conductivity_W_per_mK: PositiveFloat = 0.25
    coil_heat: Literal["volume", "slot"] = Field(
        default="volume",
        description="coil loss density: P_coil / (A_c l_turn) (volume) or, as the reference's "
        "check case, all of it in the two coil sides in the stack, P_coil / (2 A_c L) (slot)",
    )
    elements_across_half_pole: Annotated[int, _NUMBER, Field(ge=2, le=200)] = 8
    hot_spot_limit_C: Annotated[float, _NUMBER, Field(gt=-273.15, allow_inf_nan=False)] | None = (
        None
    )


class AnalysisConfig(_Strict):
    """What `analyze` computes and reports."""

    n_modes: Annotated[int, _NUMBER, Field(ge=1, le=200)] = 8
    max_frequency_hz: PositiveFloat | None = None
    campbell: StrictBool = True
    n_mode_shape_plots: Annotated[int, _NUMBER, Field(ge=0, le=12)] = 4
    n_response_speeds: Annotated[int, _NUMBER, Field(ge=10, le=5000)] = 300
    response_nodes: list[Annotated[int, _NUMBER, Field(ge=1)]] | None = None
    sensitivity_min_frequency_hz: PositiveFloat = 1.0
    sensitivity_max_frequency_hz: PositiveFloat = 2000.0
    n_sensitivity_frequencies: Annotated[int, _NUMBER, Field(ge=20, le=5000)] = 400


class SystemConfig(_Strict):
    """One design: rotor, attached masses, bearings, sensors, support, operating point."""

    name: str = Field(min_length=1)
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
    def _references(self) -> SystemConfig:
        problems: list[str] = []
        names = set(self.materials)
        for i, s in enumerate(self.rotor.sections):
            if s.material not in names:
                problems.append(
                    f"rotor.sections.{i}.material: unknown material {s.material!r} "
                    f"(defined: {sorted(names)})"
                )
        for i, d in enumerate(self.disks):
            if d.material is not None and d.material not in names:
                problems.append(
                    f"disks.{i}.material: unknown material {d.material!r} "
                    f"(defined: {sorted(names)})"
                )
        n = self.n_nodes
        for group, items in (
            ("disks", self.disks),
            ("point_masses", self.point_masses),
            ("bearings", self.bearings),
            ("sensors", self.sensors),
            ("unbalances", self.unbalances),
            ("catchers", self.catchers),
            ("static_loads", self.static_loads),
        ):
            for i, item in enumerate(items):
                if item.node > n:
                    problems.append(f"{group}.{i}.node: {item.node} is out of range 1..{n}")
        labels = {
            f"{b.name}.{ax}"
            for b in self.bearings
            if isinstance(getattr(b, "control", None), ControlLoop)
            for ax in "yz"
        }
        amb_labels = {f"{b.name}.{ax}" for b in self.bearings if b.type != "linear" for ax in "yz"}
        for i, r in enumerate(self.runouts):
            if r.channel not in amb_labels:
                problems.append(
                    f"runouts.{i}.channel: {r.channel!r} is no AMB axis "
                    f"(defined: {sorted(amb_labels)})"
                )
        supports = [("support", self.support)]
        supports += [(f"support_cases.{k}", v) for k, v in self.support_cases.items()]
        for where, sup in supports:
            for i, e in enumerate(sup.entries):
                for key in ("row", "col"):
                    if getattr(e, key) not in labels:
                        problems.append(
                            f"{where}.entries.{i}.{key}: {getattr(e, key)!r} is no controlled "
                            f"channel (defined: {sorted(labels)})"
                        )
        if self.support.type == "flexible" and not labels:
            problems.append("support: a flexible support needs AMBs with a loop control")
        mnames = set(self.magnetic_materials)
        for i, b in enumerate(self.bearings):
            for key in ("stator_material", "rotor_material"):
                m = getattr(b, key, None)
                if m is not None and m not in mnames:
                    problems.append(
                        f"bearings.{i}.{key}: unknown magnetic material {m!r} "
                        f"(defined in magnetic_materials: {sorted(mnames)})"
                    )
        bnames = [b.name for b in self.bearings]
        for group, items in (
            ("bearings", self.bearings),
            ("sensors", self.sensors),
            ("catchers", self.catchers),
        ):
            nm = [x.name for x in items if x.name]
            dup = sorted({x for x in nm if nm.count(x) > 1})
            if dup:
                problems.append(f"{group}: duplicate names {dup} (each name must be unique)")
        seen: dict[int, str] = {}
        for i, b in enumerate(self.bearings):
            if b.node in seen:
                problems.append(
                    f"bearings.{i}.node: node {b.node} already carries bearing "
                    f"{seen[b.node]!r} (one radial bearing per node)"
                )
            seen.setdefault(b.node, b.name)
        gaps = [b.air_gap_m for b in self.bearings if hasattr(b, "air_gap_m")]
        if gaps:
            for i, c in enumerate(self.catchers):
                if not c.clearance_m < min(gaps):
                    problems.append(
                        f"catchers.{i}.clearance_m: {c.clearance_m:g} m must be below the "
                        f"smallest AMB air gap {min(gaps):g} m (the catcher keeps the rotor "
                        "off the stator)"
                    )
        dens = {k: m.density_kg_per_m3 for k, m in self.materials.items()}
        massive = (
            any(dens.get(sec.material, 1.0) > 0 for sec in self.rotor.sections)
            or any(
                (d.mass_kg or 0.0) > 0 or (d.material is not None and dens.get(d.material, 1.0) > 0)
                for d in self.disks
            )
            or any(p.mass_kg > 0 for p in self.point_masses)
        )
        if not massive:
            problems.append(
                "materials: every section, disk and point mass is massless; the rotor needs "
                "mass (a density > 0, or a disk or point mass with mass_kg > 0)"
            )
        a = self.analysis
        if not a.sensitivity_min_frequency_hz < a.sensitivity_max_frequency_hz:
            problems.append(
                "analysis.sensitivity_min_frequency_hz: must be below "
                f"sensitivity_max_frequency_hz ({a.sensitivity_min_frequency_hz:g} >= "
                f"{a.sensitivity_max_frequency_hz:g} Hz)"
            )
        lv = self.transient.levitation if self.transient is not None else None
        if lv is not None and lv.initial_position_m is not None:
            room = min(c.clearance_m for c in self.catchers) if self.catchers else None
            room = room if room is not None else (min(gaps) if gaps else None)
            r0 = math.hypot(*lv.initial_position_m)
            if room is not None and r0 > room * (1 + 1e-9):
                problems.append(
                    f"transient.levitation.initial_position_m: the start {r0:g} m off centre "
                    f"lies beyond the clearance {room:g} m (allowed: 0 … {room:g} m)"
                )
        for i, s in enumerate(self.sensors):
            if s.bearing not in bnames:
                problems.append(
                    f"sensors.{i}.bearing: unknown bearing {s.bearing!r} (defined: {bnames})"
                )
        for k in self.analysis.response_nodes or []:
            if k > n:
                problems.append(f"analysis.response_nodes: {k} is out of range 1..{n}")
        if self.transient is not None and self.transient.run_up is not None:
            k = self.transient.run_up.node
            if k is not None and k > n:
                problems.append(f"transient.run_up.node: {k} is out of range 1..{n}")
            ru = self.transient.run_up
            if not ru.start_rpm < ru.end_rpm:
                problems.append("transient.run_up: need start_rpm < end_rpm")
        tr = self.transient
        ut = tr.unbalance if tr is not None else None
        runs = tr is not None and bool(self.unbalances) and (ut is None or ut.enabled)
        if runs and (ut is None or ut.speed_rpm is None) and self.operating.speed_rpm <= 0:
            problems.append(
                "transient.unbalance.speed_rpm: the unbalance transient runs at the operating "
                "speed, which is 0 rpm: give transient.unbalance.speed_rpm > 0, or a speed"
            )
        if problems:
            raise ValueError("; ".join(problems))
        return self
