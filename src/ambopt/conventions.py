"""The reference's readings and ambopt's corrections, one named setting each.

Where ambopt corrects the reference dissertation (shared/reference/ERRATA.md and the
errata table of docs/validation.md), the reference's own reading stays available so
that a user can reproduce a published number and see what the correction changes.
:data:`CORRECTED` is the default physics; :data:`REFERENCE` selects every reading of
the reference at once.  Each field names one correction:

``heteropolar_loop_mmf``
    8-pole heteropolar stator with N turns on each pole coil (Tables 9–10, eq. 158).
    ``"two_coils"``: a flux loop passes both coils of its pole pair, MMF = 2 N I.
    ``"one_coil"``: MMF = N I as the force equations (eqs. 22–28) are written.
``coil_area``
    ``"copper_over_packing"``: the copper fills the fraction η of the coil window,
    A_c = N A_w / η.  ``"copper_times_packing"``: A_c = N η A_w (eqs. 131, 159).
``back_iron``
    ``"full_ring"``: ρ π L_r ((r_s + t_bi)² − r_s²).  ``"as_printed"``: eq. 133
    without its π.
``pole_area``
    Area of a heteropolar pole in the lamination plane (eq. 157).  ``"exact"``: the
    strip between the tip and root circles.  ``"segments"``: the printed rectangle
    w_p (r_c − r_p) plus the segment at r_c minus the one at r_p.
``homopolar_stator_planes``
    2: both stator planes of the homopolar actuator carry iron; 1: eq. 129's one plane.
``flux_derate``
    d_B of bearings that do not state one: 1.0 (the circuit has no leakage path; the
    text's Table 3 stiffnesses need 1.0) or the 0.85 that eq. 24 calls typical.
``coil_inductance``
    ``"circuit"``: N dφ/di from the magnetic circuit.  ``"eq40"``: μ₀ N² A_g / l_c
    with l_c the coil's radial length (eq. 40).
``max_flux_density``
    ``"trajectory"``: the largest flux density over the whole transient.
    ``"max_current_instant"``: one circuit solve with i_cy = i_cz = i_max at the
    displacement of the maximum-current instant (eqs. 142–143).
``amplification_factor``
    ``"lateral_modes"``: the largest 1/(2ζ) of the lateral modes below the analysis
    frequency limit.  ``"all_eigenvalues"``: over every eigenvalue of the closed loop
    (§ 8.1.3 item 9, i = 1 … 332).
``heteropolar_bh``
    Iron of the heteropolar actuators.  ``"material"``: the B–H curve of the bearing's
    configured stator and rotor materials (the shipped ch. 9 base: a Hiperco 50 fit).
    ``"eq29"``: the reference's heteropolar model, the piecewise curve of eq. 29 with
    § 2.1.2's μ₁ = 0.0006285 H/m, μ₂ = 0.00005028 H/m, B₁ = 2.0 T, B₂ = 2.3 T, for
    stator and rotor alike (:data:`EQ29`).
``homopolar_ohmic``
    Ohmic loss of a homopolar actuator.  ``"coil_groups"``: Σ R i² over its two axes
    (each axis's two coils in series), with the current that ``losses.ohmic_current``
    selects (RMS or maximum).  ``"eq135"``: eq. 135 read literally, n_p I_max² R_coil,
    every one of the n_p pole coils at the largest coil current of the operating point.
``windage_air``
    Gas of the windage loss where ``[losses]`` does not set it.  ``"config"``: the
    defaults of ``LossesConfig`` (air at 25 °C, 1.184 kg/m³, 1.562e-5 m²/s).
    ``"table6"``: Table 6's air, ρ = 1.2 kg/m³, ν = 1.501e-5 m²/s.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Literal

__all__ = ["CORRECTED", "EQ29", "PRESETS", "REFERENCE", "TABLE6_AIR", "Conventions"]

#: eq. 29's piecewise B–H curve as § 2.1.2 prints it: μ₁ = 0.0006285 H/m ("= 500 μ₀"),
#: μ₂ = 0.00005028 H/m (40 μ₀; the text's "= 4 μ₀" is a misprint of 40 μ₀ = 5.027e-5),
#: B₁ = 2.0 T, B₂ = 2.3 T, flat above B₂.
EQ29 = {"mu1_H_per_m": 0.0006285, "mu2_H_per_m": 0.00005028, "b1_T": 2.0, "b2_T": 2.3}
#: Table 6's air (ch. 8): ρ_air = 1.2 kg/m³, ν_air = 1.501e-5 m²/s.
TABLE6_AIR = {"gas_density_kg_per_m3": 1.2, "gas_kinematic_viscosity_m2_per_s": 1.501e-5}


@dataclass(frozen=True)
class Conventions:
    """One reading per correction of the reference (see the module docstring)."""

    heteropolar_loop_mmf: Literal["two_coils", "one_coil"] = "two_coils"
    coil_area: Literal["copper_over_packing", "copper_times_packing"] = "copper_over_packing"
    back_iron: Literal["full_ring", "as_printed"] = "full_ring"
    pole_area: Literal["exact", "segments"] = "exact"
    homopolar_stator_planes: Literal[1, 2] = 2
    flux_derate: float = 1.0
    coil_inductance: Literal["circuit", "eq40"] = "circuit"
    max_flux_density: Literal["trajectory", "max_current_instant"] = "trajectory"
    amplification_factor: Literal["lateral_modes", "all_eigenvalues"] = "lateral_modes"
    heteropolar_bh: Literal["material", "eq29"] = "material"
    homopolar_ohmic: Literal["coil_groups", "eq135"] = "coil_groups"
    windage_air: Literal["config", "table6"] = "config"

    def with_overrides(self, **changes: object) -> Conventions:
        """A copy with some settings changed (``None`` values are ignored)."""
        return replace(self, **{k: v for k, v in changes.items() if v is not None})

    def differences(self, other: Conventions) -> dict[str, tuple[object, object]]:
        """Settings where ``self`` and ``other`` differ: name → (self's, other's)."""
        out = {}
        for f in fields(self):
            a, b = getattr(self, f.name), getattr(other, f.name)
            if a != b:
                out[f.name] = (a, b)
        return out


CORRECTED = Conventions()
REFERENCE = Conventions(
    heteropolar_loop_mmf="one_coil",
    coil_area="copper_times_packing",
    back_iron="as_printed",
    pole_area="segments",
    homopolar_stator_planes=1,
    flux_derate=0.85,
    coil_inductance="eq40",
    max_flux_density="max_current_instant",
    amplification_factor="all_eigenvalues",
    heteropolar_bh="eq29",
    homopolar_ohmic="eq135",
    windage_air="table6",
)
PRESETS = {"corrected": CORRECTED, "reference": REFERENCE}
