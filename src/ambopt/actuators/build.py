"""Turn validated bearing configs into actuator models."""

from __future__ import annotations

import math

from ..config.schema import (
    HeteropolarBearing,
    HomopolarBearing,
    MagneticMaterial,
    SystemConfig,
)
from ..conventions import EQ29
from .bh import BHCurve, FroehlichBH, LinearBH, PiecewiseLinearBH, hiperco50
from .circuit import IronSegment
from .geometry import HeteropolarGeometry, HomopolarGeometry
from .heteropolar import HeteropolarAMB
from .homopolar import HomopolarAMB

__all__ = ["build_actuator", "curve_of"]


def curve_of(m: MagneticMaterial) -> BHCurve:
    """B–H curve object of a magnetic material config.

    Parameters
    ----------
    m : MagneticMaterial
        The material's config; its ``model`` ("linear", "piecewise", "froehlich" or
        "hiperco50") selects the curve and its ``*_T``, ``*_H_per_m`` and ``*_A_per_m``
        fields give the parameters.

    Returns
    -------
    BHCurve
        ``LinearBH``, ``PiecewiseLinearBH``, ``FroehlichBH``, or ``hiperco50()`` for the
        "hiperco50" model.
    """
    if m.model == "linear":
        assert m.permeability_H_per_m is not None
        return LinearBH(m.permeability_H_per_m, m.saturation_T or math.inf)
    if m.model == "piecewise":
        return PiecewiseLinearBH(
            m.mu1_H_per_m, m.mu2_H_per_m, m.b1_T, m.b2_T, m.saturated_slope_H_per_m
        )
    if m.model == "froehlich":
        assert m.js_T is not None and m.hk_A_per_m is not None
        return FroehlichBH(m.js_T, m.hk_A_per_m, m.knee_T or 0.0)
    return hiperco50()


def _heteropolar(b: HeteropolarBearing, cfg: SystemConfig) -> HeteropolarAMB:
    conv = cfg.readings
    if b.layout == "c_core":
        # a C-core loop threads its two pole coils: MMF 2 N I (Table 3's N = 500 of eq. 28
        # is the loop's, so 250 per coil)
        coil_turns = float(b.turns)
        mmf_turns = 2.0 * coil_turns
    else:
        # Tables 9-10: N turns on each of the 8 pole coils (eq. 158); a loop threads
        # both coils of its pole pair (2 N I) or, as eqs. 22-28 read, N I
        coil_turns = float(b.turns)
        mmf_turns = coil_turns * (2.0 if conv.heteropolar_loop_mmf == "two_coils" else 1.0)
    if conv.heteropolar_bh == "eq29":  # the reference's heteropolar iron (§ 2.1.2)
        stator = rotor = PiecewiseLinearBH(EQ29["mu1_H_per_m"], EQ29["mu2_H_per_m"],
                                           EQ29["b1_T"], EQ29["b2_T"])  # fmt: skip
    else:
        stator = curve_of(cfg.magnetic_materials[b.stator_material])
        rotor = curve_of(cfg.magnetic_materials[b.rotor_material])
    geom = None
    if b.geometry is not None:
        g = b.geometry
        geom = HeteropolarGeometry(
            rotor_radius=g.rotor_radius_m,
            pole_width=g.pole_width_m,
            coil_space_radius=g.coil_space_radius_m,
            stator_outer_radius=g.stator_outer_radius_m,
            journal_radius=g.journal_radius_m,
            air_gap=b.air_gap_m,
            gap_area=b.gap_area_m2,
            wire_diameter=g.wire_diameter_m,
            packing_factor=g.packing_factor,
            stator_density=g.stator_density_kg_per_m3,
            coil_density=g.coil_density_kg_per_m3,
            copper_resistivity=g.copper_resistivity_ohm_m,
            conventions=conv,
        )
        iron = geom.iron_paths(stator, rotor)
    else:
        assert b.stator_path_m is not None and b.rotor_path_m is not None
        iron = (
            IronSegment(b.stator_path_m, b.stator_area_m2 or b.gap_area_m2, stator),
            IronSegment(b.rotor_path_m, b.rotor_area_m2 or b.gap_area_m2, rotor),
        )
    return HeteropolarAMB(
        turns=mmf_turns,
        bias_current=b.bias_current_A,
        air_gap=b.air_gap_m,
        gap_area=b.gap_area_m2,
        iron=iron,
        flux_derate=conv.flux_derate if b.flux_derate is None else b.flux_derate,
        pole_angle=0.0 if b.layout == "c_core" else math.pi / 8,
        geometry=geom,
        resistance_override=b.coil_resistance_ohm,
        inductance_override=b.coil_inductance_H,
        coil_turns=coil_turns,
        inductance_model=conv.coil_inductance,
        unipolar=b.coil_drive == "unipolar",
    )


