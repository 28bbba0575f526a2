"""Regenerate the tables of docs/reproduction.md from the shipped configs (``make reproduce``).

Every published design point of chs. 8 and 9 (Tables 7/8 and 10/11) is evaluated through
its shipped problem (``homb_opt_3600``, ``hemb_opt_3600``) with every constraint of the
problem kept but made non-binding, so that every stage runs and every constrained value
is computed; a stage that cannot run (a circuit that does not converge, a rotor that
never leaves its catchers) ends the evaluation with its reason, as in a study.  The
sensitivity stage is added to the ch. 9 problem (no constraint reads it there).

Each table of the page sits between ``<!-- reproduce:NAME -->`` and
``<!-- /reproduce:NAME -->``; this script rewrites them (``--write``), checks them
(``--check``: exit 1 naming each block that differs) or prints them (default).  The raw
numbers go to ``out/reproduce/points.json``.

``--studies DIR`` also regenerates the converged-study table from the run folders
``DIR/<study>`` of ``make reproduce-studies`` (each study run until converged); without
it that block is left as it is.

Run: ``.venv/bin/python scripts/reproduce.py [--write | --check] [--studies out]``.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
from pathlib import Path
from typing import Any

from ambopt.config import example_path
from ambopt.optimize.evaluate import Evaluator
from ambopt.optimize.problem import load_problem

PAGE = Path(__file__).resolve().parents[1] / "docs" / "reproduction.md"
NAN = math.nan

# ---------------------------------------------------------------- the published values
# Table 7 (m, m², turns, gains) and Table 8 (kg, W, mm, –)
TABLE7 = {
    "A": dict(pole_length=0.01, air_gap=0.00033, magnet_thickness=0.005, magnet_length=0.023,
              gap_area=0.00039, magnet_area=0.0014, turns=56, coil_radius=0.081, gp=60.3,
              gd=0.25),
    "B": dict(pole_length=0.028, air_gap=0.00030, magnet_thickness=0.018, magnet_length=0.036,
              gap_area=0.0025, magnet_area=0.0041, turns=43, coil_radius=0.083, gp=27.6,
              gd=0.19),
}  # fmt: skip
TABLE8 = {"A": dict(mass=3.81, loss=24.7, vibration_mm=0.0155, af=2.43),
          "B": dict(mass=13.3, loss=18.1, vibration_mm=0.0066, af=3.62)}  # fmt: skip
# Table 10 (A, turns per pole coil, m², m, m, m, m, –, s, N)
TABLE10 = {
    "A": dict(bias_current=4.0, turns=179, gap_area=0.0021, rotor_radius=0.0745,
              pole_width=0.0241, coil_radius=0.1124, stator_radius=0.1369, gp=16.8,
              gd=0.024, static_load=8251.1),
    "B": dict(bias_current=6.4, turns=168, gap_area=0.0016, rotor_radius=0.0863,
              pole_width=0.0263, coil_radius=0.1078, stator_radius=0.1353, gp=16.9,
              gd=0.023, static_load=7995.7),
    "C": dict(bias_current=3.8, turns=173, gap_area=0.0017, rotor_radius=0.0746,
              pole_width=0.0239, coil_radius=0.1126, stator_radius=0.1435, gp=15.4,
              gd=0.029, static_load=3180.9),
}  # fmt: skip
# Table 11: kg, N, W, °F, mm, W, W, W, W
TABLE11 = {
    "A": dict(mass=22.1, load=8251.1, loss=365.8, hot_F=127.2, dmax_mm=0.058, ohmic=242.0,
              hysteresis=84.3, eddy=33.2, windage=5.2),
    "B": dict(mass=15.3, load=7995.7, loss=512.1, hot_F=114.9, dmax_mm=0.051, ohmic=285.5,
              hysteresis=151.8, eddy=68.3, windage=6.1),
    "C": dict(mass=21.2, load=3180.9, loss=178.4, hot_F=101.2, dmax_mm=0.035, ohmic=109.0,
              hysteresis=49.2, eddy=15.6, windage=4.2),
}  # fmt: skip
FIG95 = {"ohmic": 66.2, "hysteresis": 23.1}  # § 9.2.1: shares of point A's total, %
FIG97 = {"+z": 11.2, "-z": 3.5, "+-y": 4.0}  # point A's steady coil currents, A

# the readings compared; "reference" is every reading of the reference (eq. 29 iron)
CH8_READINGS = {"reference": "reference", "corrected": "corrected"}
CH9_READINGS = {
    "reference": ("reference", ""),
    "reference, d_B = 1": ({"preset": "reference", "flux_derate": 1.0}, ""),
    "reference, Hiperco iron": ({"preset": "reference", "heteropolar_bh": "material"}, ""),
    "reference, Hiperco iron, bias_plus_control": (
        {"preset": "reference", "heteropolar_bh": "material"}, "bias_plus_control"),
    "corrected": ("corrected", ""),
}  # fmt: skip


# ---------------------------------------------------------------- evaluation
def nonbinding(prob, drop_stages: tuple[str, ...] = (), extra: tuple[str, ...] = ()):
    """The problem with every constraint kept but never binding (a ``<=`` limit of 1e30,
    a ``>=`` one of −1e30, a ``true`` one asked as ``<= 1e30`` of its number), the
    constraints of ``drop_stages`` (key prefixes) removed, and a non-binding constraint
    on each key of ``extra``, so that its stage runs."""
    keep = []
    for c in prob.constraints:
        if c.key.split(".")[0] in drop_stages:
            continue
        if c.op == ">=":
            keep.append(c.model_copy(update={"limit": -1e30}))
        else:
            keep.append(c.model_copy(update={"op": "<=", "limit": 1e30}))
    for k in extra:
        more = {"name": k.replace(".", "_"), "key": k, "op": "<=", "limit": 1e30, "scale": None}
        keep.append(keep[0].model_copy(update=more))
    return prob.model_copy(update={"constraints": keep})


def evaluator(problem: str, overrides: dict, drop_stages=(), extra=()) -> Evaluator:
    """The evaluator of a shipped problem with ``overrides`` added and every constraint
    non-binding (``nonbinding``)."""
    prob, base = load_problem(example_path(problem))
    prob = nonbinding(prob, drop_stages, extra)
    prob = prob.model_copy(update={"overrides": {**prob.overrides, **overrides}})
    return Evaluator(prob, base)


def evaluate(problem: str, x: dict, overrides: dict, drop_stages=(), extra=()):
    """(evaluation, results) of one design of a shipped problem, every stage run."""
    ev = evaluator(problem, overrides, drop_stages, extra)
    e = ev([x[v.name] for v in ev.problem.variables])
    return e, e.extra["results"]


def _get(d: dict, *path, default=NAN):
    for p in path:
        if not isinstance(d, dict) or p not in d or d[p] is None:
            return default
        d = d[p]
    return d


def _per_actuator(section: dict, comp: str) -> float:
    """One bearing's share of a machine loss component (the two bearings are equal)."""
    v = section.get(comp)
    return NAN if v is None else float(v) / 2


