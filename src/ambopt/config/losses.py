"""Power losses and the thermal model."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import (
    Field,
    StrictBool,
    model_validator,
)

from .units import _NUMBER, NonNegFloat, PositiveFloat, _Strict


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
