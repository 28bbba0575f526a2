"""Evaluate the reference's ch. 8 Pareto points A and B (Table 7) in both conventions.

Prints Table 8's objectives and AF beside ambopt's, with every constraint value, as
markdown rows for docs/reproduction.md.  The published points violate the reference's
own magnet-arc condition (eqs. 148-149) and B its coil width (eq. 146), so the study's
geometry stage would stop them; here every stage is run regardless, to show what the
designs do.  Run: ``.venv/bin/python scripts/reproduce_ch8.py``.
"""

from __future__ import annotations

import math

from ambopt.config import example_path
from ambopt.optimize.evaluate import Evaluator
from ambopt.optimize.problem import load_problem

# Table 7 (m, m², turns, gains) and Table 8 (kg, W, mm, –)
TABLE7 = {
    "A": dict(pole_length=0.01, air_gap=0.00033, magnet_thickness=0.005, magnet_length=0.023,
              gap_area=0.00039, magnet_area=0.0014, turns=56, coil_radius=0.081, gp=60.3,
              gd=0.25),
    "B": dict(pole_length=0.028, air_gap=0.00030, magnet_thickness=0.018, magnet_length=0.036,
              gap_area=0.0025, magnet_area=0.0041, turns=43, coil_radius=0.083, gp=27.6,
              gd=0.19),
}  # fmt: skip
TABLE8 = {"A": (3.81, 24.7, 0.0155, 2.43), "B": (13.3, 18.1, 0.0066, 3.62)}


def evaluate(point: str, conventions: str, problem: str = "homb_opt_3600"):
    """The evaluation of a Table 7 point with every stage run (no constraint gates)."""
    prob, base = load_problem(example_path(problem))
    prob = prob.model_copy(
        update={"overrides": {**prob.overrides, "conventions": conventions}, "constraints": []}
    )
    ev = Evaluator(prob, base)
    x = [TABLE7[point][v.name] for v in prob.variables]
    return ev, ev(x)


def main() -> None:
    print("| point | conventions | mass kg | loss W | vibration mm | AF | lift margin mm | "
          "max I A (lev/op) | max V V (lev/op) | max B T (lev/op) | status |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for p in "AB":
        m, loss, vib, af = TABLE8[p]
        print(f"| {p} | Table 8 | {m} | {loss} | {vib} | {af} | – | – | – | – | – |")
        for conv in ("reference", "corrected"):
            _, e = evaluate(p, conv)
            r = e.extra["results"]
            lev, op = r.get("levitation", {}), r.get("unbalance_transient", {})
            mass, vibration, loss_w = e.objectives
            afv = r.get("modal", {}).get("max_amplification_factor", math.nan)
            nan = math.nan

            def pair(key: str, fmt: str, lev=lev, op=op, nan=nan) -> str:
                return f"{lev.get(key, nan):{fmt}} / {op.get(key, nan):{fmt}}"

            print(
                f"| {p} | {conv} | {mass:.3f} | {loss_w:.2f} | {vibration * 1e3:.4f} | "
                f"{afv:.2f} | {lev.get('lift_margin_m', nan) * 1e3:.3f} | "
                f"{pair('max_current_A', '.2f')} | {pair('max_voltage_V', '.0f')} | "
                f"{pair('max_flux_density_T', '.3f')} | {e.status} {e.reason} |"
            )


if __name__ == "__main__":
    main()