def _sections(r: dict) -> tuple[dict, dict, dict]:
    """The levitation, unbalance-transient and loss sections of a design's results.  The
    peaks of a levitation that did not settle (a rotor chattering on its catchers, or a
    run stopped by its circuit) and of an unbalance transient that did not run are those
    of a chaotic or aborted trajectory: they move with round-off (a BLAS thread more), so
    they are left out, and the evaluation column says why."""
    lev, op = r.get("levitation", {}), r.get("unbalance_transient", {})
    if not lev.get("settled"):
        lev = {k: v for k, v in lev.items() if k == "lift_margin_m"}
    if op.get("status") != "ok":
        op = {}
    return lev, op, r.get("power_loss_W", {})


def ch8_point(point: str, reading: str, operation_only: bool = False) -> dict[str, Any]:
    """The numbers of one ch. 8 row."""
    drop = ("levitation",) if operation_only else ()
    e, r = evaluate("homb_opt_3600", TABLE7[point], {"conventions": CH8_READINGS[reading]},
                    drop)  # fmt: skip
    lev, op, pl = _sections(r)
    return {
        "point": point, "reading": reading, "operation_only": operation_only,
        "status": e.status, "reason": e.reason,
        "mass_kg": e.objectives[0], "vibration_m": e.objectives[1],
        "loss_machine_W": _get(pl, "total"),
        "ohmic_machine_W": _get(pl, "ohmic"),
        "af": _get(r, "stability", "max_amplification_factor"),
        "lift_margin_m": _get(lev, "lift_margin_m"),
        "lev_current_A": _get(lev, "max_current_A"), "op_current_A": _get(op, "max_current_A"),
        "lev_voltage_V": _get(lev, "max_voltage_V"), "op_voltage_V": _get(op, "max_voltage_V"),
        "lev_flux_T": _get(lev, "max_flux_density_T"),
        "op_flux_T": _get(op, "max_flux_density_T"),
        "components_W": {k: _per_actuator(pl, k) for k in _COMPONENTS},
    }  # fmt: skip


_COMPONENTS = ("ohmic", "rotor_rotational_hysteresis", "rotor_alternating_hysteresis",
               "rotor_eddy", "windage", "stator_core")  # fmt: skip


def ch9_point(point: str, reading: str) -> dict[str, Any]:
    """The numbers of one ch. 9 row."""
    conv, drive = CH9_READINGS[reading]
    over: dict[str, Any] = {"conventions": conv}
    if drive:
        over["bearings.*.coil_drive"] = drive
    e, r = evaluate("hemb_opt_3600", TABLE10[point], over, extra=("sensitivity.peak",))
    lev, op, pl = _sections(r)
    coils = _get(op, "steady_coil_currents_A", "AMB-A", default={})
    return {
        "point": point, "reading": reading, "status": e.status, "reason": e.reason,
        "mass_kg": e.objectives[0], "load_N": e.objectives[1],
        "loss_machine_W": _get(pl, "total"),
        "components_W": {k: _per_actuator(pl, k) for k in _COMPONENTS},
        "hot_spot_C": _get(r, "thermal", "hot_spot_C"),
        "hot_spot_F": _get(r, "thermal", "hot_spot_F"),
        "dmax_m": _get(op, "max_displacement_m"),
        "excursion_ratio": _get(op, "max_excursion_ratio"),
        "lift_margin_m": _get(lev, "lift_margin_m"),
        "lev_coil_current_A": _get(lev, "max_coil_current_A"),
        "op_coil_current_A": _get(op, "max_coil_current_A"),
        "coils_A": {k: coils.get(k, NAN) for k in ("+y", "+z", "-y", "-z")},
        "op_flux_T": _get(op, "max_flux_density_T"),
        "sensitivity_peak": _get(r, "sensitivity", "peak"),
    }  # fmt: skip