def _homopolar(b: HomopolarBearing, cfg: SystemConfig) -> HomopolarAMB:
    conv = cfg.readings
    stator = curve_of(cfg.magnetic_materials[b.stator_material])
    rotor = curve_of(cfg.magnetic_materials[b.rotor_material])
    geom = None
    paths: dict[str, tuple[IronSegment, ...]] = {"pole": (), "rotor": (), "back_iron": ()}
    if b.geometry is not None:
        g = b.geometry
        assert b.magnet_length_m is not None
        geom = HomopolarGeometry(
            rotor_radius=g.rotor_radius_m,
            pole_length=g.pole_length_m,
            coil_space_radius=g.coil_space_radius_m,
            air_gap=b.air_gap_m,
            gap_area=b.gap_area_m2,
            magnet_thickness=b.magnet_thickness_m,
            magnet_area=b.magnet_area_m2,
            magnet_length=b.magnet_length_m,
            wire_diameter=g.wire_diameter_m,
            packing_factor=g.packing_factor,
            stator_density=g.stator_density_kg_per_m3,
            coil_density=g.coil_density_kg_per_m3,
            magnet_density=g.magnet_density_kg_per_m3,
            back_iron_density=g.back_iron_density_kg_per_m3,
            back_iron_thickness=g.back_iron_thickness_m,
            copper_resistivity=g.copper_resistivity_ohm_m,
            stator_radius_ratio=g.stator_radius_ratio,
            axial_gap_ratio=g.axial_gap_ratio,
            max_outer_diameter=g.max_outer_diameter_m,
            max_length=g.max_length_m,
            rotor_flux_area=g.rotor_flux_area_m2,
            conventions=conv,
        )
        paths = geom.iron_paths(stator, rotor)
    if b.pole_path_m is not None:
        paths["pole"] = (IronSegment(b.pole_path_m, b.gap_area_m2, stator),)
    if b.rotor_path_m is not None and b.rotor_area_m2 is not None:
        paths["rotor"] = (IronSegment(b.rotor_path_m, b.rotor_area_m2, rotor),)
    if b.back_iron_path_m is not None and b.back_iron_area_m2 is not None:
        paths["back_iron"] = (IronSegment(b.back_iron_path_m, b.back_iron_area_m2, stator),)
    return HomopolarAMB(
        turns=b.turns,
        air_gap=b.air_gap_m,
        gap_area=b.gap_area_m2,
        magnet_thickness=b.magnet_thickness_m,
        magnet_area=b.magnet_area_m2,
        coercivity=b.coercivity_A_per_m,
        magnet_permeability=b.magnet_permeability_H_per_m,
        pole_iron=paths["pole"],
        rotor_iron=paths["rotor"],
        back_iron=paths["back_iron"],
        flux_derate=conv.flux_derate if b.flux_derate is None else b.flux_derate,
        geometry=geom,
        resistance_override=b.coil_resistance_ohm,
        inductance_override=b.coil_inductance_H,
        inductance_model=conv.coil_inductance,
    )


def build_actuator(b, cfg: SystemConfig):
    """The actuator model of a magnetic bearing config (any registered type).

    Parameters
    ----------
    b : HeteropolarBearing or HomopolarBearing or bearing config
        The bearing's config; its ``type`` tag selects the registered builder.
    cfg : SystemConfig
        The whole validated config (magnetic materials and ``readings`` conventions).

    Returns
    -------
    Actuator
        The actuator model (SI units), for example ``HeteropolarAMB`` or ``HomopolarAMB``.

    Raises
    ------
    ValueError
        If no actuator model is registered for the bearing's type.
    """
    from .protocol import build

    return build(b, cfg)


def _register() -> None:
    from .protocol import _TYPES, register

    for kind, builder in (("heteropolar", _heteropolar), ("homopolar", _homopolar)):
        if kind not in _TYPES:
            register(kind, builder)


_register()
