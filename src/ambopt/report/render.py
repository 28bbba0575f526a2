"""Write results.json and render PNG plots and report.html from it.

`render` needs only the saved results dict, so `ambopt report DIR` redraws a
results folder without recomputing anything.
"""

from __future__ import annotations

import html
import json
from pathlib import Path
from typing import Any

from . import plots, plots_power

__all__ = ["read_results", "render", "write_results"]

RESULTS_FILE = "results.json"


def write_results(results: dict[str, Any], out_dir: str | Path) -> Path:
    """Write ``results`` (already JSON-clean) to ``out_dir/results.json``.

    Parameters
    ----------
    results : dict
        The results.json dict, e.g. ``AnalysisResults.to_dict()``; it must hold no NaN or
        infinity (``ValueError`` otherwise).
    out_dir : str or pathlib.Path
        Folder to write into, created if missing.  The file is written to a temporary
        file first and then moved into place.

    Returns
    -------
    pathlib.Path
        The path of results.json.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p = out / RESULTS_FILE
    tmp = p.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(results, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    tmp.replace(p)
    return p


def read_results(out_dir: str | Path) -> dict[str, Any]:
    """Read ``out_dir/results.json``.

    Parameters
    ----------
    out_dir : str or pathlib.Path
        A results folder, as ``write_results`` writes it.

    Returns
    -------
    dict
        The parsed results.json.
    """
    return json.loads((Path(out_dir) / RESULTS_FILE).read_text(encoding="utf-8"))


def render(results: dict[str, Any], out_dir: str | Path) -> list[Path]:
    """Draw every plot the results support and write report.html; return the files.

    Parameters
    ----------
    results : dict
        The results.json dict; each plot is drawn when its section is there.
    out_dir : str or pathlib.Path
        Folder to write into, created if missing; existing files are overwritten.

    Returns
    -------
    list of pathlib.Path
        The PNG files written (rotor_profile.png, mode_shapes.png, one per bearing with a
        force map, ...), then report.html.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files: list[Path] = []
    safe = _file_safe_names([b["name"] for b in results.get("bearings", [])])
    if "geometry" in results:
        fig = plots.rotor_profile_figure(results["geometry"], f"{results['name']}: rotor profile")
        files.append(plots.save_figure(fig, out / "rotor_profile.png"))
    if "mode_shapes" in results and results["mode_shapes"]["modes"]:
        fig = plots.mode_shapes_figure(results["mode_shapes"], len(results["mode_shapes"]["modes"]))
        files.append(plots.save_figure(fig, out / "mode_shapes.png"))
    for b in results.get("bearings", []):
        if b.get("force_map"):
            fig = plots.actuator_figure(b)
            files.append(plots.save_figure(fig, out / f"bearing_{safe[b['name']]}.png"))
    if "eigenvalues" in results:
        fig = plots.eigenvalue_map_figure(results["eigenvalues"], results.get("modal"))
        files.append(plots.save_figure(fig, out / "eigenvalues.png"))
    if "unbalance_response" in results:
        fig = plots.unbalance_figure(results["unbalance_response"])
        files.append(plots.save_figure(fig, out / "unbalance_response.png"))
    if results.get("runout"):
        fig = plots.runout_figure(results["runout"])
        files.append(plots.save_figure(fig, out / "runout.png"))
    if results.get("effective_bearing_coefficients"):
        fig = plots.effective_coefficients_figure(results["effective_bearing_coefficients"])
        files.append(plots.save_figure(fig, out / "effective_coefficients.png"))
    if results.get("support_cases"):
        fig = plots.support_cases_figure(results["support_cases"])
        files.append(plots.save_figure(fig, out / "support_cases.png"))
    if "sensitivity" in results:
        fig = plots.sensitivity_figure(results["sensitivity"])
        files.append(plots.save_figure(fig, out / "sensitivity.png"))
    if "campbell" in results:
        speed = results.get("modal", {}).get("speed_rpm")
        fig = plots.campbell_figure(results["campbell"], speed)
        files.append(plots.save_figure(fig, out / "campbell.png"))
    if results.get("levitation"):
        lev = results["levitation"]
        files.append(plots.save_figure(plots.levitation_figure(lev), out / "levitation.png"))
        fig = plots.transient_channels_figure(lev, "Levitation: actuator channels")
        files.append(plots.save_figure(fig, out / "levitation_channels.png"))
    if results.get("unbalance_transient"):
        ut = results["unbalance_transient"]
        fig = plots.unbalance_transient_figure(ut)
        files.append(plots.save_figure(fig, out / "unbalance_transient.png"))
        fig = plots.transient_channels_figure(ut, "Unbalance transient: actuator channels")
        files.append(plots.save_figure(fig, out / "unbalance_transient_channels.png"))
    if results.get("drop"):
        from . import plots_drop

        fig = plots_drop.drop_figure(results["drop"])
        files.append(plots.save_figure(fig, out / "drop.png"))
    if results.get("waterfall"):
        fig = plots.waterfall_figure(results["waterfall"])
        files.append(plots.save_figure(fig, out / "waterfall.png"))
    if results.get("power_loss_W"):
        fig = plots_power.loss_figure(results["power_loss_W"])
        files.append(plots.save_figure(fig, out / "power_loss.png"))
    for entry in (results.get("thermal") or {}).get("per_bearing", []):
        if entry.get("field"):
            fig = plots_power.temperature_figure(entry)
            name = f"temperature_{safe.get(entry['bearing'], _file_safe(entry['bearing']))}.png"
            files.append(plots.save_figure(fig, out / name))
    page = out / "report.html"
    page.write_text(_html(results, [f.name for f in files]), encoding="utf-8")
    files.append(page)
    return files