def compute(curves: dict | None = None) -> dict[str, list[dict]]:
    """Every design-point row of the page, computed in one BLAS thread (as the test suite
    and a study's workers compute); ``curves``, if given, receives the levitation
    histories (for ``plot_histories``)."""
    from ambopt.threads import one_blas_thread

    with one_blas_thread():
        ch8 = [ch8_point(p, c) for p in "AB" for c in CH8_READINGS]
        ch8 += [ch8_point("A", c, operation_only=True) for c in CH8_READINGS]
        ch9 = [ch9_point(p, c) for p in "ABC" for c in CH9_READINGS]
        hist, hist_curves = ch9_histories()
    if curves is not None:
        curves.update(hist_curves)
    return {"ch8": ch8, "ch9": ch9, "ch9_histories": hist}


# ---------------------------------------------------------------- levitation histories
# § 9.2.1 on Figs. 83, 87, 91: the upper core's flux and amplifier current during the
# levitations of A, B and C, the instants (ms) at which the text says each saturates
TEXT_INSTANTS = {
    "A": {"current": "about 2.7", "flux": "about 2.7 and 5.4"},
    "B": {"current": "1.2–2.6 and about 5.5", "flux": "5.3–5.7"},
    "C": {"current": "2.3–3", "flux": "about 5.7"},
}
HISTORY_READINGS = ("reference, d_B = 1", "reference")
B_SAT = 2.0  # T, § 9.1.2's flux limit (Table 6's B_sat)


def _intervals(t_ms, mask) -> str:
    """The time ranges (ms) where ``mask`` holds, as text ("–" for none)."""
    out, i, n = [], 0, len(mask)
    while i < n:
        if mask[i]:
            j = i
            while j + 1 < n and mask[j + 1]:
                j += 1
            out.append(f"{t_ms[i]:.2f}" if j == i else f"{t_ms[i]:.2f}–{t_ms[j]:.2f}")
            i = j + 1
        else:
            i += 1
    return "none" if not out else (", ".join(out[:4]) + (" …" if len(out) > 4 else ""))


def ch9_histories() -> tuple[list[dict], dict]:
    """The levitation of A, B and C under the readings of ``HISTORY_READINGS``: the
    upper (+z) core's coil current I_b + i_z (clipped at 0 for the unipolar drive) and
    gap flux density against time, and when they reach the 15 A limit and B_SAT."""
    import numpy as np

    import ambopt
    from ambopt.analysis import transient as T

    rows, curves = [], {}
    for reading in HISTORY_READINGS:
        for p in "ABC":
            ev = evaluator("hemb_opt_3600", {"conventions": CH9_READINGS[reading][0]})
            cfg = ev.config([TABLE10[p][v.name] for v in ev.problem.variables])
            st = T.levitation(ambopt.build_system(cfg))
            res = st.result
            k = res.labels.index("AMB-A.z")
            lim = cfg.bearings[0].control.amplifier_current_limit_A
            coil = np.clip(TABLE10[p]["bias_current"] + res.current[k], 0.0, None)
            flux = res.flux_density[0][1]  # the +z loop's gap
            t = res.time_s * 1e3
            curves[(p, reading)] = (t, coil, flux)
            rows.append({
                "point": p, "reading": reading, "settled": bool(st.summary.get("settled")),
                "settling_time_s": st.summary.get("settling_time_s", NAN),
                "current_saturated_ms": _intervals(t, coil >= lim - 1e-6),
                "flux_saturated_ms": _intervals(t, flux >= B_SAT),
                "peak_flux_T": float(flux.max()), "peak_flux_ms": float(t[flux.argmax()]),
                "inductance_H": float(_coil_inductance(cfg)),
            })  # fmt: skip
    return rows, curves


def _coil_inductance(cfg) -> float:
    """The coil inductance of a design's first bearing, H (the reading's model)."""
    from ambopt.actuators.build import build_actuator

    return build_actuator(cfg.bearings[0], cfg).coil_inductance


def histories_table(rows: list[dict]) -> str:
    out = ["| point | source | coil inductance mH | amplifier current at 15 A, ms | gap flux "
           "≥ 2 T, ms | peak gap flux T (at ms) | settled |",
           "|---|---|---|---|---|---|---|"]  # fmt: skip
    for p in "ABC":
        tx = TEXT_INSTANTS[p]
        out.append(f"| {p} | § 9.2.1 (Fig. {83 + 4 * 'ABC'.index(p)}) | – | {tx['current']} | "
                   f"{tx['flux']} | – | yes |")  # fmt: skip
        for r in rows:
            if r["point"] == p:
                out.append(
                    f"| {p} | {r['reading']} | {r['inductance_H'] * 1e3:.1f} | "
                    f"{r['current_saturated_ms']} | {r['flux_saturated_ms']} | "
                    f"{r['peak_flux_T']:.3f} ({r['peak_flux_ms']:.2f}) | "
                    f"{'yes' if r['settled'] else 'no'} |"
                )
    return "\n".join(out)


