"""Bearings: linear bearings, magnetic materials, heteropolar and homopolar AMBs with
their geometries, sensors."""

from __future__ import annotations

import math
from typing import Annotated, Any, Literal

from pydantic import (
    Field,
    PlainValidator,
    model_validator,
)

from .control import ControlLoop, IdealPD
from .units import _NUMBER, FiniteFloat, Name, NonNegFloat, PositiveFloat, _Strict


class LinearBearing(_Strict):
    """A linear spring–damper between a rotor node and ground (y, z directions).

    Force on the rotor: F = −k·u − c·u̇ with the 2×2 matrices [[yy, yz], [zy, zz]].
    Negative stiffness is allowed (an uncontrolled biased AMB has one).
    """

    type: Literal["linear"] = "linear"
    name: Name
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
        mu0 = 4e-7 * math.pi
        if self.model == "linear" and self.permeability_H_per_m < mu0:
            raise ValueError(f"permeability_H_per_m = {self.permeability_H_per_m:.4g} H/m is "
                             f"below μ₀ = {mu0:.4g} H/m: iron is at least as permeable as "
                             "vacuum")  # fmt: skip
        if self.model == "piecewise" and not self.b1_T < self.b2_T:
            raise ValueError(f"need b1_T < b2_T (got {self.b1_T} and {self.b2_T})")
        if self.model == "piecewise" and not mu0 <= self.mu2_H_per_m < self.mu1_H_per_m:
            raise ValueError(f"need μ₀ ≤ mu2_H_per_m < mu1_H_per_m: the curve flattens above "
                             f"its knee b1_T (got mu1_H_per_m = {self.mu1_H_per_m:.4g}, "
                             f"mu2_H_per_m = {self.mu2_H_per_m:.4g} H/m; "
                             f"μ₀ = {mu0:.4g} H/m)")  # fmt: skip
        if self.model == "froehlich" and (self.js_T is None or self.hk_A_per_m is None):
            raise ValueError("a froehlich magnetic material needs js_T > 0 and hk_A_per_m > 0")
        return self


class _AMBBase(_Strict):
    name: Name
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
    which the paths, mass, coil and feasibility follow.  ``turns``: the turns of each pole
    coil, for both layouts and for the homopolar bearing too (the N of the reference's
    Tables 9-10; Table 3's N = 500 is the C-core loop's, two coils of 250).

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


class BearingRegistry(dict):
    """The bearing config model of each ``type`` tag: the shipped ones, and any that
    ``register_bearing_config`` adds (an actuator type is one module plus its config
    model; ``actuators.protocol.register_actuator`` registers both)."""


BEARING_CONFIGS = BearingRegistry(
    linear=LinearBearing, heteropolar=HeteropolarBearing, homopolar=HomopolarBearing
)


def register_bearing_config(tag: str, model: type[_Strict]) -> None:
    """Make ``type = tag`` a bearing of the config model ``model``."""
    if tag in BEARING_CONFIGS:
        raise ValueError(f"bearing type {tag!r} is registered already")
    BEARING_CONFIGS[tag] = model


def _validate_bearing(v: object) -> object:
    """A bearing table validated by the model its ``type`` names (a tagged union whose
    members come from the registry; the errors keep the table's own paths)."""
    if isinstance(v, tuple(BEARING_CONFIGS.values())):
        return v
    tag = _bearing_type(v)
    model = BEARING_CONFIGS.get(tag)
    if model is None:
        raise ValueError(
            f"type: unknown bearing type {tag!r} (one of: {', '.join(BEARING_CONFIGS)})"
        )
    return model.model_validate(v)


# a bearing: any registered type (the registry is also read by ``fields.field_at``)
Bearing = Annotated[Any, PlainValidator(_validate_bearing), BEARING_CONFIGS]


class Sensor(_Strict):
    """A displacement sensor pair (y and z) at a node, serving one bearing."""

    name: Name
    node: Annotated[int, _NUMBER, Field(ge=1)]
    bearing: str