def _file_safe(name: str) -> str:
    """A bearing name as part of a file name."""
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)


def _file_safe_names(names: list[str]) -> dict[str, str]:
    """Each name's part of a file name, unique: names that sanitize alike (``A/B`` and
    ``A?B`` both give ``A_B``) get ``_2``, ``_3`` … in their order, so no plot overwrites
    another's (issue 34); the comparison ignores case, for case-insensitive file systems."""
    out: dict[str, str] = {}
    used: set[str] = set()
    for n in names:
        base = _file_safe(n)
        cand, k = base, 1
        while cand.lower() in used:
            k += 1
            cand = f"{base}_{k}"
        used.add(cand.lower())
        out[n] = cand
    return out


def _fmt(v: Any, digits: int = 5) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:.{digits}g}"
    return html.escape(str(v))


def _table(rows: list[list[Any]], head: list[str]) -> str:
    h = "".join(f"<th>{html.escape(c)}</th>" for c in head)
    body = "".join("<tr>" + "".join(f"<td>{_fmt(c)}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def _bearings_table(bearings: list[dict[str, Any]]) -> str:
    rows = [
        [
            b["name"],
            b["node"],
            b["type"],
            b["stiffness_N_per_m"][0][0],
            b["damping_N_s_per_m"][0][0],
            b.get("position_stiffness_N_per_m"),
            b.get("current_stiffness_N_per_A"),
            b.get("bias_flux_density_T"),
            b.get("load_capacity_N"),
            b.get("mass_kg"),
            b.get("coil_resistance_ohm"),
            b.get("coil_inductance_H"),
        ]
        for b in bearings
    ]
    head = [
        "name",
        "node",
        "type",
        "k_yy in K (N/m)",
        "c_yy in C (N·s/m)",
        "position stiffness (N/m)",
        "current stiffness (N/A)",
        "bias B (T)",
        "load capacity (N)",
        "mass (kg)",
        "coil R (Ω)",
        "coil L (H)",
    ]
    parts = [_table(rows, head)]
    for b in bearings:
        if b.get("constraints"):
            crow = [
                [
                    c["name"],
                    c["value"],
                    c["kind"],
                    c["limit"],
                    c["unit"],
                    "ok" if c["satisfied"] else f"violated by {c['violation']:.4g}",
                    c["reference"],
                ]
                for c in b["constraints"]
            ]
            parts.append(f"<h3>{html.escape(b['name'])}: feasibility</h3>")
            parts.append(
                _table(crow, ["condition", "value", "", "limit", "unit", "status", "source"])
            )
    return "".join(parts)


def _html(res: dict[str, Any], images: list[str]) -> str:
    parts = [f"<h1>ambopt analysis: {html.escape(res['name'])}</h1>"]
    rotor = res.get("rotor", {})
    if rotor:
        parts.append("<h2>Rotor</h2>")
        parts.append(_table([[k, v] for k, v in rotor.items()], ["quantity", "value (SI)"]))
    if res.get("bearings"):
        parts.append("<h2>Bearings</h2>")
        parts.append(_bearings_table(res["bearings"]))
    modal = res.get("modal")
    if modal:
        parts.append(
            f"<h2>Modes at {_fmt(modal['speed_rpm'])} rpm</h2><p>stability: "
            f"<b>{html.escape(modal['stability'])}</b>, max real part "
            f"{_fmt(modal['max_real_part_per_s'])} 1/s, max amplification factor "
            f"{_fmt(modal['max_amplification_factor'])}</p>"
        )
        rows = [
            [
                i + 1,
                modal["natural_frequencies_hz"][i],
                modal["damped_natural_frequencies_hz"][i],
                modal["damping_ratios"][i],
                modal["amplification_factors"][i],
                modal["kind"][i],
                modal["whirl"][i],
            ]
            for i in range(len(modal["natural_frequencies_hz"]))
        ]
        parts.append(_table(rows, ["mode", "fn (Hz)", "fd (Hz)", "ζ", "AF", "kind", "whirl"]))
    for key, title in (
        ("levitation", "Levitation"),
        ("unbalance_transient", "Unbalance transient"),
    ):
        sec = res.get(key)
        if sec:
            parts.append(f"<h2>{title}</h2>")
            rows = [[k, v] for k, v in sec.items() if not isinstance(v, dict | list)]
            rows += [[k, v] for k, v in sec.items() if isinstance(v, list) and len(v) <= 8]
            parts.append(_table(rows, ["quantity", "value (SI)"]))
            if isinstance(sec.get("linear"), dict):
                lin = sec["linear"]
                rows = [[k, v] for k, v in lin.items() if not isinstance(v, dict | list)]
                parts.append("<p>linear counterpart:</p>" + _table(rows, ["quantity", "value"]))
    drop = res.get("drop")
    if drop:
        parts.append("<h2>Rotor drop onto the catchers</h2>")
        rows = [[k, v] for k, v in drop.items() if not isinstance(v, dict | list)]
        rows += [[f"energy.{k}", v] for k, v in drop.get("energy", {}).items()
                 if not isinstance(v, dict)]  # fmt: skip
        parts.append(_table(rows, ["quantity", "value (SI)"]))
        cd = drop.get("coast_down")
        if isinstance(cd, dict) and cd.get("reason"):
            verdict = ("covers the whole coast-down" if cd.get("life_complete")
                       else "<b>covers only the part run</b>")  # fmt: skip
            parts.append(f"<p>The drop's life {verdict}: {html.escape(str(cd['reason']))}.</p>")
        keys = ["name", "peak_contact_force_N", "peak_ball_load_N", "max_contact_stress_inner_Pa",
                "max_contact_stress_outer_Pa", "max_orbit_ratio", "race_spin_up_s",
                "slip_energy_J", "drops_to_failure"]  # fmt: skip
        rows = [[c.get(k) for k in keys] + [c["whirl"]["kind"], c["whirl"]["frequency_hz"]]
                for c in drop.get("catchers", [])]  # fmt: skip
        parts.append(_table(rows, [*keys, "whirl", "whirl frequency (Hz)"]))
    pl = res.get("power_loss_W")
    if pl:
        parts.append("<h2>Power loss</h2>")
        comps = ["ohmic", "rotor_rotational_hysteresis", "rotor_alternating_hysteresis",
                 "rotor_eddy", "windage", "stator_core", "total"]  # fmt: skip
        rows = [[c] + [b.get(c) for b in pl.get("per_bearing", [])] + [pl.get(c)] for c in comps]
        head = ["W"] + [b["bearing"] for b in pl.get("per_bearing", [])] + ["system"]
        parts.append(_table(rows, head))
    th = res.get("thermal")
    if th and th.get("per_bearing"):
        parts.append("<h2>Stator temperature</h2>")
        rows = [
            [e["bearing"], e["hot_spot_C"], e["hot_spot_F"], e["hot_spot_region"],
             e["h_free_W_per_m2K"], e["pole_face_h_W_per_m2K"], e["balance_error"]]
            for e in th["per_bearing"]
        ]  # fmt: skip
        head = ["bearing", "hot spot (°C)", "hot spot (°F)", "where", "h free (W/m²K)",
                "h pole face (W/m²K)", "heat balance"]  # fmt: skip
        parts.append(_table(rows, head))
        if "limit_C" in th:
            ok = "within" if th["within_limit"] else "<b>above</b>"
            parts.append(f"<p>hot spot {ok} the limit of {_fmt(th['limit_C'])} °C</p>")
    unb = res.get("unbalance_response")
    if unb:
        parts.append("<h2>Unbalance response</h2>")
        if modal and not modal.get("stable"):
            parts.append(
                "<p><b>The system is not stable at the operating speed: steady "
                "harmonic responses are not reachable there.</b></p>"
            )
        rows = [
            [
                p["node"],
                p["speed_rpm"],
                p["amplitude_m"],
                p["amplification_factor"],
                p["separation_margin_pct"],
                p["required_margin_pct"],
            ]
            for p in unb["peaks"]
        ]
        parts.append(
            _table(
                rows,
                [
                    "node",
                    "critical speed (rpm)",
                    "peak amplitude (m)",
                    "AF (half power)",
                    "separation margin (%)",
                    "API 617 required (%)",
                ],
            )
        )
    cases = res.get("support_cases")
    if cases:
        parts.append("<h2>Support cases</h2>")
        rows = [
            [
                k,
                c["type"],
                c["n_support_states"],
                "yes" if c["stable"] else "NO",
                c["max_real_part_per_s"],
                (c.get("critical_speeds_rpm") or [None])[0],
                c.get("peak_amplitude_m"),
            ]
            for k, c in cases.items()
        ]
        parts.append(
            _table(
                rows,
                [
                    "case",
                    "support",
                    "states",
                    "stable",
                    "max Re λ (1/s)",
                    "first critical (rpm)",
                    "peak amplitude (m)",
                ],
            )
        )
    sens = res.get("sensitivity")
    if sens:
        parts.append(
            f"<h2>Sensitivity (ISO 14839-3) at {_fmt(sens['speed_rpm'])} rpm</h2>"
            f"<p>peak {_fmt(sens['peak'])} ({_fmt(sens['peak_db'])} dB): zone "
            f"<b>{html.escape(sens['zone'])}</b></p>"
        )
        rows = [
            [a["bearing"], a["axis"], a["peak"], a["peak_db"], a["frequency_hz"], a["zone"]]
            for a in sens["axes"]
        ]
        parts.append(_table(rows, ["bearing", "axis", "peak", "dB", "at (Hz)", "zone"]))
    camp = res.get("campbell")
    if camp and camp.get("synchronous_crossings"):
        parts.append("<h2>Synchronous (1X) crossings of the Campbell diagram</h2>")
        rows = [
            [c["speed_rpm"], c["frequency_hz"], c["kind"], c["whirl"]]
            for c in camp["synchronous_crossings"]
        ]
        parts.append(_table(rows, ["speed (rpm)", "frequency (Hz)", "kind", "whirl"]))
    for img in images:
        parts.append(
            f'<figure><img src="{html.escape(img)}" alt="{html.escape(img)}">'
            f"<figcaption>{html.escape(img)}</figcaption></figure>"
        )
    style = (
        "body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222}"
        "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;"
        "padding:3px 8px;font-size:90%;text-align:right}th{background:#eef}"
        "img{max-width:100%}figure{margin:1.5em 0}"
    )
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'>"
        f"<title>ambopt: {html.escape(res['name'])}</title><style>{style}</style></head>"
        f"<body>{''.join(parts)}</body></html>\n"
    )