def plot_histories(curves: dict, path: Path) -> None:
    """Coil current and gap flux of the upper core against time for A, B, C, with the
    text's saturation instants marked (docs/images/ch9_levitation.png)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    marks = {"A": ([2.7], [2.7, 5.4]), "B": ([(1.2, 2.6), 5.5], [(5.3, 5.7)]),
             "C": ([(2.3, 3.0)], [5.7])}  # fmt: skip
    for col, p in enumerate("ABC"):
        for reading, style in zip(HISTORY_READINGS, ("-", "--"), strict=True):
            t, coil, flux = curves[(p, reading)]
            axes[0, col].plot(t, coil, style, label=reading)
            axes[1, col].plot(t, flux, style, label=reading)
        for row, (ax, ms) in enumerate(zip(axes[:, col], marks[p], strict=True)):
            for m in ms:
                if isinstance(m, tuple):
                    ax.axvspan(*m, color="tab:red", alpha=0.15)
                else:
                    ax.axvline(m, color="tab:red", alpha=0.5)
            ax.axhline((15.0, B_SAT)[row], color="grey", lw=0.8)
        axes[0, col].set_title(f"design {p}: upper core during levitation")
        axes[1, col].set_xlabel("time (ms)")
        axes[1, col].set_xlim(0, 8)
    axes[0, 0].set_ylabel("coil current (A)")
    axes[1, 0].set_ylabel("gap flux density (T)")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle("red: the saturation instants § 9.2.1 gives (Figs. 83, 87, 91)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ---------------------------------------------------------------- tables
def _f(v: float, fmt: str) -> str:
    return "–" if v is None or not math.isfinite(v) else format(v, fmt)


def _pct(v: float, ref: float) -> str:
    return "–" if not math.isfinite(v) else f"{100 * (v / ref - 1):+.0f} %"


def _status(row: dict) -> str:
    return "ok" if row["status"] == "ok" else f"{row['status']}: {row['reason']}"


def ch8_points_table(rows: list[dict]) -> str:
    out = ["| point | source | mass of one actuator kg | loss of one actuator W | vibration mm "
           "| AF | lift margin mm | max I lev / op A | max V lev / op V | max B lev / op T "
           "| evaluation |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for p in "AB":
        t = TABLE8[p]
        out.append(f"| {p} | Table 8 | {t['mass']} | {t['loss']} | {t['vibration_mm']} | "
                   f"{t['af']} | – | – | – | – | – |")  # fmt: skip
        for r in rows:
            if r["point"] != p:
                continue
            src = r["reading"] + (", operation only" if r["operation_only"] else "")
            out.append(
                f"| {p} | {src} | {_f(r['mass_kg'], '.3f')} | "
                f"{_f(r['loss_machine_W'] / 2, '.2f')} | {_f(r['vibration_m'] * 1e3, '.4f')} | "
                f"{_f(r['af'], '.2f')} | {_f(r['lift_margin_m'] * 1e3, '.3f')} | "
                f"{_f(r['lev_current_A'], '.2f')} / {_f(r['op_current_A'], '.2f')} | "
                f"{_f(r['lev_voltage_V'], '.0f')} / {_f(r['op_voltage_V'], '.0f')} | "
                f"{_f(r['lev_flux_T'], '.3f')} / {_f(r['op_flux_T'], '.3f')} | {_status(r)} |"
            )
    return "\n".join(out)


def ch8_losses_table(rows: list[dict]) -> str:
    out = ["| point | source | ohmic | rotor hysteresis | rotor eddy | windage | stator core "
           "| total of one actuator | Table 8 |",
           "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        if r["status"] != "ok":
            continue
        c = r["components_W"]
        hyst = c["rotor_rotational_hysteresis"] + c["rotor_alternating_hysteresis"]
        src = r["reading"] + (", operation only" if r["operation_only"] else "")
        out.append(f"| {r['point']} | {src} | {_f(c['ohmic'], '.2f')} | {_f(hyst, '.2f')} | "
                   f"{_f(c['rotor_eddy'], '.2f')} | {_f(c['windage'], '.3f')} | "
                   f"{_f(c['stator_core'], '.2f')} | {_f(r['loss_machine_W'] / 2, '.2f')} | "
                   f"{TABLE8[r['point']]['loss']} |")  # fmt: skip
    return "\n".join(out)


def ch9_points_table(rows: list[dict]) -> str:
    out = ["| point | source | mass kg | D_max mm | D_max / C_min | lift margin mm "
           "| largest coil current lev / op A | steady coils +z / −z / ±y A | B_max op T "
           "| hot spot °F | sensitivity peak | evaluation |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for p in "ABC":
        t = TABLE11[p]
        pub_coils = "11.2 / 3.5 / 4.0 (Fig. 97)" if p == "A" else "–"
        pub_b = "“about 13 A”" if p == "B" else "–"
        pub_s = "3.7 (Fig. 99)" if p == "A" else "–"
        pub_flux = "“about 1.8 T”" if p == "B" else "–"
        out.append(f"| {p} | Table 11 | {t['mass']} | {t['dmax_mm']} | "
                   f"{t['dmax_mm'] / 0.25:.2f} | – | {pub_b} | {pub_coils} | {pub_flux} | "
                   f"{t['hot_F']} | {pub_s} | – |")  # fmt: skip
        for r in rows:
            if r["point"] != p:
                continue
            c = r["coils_A"]
            out.append(
                f"| {p} | {r['reading']} | {_f(r['mass_kg'], '.2f')} | "
                f"{_f(r['dmax_m'] * 1e3, '.4f')} | {_f(r['excursion_ratio'], '.2f')} | "
                f"{_f(r['lift_margin_m'] * 1e3, '.3f')} | "
                f"{_f(r['lev_coil_current_A'], '.2f')} / {_f(r['op_coil_current_A'], '.2f')} | "
                f"{_f(c['+z'], '.2f')} / {_f(c['-z'], '.2f')} / {_f(c['+y'], '.2f')} | "
                f"{_f(r['op_flux_T'], '.3f')} | {_f(r['hot_spot_F'], '.1f')} | "
                f"{_f(r['sensitivity_peak'], '.2f')} | {_status(r)} |"
            )
    return "\n".join(out)


def ch9_losses_table(rows: list[dict]) -> str:
    out = ["| point | source | ohmic | rotor hysteresis | rotor eddy | windage of one bearing "
           "| windage of two | stator core | total of one actuator | ohmic share "
           "| hysteresis share |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for p in "ABC":
        t = TABLE11[p]
        shares = (f"{FIG95['ohmic']} % (Fig. 95)", f"{FIG95['hysteresis']} % (Fig. 95)") if (
            p == "A") else (f"{100 * t['ohmic'] / t['loss']:.1f} %",
                            f"{100 * t['hysteresis'] / t['loss']:.1f} %")  # fmt: skip
        out.append(f"| {p} | Table 11 | {t['ohmic']} | {t['hysteresis']} | {t['eddy']} | "
                   f"{t['windage']} | {t['windage']} | – | {t['loss']} | {shares[0]} | "
                   f"{shares[1]} |")  # fmt: skip
        for r in rows:
            if r["point"] != p or r["status"] != "ok":
                continue
            c = r["components_W"]
            hyst = c["rotor_rotational_hysteresis"] + c["rotor_alternating_hysteresis"]
            tot = r["loss_machine_W"] / 2
            out.append(
                f"| {p} | {r['reading']} | "
                f"{_f(c['ohmic'], '.1f')} ({_pct(c['ohmic'], t['ohmic'])}) | "
                f"{_f(hyst, '.1f')} ({_pct(hyst, t['hysteresis'])}) | "
                f"{_f(c['rotor_eddy'], '.1f')} ({_pct(c['rotor_eddy'], t['eddy'])}) | "
                f"{_f(c['windage'], '.2f')} ({_pct(c['windage'], t['windage'])}) | "
                f"{_f(2 * c['windage'], '.2f')} ({_pct(2 * c['windage'], t['windage'])}) | "
                f"{_f(c['stator_core'], '.2f')} | {_f(tot, '.1f')} ({_pct(tot, t['loss'])}) | "
                f"{_f(100 * c['ohmic'] / tot, '.1f')} % | {_f(100 * hyst / tot, '.1f')} % |"
            )
    return "\n".join(out)


def studies_table(folder: Path) -> str | None:
    """The converged-study table from the run folders ``folder/<study>`` (None when none
    is there): where each stopped, its archive's hypervolume, the store's feasible and
    failed designs, the front's ranges and how many front designs dominate the published
    points (Table 8's B in the mass–vibration–loss space; Table 11's A, B, C with the
    machine loss, its per-actuator loss doubled)."""
    import sqlite3

    rows = ["| study | stopped | archive hypervolume | feasible | failed | front "
            "| mass kg | vibration mm or static load kN | loss W | front designs dominating |",
            "|---|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    found = False
    for study in STUDIES:
        d = folder / study
        if not (d / "optimization.json").exists():
            continue
        found = True
        js = json.loads((d / "optimization.json").read_text())
        conv = js.get("convergence") or {}
        with sqlite3.connect(d / "evaluations.sqlite") as con:
            feas = con.execute("SELECT count(*) FROM evaluations WHERE cv <= 0").fetchone()[0]
            failed = con.execute("SELECT count(*) FROM evaluations WHERE status = 'failed'"
                                 ).fetchone()[0]  # fmt: skip
        F = [f["objectives"] for f in js["front"]]
        gens = len(js.get("history", []))
        stopped = f"NOT converged after {gens} generations"
        if conv.get("converged"):
            stopped = f"converged at generation {conv['first_generation']}"

        def rng(key: str, scale: float, fmt: str, F=F) -> str:
            v = [f[key] * scale for f in F]
            return f"{min(v):{fmt}}–{max(v):{fmt}}"

        if study.startswith("homb"):
            second = rng("vibration", 1e3, ".4f")
        if study in ("homb_opt_3600", "homb_opt_2stage_3600"):  # Table 8 is at 3600 rpm
            b = TABLE8["B"]
            pub = (b["mass"], b["vibration_mm"], b["loss"])
            dom = sum(_dominates((f["mass"], f["vibration"] * 1e3, f["power_loss"] / 2), pub)
                      for f in F)  # fmt: skip
            doms = f"Table 8's B: {dom}"
        elif study.startswith("homb"):
            doms = "– (Table 8 is at 3600 rpm)"
        else:
            second = rng("static_load", 1e-3, ".2f")
            pts = [(f["mass"], f["static_load"], f["power_loss"]) for f in F]
            doms = ", ".join(f"{p}: {dominating(pts, p)}" for p in "ABC")
        rows.append(f"| `{study}` | {stopped} | {_f(conv.get('hypervolume', NAN), '.4f')} | "
                    f"{feas} | {failed} | {len(F)} | {rng('mass', 1.0, '.2f')} | {second} | "
                    f"{rng('power_loss', 1.0, '.1f')} | {doms} |")  # fmt: skip
    return "\n".join(rows) if found else None


def _front(run_dir: Path) -> list[dict[str, float]] | None:
    """The rows of a run's ``pareto.csv`` as numbers (None when the run is not there)."""
    import csv

    f = run_dir / "pareto.csv"
    if not (run_dir / "optimization.json").exists() or not f.exists():
        return None
    with open(f, newline="") as fh:
        return [{k: float(v) for k, v in r.items() if v not in ("", None)}
                for r in csv.DictReader(fh)]  # fmt: skip


