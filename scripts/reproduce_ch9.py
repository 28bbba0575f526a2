"""Evaluate the reference's ch. 9 Pareto points A, B and C (Table 10) in both conventions.

Prints Table 11's objectives and the other published quantities beside ambopt's, as
markdown rows for docs/reproduction.md, with every stage run regardless of the
constraints.  Run: ``.venv/bin/python scripts/reproduce_ch9.py [reference|corrected ...]
[unipolar|bias_plus_control ...]``.  Losses are per actuator, as Table 11 gives them.

``--front RUN_DIR`` instead reads a ``hemb_opt_3600`` run: its front (``pareto.csv``) and
its archive (every feasible non-dominated design of ``evaluations.sqlite``), their static
load range, and how many of each dominate Table 11's A, B and C (mass of one actuator,
static load, loss of the whole machine: Table 11's per-actuator loss doubled).
"""

from __future__ import annotations

import math
import sys

from ambopt.config import example_path
from ambopt.optimize.evaluate import Evaluator
from ambopt.optimize.problem import load_problem

# Table 10 (A, turns per pole, m², m, m, m, m, –, s, N)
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
# Table 11: mass kg, load N, loss W, hot spot °F, D_max mm, ohmic W
TABLE11 = {
    "A": (22.1, 8251.1, 365.8, 127.2, 0.058, 242.0),
    "B": (15.3, 7995.7, 512.1, 114.9, 0.051, 285.5),
    "C": (21.2, 3180.9, 178.4, 101.2, 0.035, 109.0),
}


def evaluate(point: str, conventions: str, problem: str = "hemb_opt_3600", drive: str = ""):
    """The evaluation of a Table 10 point with every stage run (no constraint gates)."""
    prob, base = load_problem(example_path(problem))
    hot = next(c for c in prob.constraints if c.key.startswith("thermal."))
    # constraints that never bind, so that the thermal and sensitivity stages run too
    keep = [
        hot.model_copy(update={"limit": 1e9}),
        hot.model_copy(update={"name": "sens", "key": "sensitivity.peak", "limit": 1e9}),
    ]
    over = {**prob.overrides, "conventions": conventions}
    if drive:
        over["bearings.*.coil_drive"] = drive
    prob = prob.model_copy(update={"overrides": over, "constraints": keep})
    ev = Evaluator(prob, base)
    x = [TABLE10[point][v.name] for v in prob.variables]
    return ev, ev(x)


def dominating(points: list[tuple[float, float, float]], point: str) -> int:
    """How many (mass kg, load N, machine loss W) points dominate a Table 11 point."""
    m, load, loss = TABLE11[point][0], TABLE11[point][1], 2 * TABLE11[point][2]
    return sum(
        a <= m and b >= load and c <= loss and (a < m or b > load or c < loss) for a, b, c in points
    )


def front_report(run_dir: str) -> None:
    """Print the front and archive of a ch. 9 run against Table 11 (module docstring)."""
    import csv
    import json
    import sqlite3
    from pathlib import Path

    d = Path(run_dir)
    with open(d / "pareto.csv", newline="") as f:
        front = [(float(r["mass"]), float(r["static_load"]), float(r["power_loss"]))
                 for r in csv.DictReader(f)]  # fmt: skip
    with sqlite3.connect(d / "evaluations.sqlite") as con:
        feas = [tuple(json.loads(o)) for (o,) in
                con.execute("SELECT objectives FROM evaluations WHERE cv <= 0")]  # fmt: skip
    archive = [p for p in feas if not any(
        q[0] <= p[0] and q[1] >= p[1] and q[2] <= p[2] and q != p for q in feas)]  # fmt: skip
    for label, pts in (("front", front), ("archive", archive)):
        loads = [p[1] for p in pts]
        masses = [p[0] for p in pts]
        print(
            f"{label}: {len(pts)} designs, {min(masses):.2f}-{max(masses):.2f} kg, "
            f"{min(loads):.0f}-{max(loads):.0f} N; dominating A {dominating(pts, 'A')}, "
            f"B {dominating(pts, 'B')}, C {dominating(pts, 'C')}"
        )


def f_of_c(c: float) -> float:
    """°F of °C."""
    return c * 9 / 5 + 32


def main(conventions: list[str], drives: list[str]) -> None:
    print("| point | conventions, coil drive | mass kg | loss W | ohmic W | hot spot °F | "
          "D_max mm | lift margin mm | coil I max A (lev/op) | coils +z/−z/±y A | "
          "B max T (op) | sens. peak | status |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    nan = math.nan
    for p in "ABC":
        m, _load, loss, hot, dmax, ohm = TABLE11[p]
        print(f"| {p} | Table 11 | {m} | {loss} | {ohm} | {hot} | {dmax} | – | – | "
              "11.2 / 3.5 / 4.0 (A) | – | 3.7 (A) | – |")  # fmt: skip
        for conv in conventions:
            for drive in drives:
                _, e = evaluate(p, conv, drive=drive)
                r = e.extra["results"]
                lev, op = r.get("levitation", {}), r.get("unbalance_transient", {})
                pl = r.get("power_loss_W", {})
                th = r.get("thermal", {})
                sens = r.get("sensitivity", {}).get("peak", nan)
                c = op.get("steady_coil_currents_A", {}).get("AMB-A", {})
                coils = [c.get(k, nan) for k in ("+y", "+z", "-y", "-z")]
                # losses per actuator (the two bearings are equal), as Table 11 gives them
                print(
                    f"| {p} | {conv}, {drive} | {e.objectives[0]:.2f} | "
                    f"{pl.get('total', nan) / 2:.1f} | {pl.get('ohmic', nan) / 2:.1f} | "
                    f"{f_of_c(th.get('hot_spot_C', nan)):.1f} | "
                    f"{op.get('max_displacement_m', nan) * 1e3:.4f} | "
                    f"{lev.get('lift_margin_m', nan) * 1e3:.3f} | "
                    f"{lev.get('max_coil_current_A', nan):.2f} / "
                    f"{op.get('max_coil_current_A', nan):.2f} | "
                    f"{coils[1]:.2f} / {coils[3]:.2f} / {coils[0]:.2f} | "
                    f"{op.get('max_flux_density_T', nan):.3f} | {sens:.2f} | "
                    f"{e.status} {e.reason} |"
                )


if __name__ == "__main__":
    args = sys.argv[1:]
    if args[:1] == ["--front"]:
        front_report(args[1])
        sys.exit(0)
    main(
        [a for a in args if a in ("reference", "corrected")] or ["reference", "corrected"],
        [a for a in args if a in ("unipolar", "bias_plus_control")] or ["unipolar"],
    )
