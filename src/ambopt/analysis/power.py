"""Power losses and stator temperatures at the steady operating point (reference ch. 6).

The operating point is the last ``steady_revolutions`` of the unbalance transient
(coil currents and gap flux densities per pole, sampled over whole revolutions); without
one, for bearings under ideal PD control, the linear static deflection under gravity and
the static loads with its PD currents; otherwise the bias state (rotor centred, no
control current).  The source is reported.  For each magnetic bearing:

* ohmic: heteropolar loops carry i_b ± i_c (clipped at zero for a unipolar drive; loop
  resistance R_loop); homopolar axes
  carry i_c through two coils in series (R_axis); RMS (default) or maximum current; or,
  with the ``homopolar_ohmic = "eq135"`` reading, eq. 135 literally: n_p I_max² R_coil;
* rotor (laminated sleeve of depth d_r under the stack, volume π (r_r² − (r_r − d_r)²) L):
  heteropolar: B_max the largest total gap flux density, f = (n_p/2) f_rot (a rotor
  point sees n_p/2 full reversals per revolution), rotational (eq. 104) and alternating
  (eq. 105) hysteresis and eddy current (eq. 106); homopolar: B_max the largest control
  flux density |B − B_bias|, f = f_rot, no rotational hysteresis;
* windage (eq. 107) over the actuator length (Table 6's air with the
  ``windage_air = "table6"`` reading, where ``[losses]`` sets no gas);
* stator core: the Bertotti model of the stator iron at f_rot with the amplitude of the
  pole flux density's fluctuation, (max − min)/2 (the DC bias of the minor loop is
  neglected), over the stator lamination volume.

The thermal model of each bearing with a geometry takes the hottest coil's loss in every
coil (the symmetric-sector assumption, conservative), the stator core loss spread over
the iron, and the windage as a heat flux on the pole faces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import losses as L
from ..config.schema import CoreLossConfig, LossesConfig, ThermalConfig
from ..config.units import STANDARD_GRAVITY
from ..conventions import TABLE6_AIR
from ..rotor.assembly import lateral_dofs
from ..thermal import Boundary, SectorGeometry, gap_h, mesh_sector, solve_sector
from ..thermal.fem import ThermalSolution
from ..thermal.fem import summary as thermal_summary

__all__ = ["BearingLoss", "OperatingPoint", "operating_point", "power_loss", "thermal"]

COMPONENTS = (
    "ohmic",
    "rotor_rotational_hysteresis",
    "rotor_alternating_hysteresis",
    "rotor_eddy",
    "windage",
    "stator_core",
)


@dataclass(frozen=True)
class OperatingPoint:
    """Steady operating point of one bearing: control currents (2, n_t) A and gap flux
    densities per pole (n_gaps, n_t) T at ``speed_rpm``."""

    bearing: str
    speed_rpm: float
    control_current_A: np.ndarray
    gap_flux_density_T: np.ndarray
    source: str  # "unbalance_transient", "static" (ideal PD, linear statics) or "bias"


@dataclass(frozen=True)
class BearingLoss:
    """Loss components (W) of one bearing and what they were computed from."""

    bearing: str
    type: str
    components: dict[str, float]
    coil_loss_W: list[float]
    details: dict[str, Any]

    @property
    def skipped(self) -> tuple[str, ...]:
        """Components not computed for want of data (NaN in ``components``, not summed)."""
        return tuple(self.details.get("skipped_components", ()))

    @property
    def total(self) -> float:
        """Sum of the computed components, W: NaN when any of them is not finite (a NaN
        core loss must not vanish from the total)."""
        return float(sum(v for k, v in self.components.items() if k not in self.skipped))


def operating_point(system, study=None) -> list[OperatingPoint]:
    """Operating points of the magnetic bearings from an unbalance-transient study (or the
    bias state at the operating speed).

    Parameters
    ----------
    system : System
        The assembled system.
    study : TransientStudy, optional
        The unbalance transient: its last ``steady_revolutions`` give the currents and
        flux densities.  Without it (or for a bearing it lacks): the linear static
        deflection and PD currents when every AMB has ideal PD control, else the bias
        state, both at ``operating.speed_rpm``.

    Returns
    -------
    list of OperatingPoint
        One per bearing with an actuator model: control currents (2, n_t) in A, gap flux
        densities (n_gaps, n_t) in T, the speed in rpm and the source.
    """
    cfg = system.config
    out = []
    res = study.result if study is not None else None
    if res is not None:
        rpm = float(study.summary.get("speed_rpm", cfg.operating.speed_rpm))
        ut = cfg.transient.unbalance if cfg.transient is not None else None
        revs = ut.steady_revolutions if ut is not None else 5
        win = revs * 60.0 / rpm if rpm > 0 else res.time_s[-1] * 0.25
        sel = res.time_s >= res.time_s[-1] - win
    static = None
    if res is None and all(b.actuator is None or b.proportional_A_per_m for b in system.bearings):
        static = _static_deflection(system)
    for bm in system.bearings:
        act = bm.actuator
        if act is None:
            continue
        if res is not None and bm.name in res.bearing_names:
            k = res.bearing_names.index(bm.name)
            cur = res.current[2 * k : 2 * k + 2][:, sel]
            flux = res.flux_density[k][:, sel]
            out.append(OperatingPoint(bm.name, rpm, cur, flux, "unbalance_transient"))
        elif static is not None:
            y, z = static[6 * bm.node + 1], static[6 * bm.node + 2]
            i = -bm.proportional_A_per_m * np.array([y, z])
            flux = _gap_flux(act, y, z, i[0], i[1])
            out.append(OperatingPoint(bm.name, cfg.operating.speed_rpm, i[:, None], flux,
                                      "static"))  # fmt: skip
        else:
            cur = np.zeros((2, 1))
            flux = _gap_flux(act)
            out.append(OperatingPoint(bm.name, cfg.operating.speed_rpm, cur, flux, "bias"))
    return out


def _static_deflection(system) -> np.ndarray:
    """Linear static deflection (m, rad) under gravity (−z) and the static loads, from the
    lateral DOFs of K (bearings with their ideal PD feedback included)."""
    import scipy.sparse.linalg as spla

    cfg = system.config
    n = system.n_dof
    g = cfg.transient.gravity_m_per_s2 if cfg.transient is not None else STANDARD_GRAVITY
    ez = np.zeros(n)
    ez[2::6] = 1.0
    f = -g * (system.M @ ez)
    for sl in cfg.static_loads:
        f[6 * (sl.node - 1) + 1] += sl.force_N[0]
        f[6 * (sl.node - 1) + 2] += sl.force_N[1]
    lat = lateral_dofs(n)
    K = system.K.tocsr()[lat][:, lat].tocsc()
    x = np.zeros(n)
    x[lat] = spla.spsolve(K, f[lat])
    return x


def _gap_flux(act, y: float = 0.0, z: float = 0.0, iy: float = 0.0, iz: float = 0.0):
    """Gap flux density per pole (n_gaps, 1) of an actuator at one state, T."""
    st = act.state(y, z, iy, iz)
    return np.asarray(st.gap_flux_density, dtype=float).reshape(-1, 1)


def _material(spec, magnetic_name: str, magnetic_cfg) -> L.CoreLossMaterial:
    if isinstance(spec, CoreLossConfig):
        return L.CoreLossMaterial(
            "custom",
            spec.hysteresis_coefficient_W_per_kg,
            spec.hysteresis_exponent,
            spec.excess_coefficient_W_per_kg,
            spec.lamination_thickness_m,
            spec.resistivity_ohm_m,
            spec.density_kg_per_m3,
            "config",
        )
    if spec == "auto":
        is_co = "hiperco" in magnetic_name.lower() or (
            magnetic_cfg is not None and magnetic_cfg.model == "hiperco50"
        )
        return L.HIPERCO50 if is_co else L.SILICON_STEEL
    return L.core_loss_material(spec)


def bearing_loss(system, bm, op: OperatingPoint, settings: LossesConfig) -> BearingLoss:
    """Loss components of one magnetic bearing at its operating point."""
    act = bm.actuator
    cfg = system.config
    bcfg = next(b for b in cfg.bearings if b.name == bm.name)
    f_rot = op.speed_rpm / 60.0
    omega = op.speed_rpm * math.pi / 30
    comp = dict.fromkeys(COMPONENTS, math.nan)
    det: dict[str, Any] = {"operating_point": op.source, "speed_rpm": op.speed_rpm}
    # ohmic
    R = act.coil_resistance
    loops = act.coil_group_currents(op.control_current_A)
    coils_per_group = 2  # a loop's two pole coils; an axis's two coils in series
    coil_loss: list[float] = []
    conv = cfg.readings
    if R is not None and act.kind == "homopolar" and conv.homopolar_ohmic == "eq135":
        # eq. 135 literally: n_p I_max² R_coil, every pole coil at the largest coil current
        n_p = int(getattr(act, "n_poles", 4))
        one = float(np.max(np.abs(loops))) ** 2 * R / coils_per_group if loops.size else 0.0
        comp["ohmic"] = n_p * one
        coil_loss = [one] * n_p
        det["ohmic_model"] = "eq135"
    elif R is not None:
        group = L.ohmic_loss(loops, np.full(loops.shape[0], R), settings.ohmic_current)
        comp["ohmic"] = float(group.sum())
        coil_loss = [float(g) / coils_per_group for g in group for _ in range(coils_per_group)]
    if R is not None:
        det["group_max_current_A"] = np.max(np.abs(loops), axis=1).tolist()
        det["group_rms_current_A"] = np.sqrt(np.mean(loops**2, axis=1)).tolist()
        det["group_resistance_ohm"] = R
    else:
        det["ohmic_skipped"] = "needs coil_resistance_ohm or a geometry"
    # flux
    B = op.gap_flux_density_T
    b_rotor, f_eff = act.rotor_flux(B, f_rot)
    Ba = np.abs(B)
    db_stator = float(np.max(0.5 * (Ba.max(axis=1) - Ba.min(axis=1))))
    det.update({"rotor_flux_density_T": b_rotor, "rotor_frequency_hz": f_eff,
                "stator_flux_amplitude_T": db_stator, "stator_frequency_hz": f_rot})  # fmt: skip
    dims = act.loss_dimensions()
    mm = cfg.magnetic_materials
    rot_mat = _material(settings.rotor_core, bcfg.rotor_material, mm.get(bcfg.rotor_material))
    st_mat = _material(settings.stator_core, bcfg.stator_material, mm.get(bcfg.stator_material))
    det["rotor_core_material"] = rot_mat.to_dict()
    det["stator_core_material"] = st_mat.to_dict()
    if dims is not None:
        rr = dims["rotor_radius"]
        depth = settings.rotor_lamination_depth_m or dims["depth"]
        depth = min(depth, rr)
        vol = math.pi * (rr**2 - (rr - depth) ** 2) * dims["stack_length"]
        det["rotor_lamination_volume_m3"] = vol
        comp["rotor_rotational_hysteresis"] = (
            float(L.rotational_hysteresis_density(b_rotor, f_eff)) * vol
            if act.rotor_flux_rotates
            else 0.0
        )
        comp["rotor_alternating_hysteresis"] = vol * float(
            L.alternating_hysteresis_density(
                b_rotor, f_eff, settings.hysteresis_eta, settings.hysteresis_exponent
            )
        )
        comp["rotor_eddy"] = vol * float(
            L.lamination_eddy_density(
                b_rotor, f_eff, rot_mat.lamination_thickness, rot_mat.resistivity
            )
        )
        gas = {k: getattr(settings, k) for k in TABLE6_AIR}
        if conv.windage_air == "table6":  # Table 6's air where [losses] does not set it
            gas.update({k: v for k, v in TABLE6_AIR.items() if k not in settings.model_fields_set})
        comp["windage"] = L.windage_loss(
            gas["gas_density_kg_per_m3"],
            gas["gas_kinematic_viscosity_m2_per_s"],
            dims["actuator_length"],
            rr,
            omega,
        )
        comp["stator_core"] = float(st_mat.loss_density(f_rot, db_stator)) * dims["stator_volume"]
        det["stator_volume_m3"] = dims["stator_volume"]
    else:
        det["rotor_and_stator_skipped"] = "needs the bearing's geometry"
    skipped = ["ohmic"] if "ohmic_skipped" in det else []
    if "rotor_and_stator_skipped" in det:
        skipped += [c for c in COMPONENTS if c != "ohmic"]
    det["skipped_components"] = skipped
    return BearingLoss(bm.name, act.kind, comp, coil_loss, det)


def power_loss(system, study=None) -> tuple[list[BearingLoss], dict[str, Any]]:
    """Losses of every magnetic bearing and the ``power_loss_W`` section.

    Parameters
    ----------
    system : System
        The assembled system; ``config.losses`` sets the loss models (defaults if unset).
    study : TransientStudy, optional
        The unbalance transient giving the operating point (see ``operating_point``).

    Returns
    -------
    items : list of BearingLoss
        Loss components of each magnetic bearing, W.
    section : dict
        The ``power_loss_W`` section: the sum of each component over the bearings (W;
        None where no bearing computed it), ``total`` (W) and ``per_bearing`` details.
    """
    settings = system.config.losses or LossesConfig()
    ops = {op.bearing: op for op in operating_point(system, study)}
    items = [
        bearing_loss(system, bm, ops[bm.name], settings)
        for bm in system.bearings
        if bm.actuator is not None and bm.name in ops
    ]
    section: dict[str, Any] = {}
    for c in COMPONENTS:  # None when no bearing computed it; NaN (null) when one failed
        vals = [b.components[c] for b in items if c not in b.skipped]
        section[c] = float(sum(vals)) if vals else None
    section["total"] = float(sum(b.total for b in items))
    bad = sorted({f"{b.bearing}.{c}" for b in items for c, v in b.components.items()
                  if c not in b.skipped and not math.isfinite(v)})  # fmt: skip
    if bad:
        section["non_finite_components"] = bad
    section["ohmic_current"] = settings.ohmic_current
    section["per_bearing"] = [
        {"bearing": b.bearing, "type": b.type, **b.components, "total": b.total,
         "coil_loss_W": b.coil_loss_W, **b.details}
        for b in items
    ]  # fmt: skip
    return items, section


# ------------------------------------------------------------------ thermal
def coil_conductivity(k_cu: float, k_ins: float, fill: float) -> float:
    """Transverse conductivity of a winding of parallel round wires (fill fraction φ) in
    insulation: Rayleigh's (Maxwell–Garnett) 2-D formula
    k = k_i [(k_c + k_i) + φ (k_c − k_i)] / [(k_c + k_i) − φ (k_c − k_i)], W/m/K."""
    a, b = k_cu + k_ins, fill * (k_cu - k_ins)
    return k_ins * (a + b) / (a - b)


def sector_geometry(act) -> SectorGeometry:
    """The stator sector of an actuator with a geometry."""
    g = act.geometry
    outer = act.sector_outer_radius
    return SectorGeometry(
        n_poles=int(g.n_poles),
        pole_tip_radius=g.pole_tip_radius,
        pole_width=g.pole_width,
        coil_space_radius=g.coil_space_radius,
        stator_outer_radius=outer,
        coil_thickness=g.coil_thickness,
        coil_area=g.coil_area(act.pole_coil_turns),
        axial_length=g.pole_length,
    )


def sector_heat(act, loss: BearingLoss, settings: ThermalConfig) -> tuple[dict, float]:
    """Volumetric heat per region (W/m³) and the windage flux on the pole faces (W/m²)."""
    g = act.geometry
    sec = sector_geometry(act)
    p_coil = max(loss.coil_loss_W) if loss.coil_loss_W else 0.0
    if settings.coil_heat == "volume":
        q_coil = p_coil / (sec.coil_area * g.turn_length)
    else:
        q_coil = p_coil / (2 * sec.coil_area * sec.axial_length)
    core = loss.components["stator_core"]
    core = core if math.isfinite(core) else 0.0
    vol = loss.details.get("stator_volume_m3", math.nan)
    # the homopolar sector is the coil plane: half the stator iron, half the windage
    q_core = core / vol if vol and math.isfinite(vol) else 0.0
    wind = loss.components["windage"]
    wind = (wind if math.isfinite(wind) else 0.0) * act.windage_share
    face = 2 * sec.pole_tip_radius * math.asin(0.5 * sec.pole_width / sec.pole_tip_radius)
    q_face = wind / (sec.n_poles * face * sec.axial_length)
    return {"coil": q_coil, "pole": q_core, "yoke": q_core}, q_face


def thermal(system, items: list[BearingLoss]) -> tuple[dict[str, ThermalSolution], dict]:
    """Stator temperature fields of the bearings with a geometry, and the ``thermal``
    section (hottest bearing first-level keys, all bearings under ``per_bearing``).

    Parameters
    ----------
    system : System
        The assembled system; ``config.thermal`` sets the thermal model (defaults if
        unset).
    items : list of BearingLoss
        The bearings' losses (W), from ``power_loss``.

    Returns
    -------
    solutions : dict of str to ThermalSolution
        Temperature field (°C) of each bearing with a geometry, by bearing name.
    section : dict
        The ``thermal`` section: ``hot_spot_C``, ``hot_spot_F``, ``bearing`` and
        ``hot_spot_region`` of the hottest bearing, ``per_bearing`` entries, and
        ``skipped`` bearings and the limit check where they apply.
    """
    settings = system.config.thermal or ThermalConfig()
    by_name = {b.bearing: b for b in items}
    sols: dict[str, ThermalSolution] = {}
    per = []
    skipped = {}
    for bm in system.bearings:
        act = bm.actuator
        if act is None or bm.name not in by_name:
            continue
        if act.geometry is None:
            skipped[bm.name] = "needs the bearing's geometry"
            continue
        bcfg = next(b for b in system.config.bearings if b.name == bm.name)
        sec = sector_geometry(act)
        mesh = mesh_sector(sec, n_width=settings.elements_across_half_pole)
        heat, q_face = sector_heat(act, by_name[bm.name], settings)
        co = "hiperco" in bcfg.stator_material.lower()
        k_fe = settings.iron_conductivity_W_per_mK or (30.0 if co else 28.0)
        k_coil = coil_conductivity(
            settings.copper_conductivity_W_per_mK,
            settings.insulation_conductivity_W_per_mK,
            act.geometry.packing_factor,
        )
        rpm = by_name[bm.name].details["speed_rpm"]
        t_amb = settings.ambient_C
        h_face = settings.pole_face_h_W_per_m2K
        if h_face is None:
            h_face = gap_h(rpm * math.pi / 30, act.geometry.rotor_radius, act.air_gap,
                           t_amb + 273.15)  # fmt: skip
        hc = settings.housing
        housing = _conv(hc, t_amb, sec.axial_length)
        fs = settings.free_surfaces
        free = (Boundary("free", t_amb, length_m=sec.axial_length) if fs is None
                else _conv(fs, t_amb, sec.axial_length))  # fmt: skip
        bcs = {
            "housing": housing,
            "pole_face": Boundary("convection", t_amb, h_face, flux_W_per_m2=q_face),
            "free": free,
        }
        sol = solve_sector(mesh, {"pole": k_fe, "yoke": k_fe, "coil": k_coil}, heat, bcs)
        sols[bm.name] = sol
        entry = {
            "bearing": bm.name,
            **thermal_summary(sol),
            "heat_W_per_m3": heat,
            "pole_face_flux_W_per_m2": q_face,
            "pole_face_h_W_per_m2K": h_face,
            "conductivity_W_per_mK": {"iron": k_fe, "coil": k_coil},
            "coil_heat": settings.coil_heat,
            "field": {
                "x_m": sol.sector.mesh.p[0],
                "y_m": sol.sector.mesh.p[1],
                "quads": sol.sector.mesh.t.T,
                "temperature_C": sol.temperature_C,
                "coil_elements": sol.sector.regions["coil"],
            },
        }
        per.append(entry)
    section: dict[str, Any] = {"per_bearing": per}
    if skipped:
        section["skipped"] = skipped
    if per:
        hot = max(per, key=lambda e: e["hot_spot_C"])
        for key in ("hot_spot_C", "hot_spot_F", "bearing", "hot_spot_region"):
            section[key] = hot[key]
        if settings.hot_spot_limit_C is not None:
            section["limit_C"] = settings.hot_spot_limit_C
            section["within_limit"] = bool(hot["hot_spot_C"] <= settings.hot_spot_limit_C)
    return sols, section


def _conv(bc, t_amb: float, length: float) -> Boundary:
    """The solver's boundary of a configured one (free convection over ``length``)."""
    if bc.kind == "fixed":
        return Boundary("fixed", bc.temperature_C)
    if bc.kind == "convection":
        return Boundary("convection", bc.temperature_C, bc.h_W_per_m2K or 0.0)
    return Boundary("free", bc.temperature_C, length_m=length)