def _dominates(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    """Whether ``a`` dominates ``b``, every entry minimized (negate one to maximize it)."""
    return all(x <= y for x, y in zip(a, b, strict=True)) and a != b


def _dominated_2d(a: list[dict], b: list[dict]) -> int:
    """How many designs of ``a`` some design of ``b`` dominates in mass and vibration
    (Fig. 77's top view)."""
    pa = [(r["mass"], r["vibration"]) for r in a]
    pb = [(r["mass"], r["vibration"]) for r in b]
    return sum(any(_dominates(q, p) for q in pb) for p in pa)


def ch8_trends_table(folder: Path) -> str | None:
    """§ 8.2's trends and Figs. 77–79 from the ch. 8 run folders: each front's minimum
    vibration and lightest design, Spearman's ρ of vibration and loss against mass, and
    at each speed whose two-stage study ran, how many single-controller designs the
    two-stage front dominates in the mass–vibration view and the reverse."""
    from scipy.stats import spearmanr

    rows = ["| study | minimum vibration mm | lightest design kg (its loss W) "
            "| ρ vibration, loss against mass | two-stage front dominates single-controller "
            "designs | single-controller front dominates two-stage designs |",
            "|---|---|---|---|---|---|"]  # fmt: skip
    fronts = {s: _front(folder / s) for s in STUDIES if s.startswith("homb")}
    if not any(fronts.values()):
        return None
    for study, F in fronts.items():
        if not F:
            continue
        light = min(F, key=lambda r: r["mass"])
        m = [r["mass"] for r in F]
        rv = spearmanr(m, [r["vibration"] for r in F]).statistic
        rl = spearmanr(m, [r["power_loss"] for r in F]).statistic
        two = single = "–"
        if "2stage" in study:
            other = fronts.get(study.replace("2stage_", ""))
            if other:
                two = f"{_dominated_2d(other, F)} of {len(other)}"
                single = f"{_dominated_2d(F, other)} of {len(F)}"
        rows.append(f"| `{study}` | {min(r['vibration'] for r in F) * 1e3:.6f} | "
                    f"{light['mass']:.2f} ({light['power_loss']:.1f}) | {rv:+.2f}, {rl:+.2f} | "
                    f"{two} | {single} |")  # fmt: skip
    f72, f90 = fronts.get("homb_opt_7200"), fronts.get("homb_opt_9000")
    if f72 and f90:
        v72 = min(r["vibration"] for r in f72)
        v90 = min(r["vibration"] for r in f90)
        rows.append(f"| 7200 → 9000 rpm | {100 * (v90 / v72 - 1):+.0f} % (reference: about "
                    f"+25 %; U Ω² +30 %) | – | – | – | – |")  # fmt: skip
    return "\n".join(rows)


def ch9_study_table(folder: Path, plot: Path | None = None) -> str | None:
    """§ 9.2.1's final generation and Fig. 94 from the ch. 9 run ``folder/hemb_opt_3600``:
    the feasible and front designs of the population at the reference's generation 120
    and at the run's last, and Spearman's ρ of the front's hot spot against each
    objective (and, with ``plot``, Fig. 94's scatter of it)."""
    import csv

    from scipy.stats import spearmanr

    d = folder / "hemb_opt_3600"
    if not (d / "optimization.json").exists():
        return None
    hist = json.loads((d / "optimization.json").read_text())["history"]
    by_gen = {h["generation"]: h for h in hist}
    with open(d / "pareto.csv", newline="") as f:
        front = list(csv.DictReader(f))
    hot = [float(r["hot_spot"]) for r in front]
    objs = {"mass": ("mass", "kg"), "static_load": ("static load", "N"),
            "power_loss": ("power loss", "W")}  # fmt: skip
    rho = {k: float(spearmanr(hot, [float(r[k]) for r in front]).statistic) for k in objs}
    rows = ["| what | reference | ambopt |", "|---|---|---|"]
    for g, label in ((120, "generation 120"), (hist[-1]["generation"], "the last generation")):
        h = by_gen.get(g)
        if h is not None:
            rows.append(f"| population of {label} ({g}): feasible, on its front | "
                        f"{'40, 30 (§ 9.2.1)' if g == 120 else '–'} | "
                        f"{h['feasible']}, {h['front']} |")  # fmt: skip
    rows.append("| Fig. 94: Spearman ρ of the front's hot spot against mass, static load, "
                "loss | “the static load and the power loss, rather than the actuator mass, "
                f"dominate the hot spot” | {rho['mass']:+.2f}, {rho['static_load']:+.2f}, "
                f"{rho['power_loss']:+.2f} |")  # fmt: skip
    if plot is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharey=True)
        for ax, (k, (name, unit)) in zip(axes, objs.items(), strict=True):
            ax.scatter([float(r[k]) for r in front], [c * 9 / 5 + 32 for c in hot], s=14)
            ax.set_xlabel(f"{name} ({unit})")
            ax.set_title(f"ρ = {rho[k]:+.2f}")
        axes[0].set_ylabel("hot spot (°F)")
        fig.suptitle("hemb_opt_3600, converged front: hot spot against the objectives (Fig. 94)")
        fig.tight_layout()
        fig.savefig(plot, dpi=110)
        plt.close(fig)
    return "\n".join(rows)


STUDIES = ("homb_opt_3600", "homb_opt_7200", "homb_opt_9000", "homb_opt_2stage_3600",
           "homb_opt_2stage_7200", "homb_opt_2stage_9000", "hemb_opt_3600")  # fmt: skip
# § 9.2.2, Fig. 100: NSGA-II against NCGA on the ch. 9 study, at the reference's 40 × 120
ALGORITHM_RUNS = tuple((a, seed) for a in ("nsga2", "ncga") for seed in (1, 2, 3))
ALGORITHM_GENERATIONS = 120


def run_studies(folder: Path, workers: int = 2) -> None:
    """Run the runs of ``ALGORITHM_RUNS`` (``hemb_opt_3600`` for exactly 120
    generations, its ``[termination]`` table removed) into
    ``folder/ch9_algorithms/<algorithm>-<seed>`` and every study of ``STUDIES`` until
    converged into ``folder/<study>``, each with ``ambopt optimize``; a finished run is
    kept and an interrupted one resumed."""
    import subprocess

    def run(problem: Path, out: Path, *extra: str) -> None:
        if (out / "optimization.json").exists():
            return
        cmd = [sys.executable, "-m", "ambopt", "optimize", str(problem), "--out", str(out),
               "--workers", str(workers), *extra]  # fmt: skip
        if (out / "evaluations.sqlite").exists():
            cmd.append("--resume")
        print(" ".join(cmd), flush=True)
        subprocess.run(cmd, check=True)

    text = Path(example_path("hemb_opt_3600")).read_text(encoding="utf-8")
    text = re.sub(r"\n\[termination\]\n(?:[a-z_]+ = [^\n]*\n)*", "\n", text)
    text = text.replace('base = "hemb_opt_base"', f'base = "{example_path("hemb_opt_base")}"')
    prob = folder / "ch9_algorithms" / "hemb_opt_3600_120.toml"
    prob.parent.mkdir(parents=True, exist_ok=True)
    prob.write_text(text, encoding="utf-8")
    for algorithm, seed in ALGORITHM_RUNS:
        run(prob, folder / "ch9_algorithms" / f"{algorithm}-{seed}", "--algorithm", algorithm,
            "--seed", str(seed), "--generations", str(ALGORITHM_GENERATIONS))  # fmt: skip
    for study in STUDIES:
        run(Path(example_path(study)), folder / study)


def algorithms_table(folder: Path, plot: Path | None = None) -> str | None:
    """Fig. 100 from ``folder/ch9_algorithms``: per algorithm, over its seeds, the
    archive's hypervolume at generations 40, 80 and 120 (mean ± sd), each seed's archive
    size and largest static load at 120 (the archive: every feasible non-dominated design
    found), and the final population's front; with ``plot``, the hypervolume against
    generation."""
    import numpy as np

    base = folder / "ch9_algorithms"
    runs: dict[str, list[dict]] = {}
    for algorithm, seed in ALGORITHM_RUNS:
        js = base / f"{algorithm}-{seed}" / "optimization.json"
        if js.exists():
            runs.setdefault(algorithm, []).append(json.loads(js.read_text()) | {"seed": seed})
    if not runs:
        return None
    rows = ["| algorithm | seeds | archive hypervolume at 40 / 80 / 120 (mean ± sd) "
            "| archive designs at 120 | largest static load of each archive kN "
            "| front of the last population |",
            "|---|---|---|---|---|---|"]  # fmt: skip
    for algorithm, rs in runs.items():
        hv = {g: [next(h["archive_hypervolume"] for h in r["history"] if h["generation"] == g)
                  for r in rs] for g in (40, 80, 120)}  # fmt: skip
        size = [r["history"][-1]["archive_front"] for r in rs]
        loads = [max(f["objectives"]["static_load"]
                     for f in archive_designs(base / f"{algorithm}-{r['seed']}"))
                 for r in rs]  # fmt: skip
        cells = " / ".join(f"{np.mean(v):.4f} ± {np.std(v, ddof=1) if len(v) > 1 else 0:.4f}"
                           for v in hv.values())  # fmt: skip
        rows.append(f"| {algorithm} | {', '.join(str(r['seed']) for r in rs)} | {cells} | "
                    f"{', '.join(str(x) for x in size)} | "
                    f"{', '.join(f'{x / 1e3:.2f}' for x in loads)} | "
                    f"{', '.join(str(r['history'][-1]['front']) for r in rs)} |")  # fmt: skip
    if plot is not None:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4))
        for (algorithm, rs), color in zip(runs.items(), ("tab:blue", "tab:orange"),
                                          strict=False):  # fmt: skip
            for k, r in enumerate(rs):
                g = [h["generation"] for h in r["history"]]
                v = [h["archive_hypervolume"] for h in r["history"]]
                ax.plot(g, v, color=color, lw=1, label=algorithm if k == 0 else None)
        ax.set_xlabel("generation")
        ax.set_ylabel("archive hypervolume")
        ax.set_title("hemb_opt_3600, 40 × 120: NSGA-II and NCGA (Fig. 100)")
        ax.legend()
        fig.tight_layout()
        fig.savefig(plot, dpi=110)
        plt.close(fig)
    return "\n".join(rows)


def archive_designs(run_dir: Path) -> list[dict]:
    """Every feasible non-dominated design of a ch. 9 run's store (mass and loss
    minimized, static load maximized), as {"objectives": {...}}."""
    import sqlite3

    with sqlite3.connect(run_dir / "evaluations.sqlite") as con:
        feas = [tuple(json.loads(o)) for (o,) in
                con.execute("SELECT objectives FROM evaluations WHERE cv <= 0")]  # fmt: skip
    keep = [p for p in feas if not any(_dominates(_ch9(q), _ch9(p)) for q in feas)]
    return [{"objectives": {"mass": m, "static_load": s, "power_loss": w}} for m, s, w in keep]


def _ch9(p: tuple[float, float, float]) -> tuple[float, float, float]:
    """(mass, static load, loss) as three minimized values (the load negated)."""
    return (p[0], -p[1], p[2])


def blocks(data: dict[str, list[dict]]) -> dict[str, str]:
    """Every generated block of the page: name → markdown."""
    return {
        "ch8-points": ch8_points_table(data["ch8"]),
        "ch8-losses": ch8_losses_table(data["ch8"]),
        "ch9-points": ch9_points_table(data["ch9"]),
        "ch9-losses": ch9_losses_table(data["ch9"]),
        "ch9-histories": histories_table(data["ch9_histories"]),
    }


_BLOCK = re.compile(
    r"<!-- reproduce:(?P<name>[\w-]+) -->\n(?P<body>.*?)<!-- /reproduce:(?P=name) -->", re.S
)


def page_blocks(text: str) -> dict[str, str]:
    """The generated blocks of a page's text: name → markdown."""
    return {m["name"]: m["body"].rstrip("\n") for m in _BLOCK.finditer(text)}


def replace_blocks(text: str, new: dict[str, str]) -> str:
    """The page's text with each named block replaced (blocks not in ``new`` kept)."""

    def sub(m: re.Match) -> str:
        name = m["name"]
        body = new.get(name, m["body"].rstrip("\n"))
        return f"<!-- reproduce:{name} -->\n{body}\n<!-- /reproduce:{name} -->"

    return _BLOCK.sub(sub, text)


# ---------------------------------------------------------------- a ch. 9 front
def dominating(points: list[tuple[float, float, float]], point: str) -> int:
    """How many (mass kg, load N, machine loss W) points dominate a Table 11 point (its
    per-actuator loss doubled for the whole machine)."""
    t = TABLE11[point]
    pub = _ch9((t["mass"], t["load"], 2 * t["loss"]))
    return sum(_dominates(_ch9(p), pub) for p in points)


def front_report(run_dir: str) -> None:
    """Print the front and archive of a ch. 9 run against Table 11."""
    import csv

    d = Path(run_dir)
    with open(d / "pareto.csv", newline="") as f:
        front = [(float(r["mass"]), float(r["static_load"]), float(r["power_loss"]))
                 for r in csv.DictReader(f)]  # fmt: skip
    archive = [(a["objectives"]["mass"], a["objectives"]["static_load"],
                a["objectives"]["power_loss"]) for a in archive_designs(d)]  # fmt: skip
    for label, pts in (("front", front), ("archive", archive)):
        loads = [p[1] for p in pts]
        masses = [p[0] for p in pts]
        print(f"{label}: {len(pts)} designs, {min(masses):.2f}-{max(masses):.2f} kg, "
              f"{min(loads):.0f}-{max(loads):.0f} N; dominating A {dominating(pts, 'A')}, "
              f"B {dominating(pts, 'B')}, C {dominating(pts, 'C')}")  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--write", action="store_true", help="rewrite the page's blocks")
    mode.add_argument("--check", action="store_true", help="exit 1 if a block differs")
    ap.add_argument("--studies", help="folder of the converged study runs")
    ap.add_argument("--run-studies", action="store_true",
                    help="first run the studies into --studies (hours)")  # fmt: skip
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--front", help="print a ch. 9 run's front against Table 11")
    ap.add_argument("--json", default="out/reproduce/points.json")
    a = ap.parse_args(argv)
    if a.front:
        front_report(a.front)
        return 0
    if a.run_studies:
        if not a.studies:
            ap.error("--run-studies needs --studies FOLDER")
        run_studies(Path(a.studies), a.workers)
    t0 = time.perf_counter()
    curves: dict = {}
    data = compute(curves)
    new = blocks(data)
    if a.studies:
        st = studies_table(Path(a.studies))
        if st is not None:
            new["studies"] = st
        st = ch8_trends_table(Path(a.studies))
        if st is not None:
            new["ch8-trends"] = st
        plot = PAGE.parent / "images" / "ch9_hot_spot.png" if a.write else None
        st = ch9_study_table(Path(a.studies), plot)
        if st is not None:
            new["ch9-study"] = st
        plot = PAGE.parent / "images" / "ch9_algorithms.png" if a.write else None
        st = algorithms_table(Path(a.studies), plot)
        if st is not None:
            new["ch9-algorithms"] = st
    out = Path(a.json)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(data, indent=1, default=str) + "\n")
    text = PAGE.read_text(encoding="utf-8")
    old = page_blocks(text)
    missing = sorted(set(new) - set(old))
    if missing:
        print(f"docs/reproduction.md has no block for {', '.join(missing)}", file=sys.stderr)
        return 1
    if a.check:
        bad = [n for n in new if new[n] != old[n]]
        for n in bad:
            print(f"block {n} differs from the command's output", file=sys.stderr)
        print(f"{len(new) - len(bad)} of {len(new)} blocks agree "
              f"({time.perf_counter() - t0:.0f} s)")  # fmt: skip
        return 1 if bad else 0
    if a.write:
        PAGE.write_text(replace_blocks(text, new), encoding="utf-8")
        plot_histories(curves, PAGE.parent / "images" / "ch9_levitation.png")
        print(f"wrote {len(new)} blocks of {PAGE} ({time.perf_counter() - t0:.0f} s); "
              f"numbers in {out}")  # fmt: skip
        return 0
    for n, body in new.items():
        print(f"## {n}\n{body}\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
