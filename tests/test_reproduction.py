"""The reference's own numbers as the shipped examples enter them (issue 12).

Each printed value is quoted with its unit and converted here by hand, independently of
the examples: 1 kg·mm = 1e-3 kg·m.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from ambopt.checks import warnings_of
from ambopt.config import example_path, load_config

KG_MM = 1e-3  # kg·m per kg·mm

# (shipped file, where the amount sits, the reference's printed amount in kg·mm, where printed)
PRINTED_UNBALANCE = [
    ("homb_rotor", "unbalances.0", 1.5, "§ 4.2.2 / § 4.2.4: 1.5 kg·mm"),
    ("flexible_support", "unbalances.0", 1.5, "§ 4.2.2 (the § 5.3 cases use the HOMB rotor)"),
    ("heavy_rotor_hemb", "unbalances.0", 1.5, "§ 9.1.3: 1.5 kg·mm"),
    ("hemb_opt_base", "unbalances.0", 1.5, "§ 9.2.1: 1.5 kg·mm at the centre, 90°"),
    ("homb_opt_base", "unbalances.0", 1.45, "§ 8.3.1: 1.45 kg·mm at 3600 rpm"),
    ("homb_opt_3600", "overrides", 1.45, "§ 8.3.1: 1.45 kg·mm at 3600 rpm"),
    ("homb_opt_2stage_3600", "overrides", 1.45, "§ 8.3.2: as § 8.3.1 at 3600 rpm"),
    ("homb_opt_surrogate_3600", "overrides", 1.45, "§ 8.3.1, the surrogate-assisted search"),
    ("homb_opt_7200", "overrides", 0.36, "§ 8.3.1: 0.36 kg·mm at 7200 rpm"),
    ("homb_opt_9000", "overrides", 0.3, "§ 8.3.1: 0.3 kg·mm at 9000 rpm"),
    ("homb_opt_2stage_7200", "overrides", 0.36, "§ 8.3.2, Fig. 78: as § 8.3.1 at 7200 rpm"),
    ("homb_opt_2stage_9000", "overrides", 0.3, "§ 8.3.2, Fig. 79: as § 8.3.1 at 9000 rpm"),
]


def _amount(name: str, where: str) -> float:
    data = tomllib.loads(Path(example_path(name)).read_text(encoding="utf-8"))
    if where == "overrides":
        return data["overrides"]["unbalances.0.amount_kg_m"]
    return data["unbalances"][0]["amount_kg_m"]


@pytest.mark.parametrize(("name", "where", "kg_mm", "source"), PRINTED_UNBALANCE)
def test_shipped_unbalance_is_the_printed_kg_mm(name, where, kg_mm, source):
    assert _amount(name, where) == pytest.approx(kg_mm * KG_MM, rel=1e-12), source


def test_unbalance_warning_fires_on_the_old_slip_and_not_on_the_shipped_examples():
    cfg = load_config(example_path("homb_rotor"))
    assert cfg.transient.unbalance.speed_rpm == 3600.0
    assert warnings_of(cfg) == []
    slip = load_config(example_path("homb_rotor"), {"unbalances.0.amount_kg_m": 1.5e-6})
    (w,) = warnings_of(slip)
    # G = e Ω = 1.5e-6 / 61.107 · 377.0 m/s = 0.00925 mm/s; force 0.2132 N / 599.3 N
    assert "G0.00925" in w and "0.000356 × the rotor weight" in w
    for name in ("flexible_support", "heavy_rotor_hemb", "hemb_opt_base", "homb_opt_base"):
        assert warnings_of(load_config(example_path(name))) == [], name


def test_validate_prints_the_warning_and_still_exits_0(tmp_path):
    text = Path(example_path("homb_rotor")).read_text(encoding="utf-8")
    bad = tmp_path / "slip.toml"
    bad.write_text(text.replace("amount_kg_m = 1.5e-3", "amount_kg_m = 1.5e-6"), encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "ambopt", "validate", str(bad)], capture_output=True, text=True
    )
    assert run.returncode == 0
    assert "warning: unbalances" in run.stderr and "G0.00925" in run.stderr


# ---------------------------------------------------------------- published actuator masses
def _homb_point(point: str, conventions: str):
    """The actuator of a Table 7 point, built through the ch. 8 problem's variable paths."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    from reproduce import TABLE7

    from ambopt.actuators.build import build_actuator
    from ambopt.optimize.evaluate import Evaluator
    from ambopt.optimize.problem import load_problem

    prob, base = load_problem(example_path("homb_opt_3600"))
    prob = prob.model_copy(update={"overrides": {**prob.overrides, "conventions": conventions}})
    cfg = Evaluator(prob, base).config([TABLE7[point][v.name] for v in prob.variables])
    return build_actuator(cfg.bearings[0], cfg)


@pytest.mark.parametrize(("point", "published_kg"), [("A", 3.81), ("B", 13.3)])
def test_homopolar_masses_of_table8_with_the_reference_conventions(point, published_kg):
    """Table 8: actuator mass 3.81 kg (A), 13.3 kg (B).  With the reference's readings
    (one stator plane, eq. 133 without π, A_c = N η A_w) within 5 % (issue 12); the
    rotor radius under the bearing (0.05 m) is not published."""
    act = _homb_point(point, "reference")
    assert act.mass == pytest.approx(published_kg, rel=0.05)
    # the corrected model adds the second stator plane and the π of the back-iron ring
    g = _homb_point(point, "corrected").geometry
    assert g.stator_mass() == pytest.approx(2 * act.geometry.stator_mass(), rel=0.02)
    assert g.back_iron_mass() == pytest.approx(3.141592653589793 * act.geometry.back_iron_mass())


def _hemb_a(conventions: str):
    from ambopt.actuators.build import build_actuator

    cfg = load_config(example_path("hemb_design_a"), {"conventions": conventions})
    return build_actuator(cfg.bearings[0], cfg)


def test_heteropolar_masses_of_table11_through_the_config():
    """Table 11 point A, 22.1 kg, with the reference's readings within 3 %."""
    assert _hemb_a("reference").mass == pytest.approx(22.1, rel=0.03)


def test_ohmic_loss_of_point_a_with_the_currents_of_fig97():
    """Table 11: ohmic loss 242.0 W at point A; Fig. 97's steady coil currents +z 11.2 A,
    −z 3.5 A, ±y 4.0 A.  Each of the 8 pole coils has N = 179 turns of 1.29 mm wire
    (ρ = 1.68e-8 Ω·m) on a mean turn 2 (l_p + w_p + 2 t_c); a loop is two coils in
    series.  The ohmic loss of one bearing, Σ R_loop i², within 5 % (issue 12)."""
    import math

    act = _hemb_a("reference")
    lp, wp, rp = 0.0021 / 0.0241, 0.0241, 0.0745 + 0.0005
    tc = rp * math.tan(math.pi / 8) - wp / 2
    r_coil = 1.68e-8 * 179 * 2 * (lp + wp + 2 * tc) / (math.pi * 0.00129**2 / 4)
    assert act.coil_resistance == pytest.approx(2 * r_coil, rel=1e-9)  # by hand
    from ambopt.losses import ohmic_loss

    currents = [[11.2], [3.5], [4.0], [4.0]]  # +z, −z, +y, −y loops
    total = float(ohmic_loss(currents, [act.coil_resistance] * 4, "max").sum())
    assert total == pytest.approx(242.0, rel=0.05)


def test_conventions_switch_preset_and_single_settings(tmp_path):
    from ambopt.config import ConfigError
    from ambopt.conventions import CORRECTED, REFERENCE

    path = example_path("homb_rotor")
    assert load_config(path).readings == CORRECTED
    assert load_config(path, {"conventions": "reference"}).readings == REFERENCE
    one = load_config(path, {"conventions": {"amplification_factor": "all_eigenvalues"}})
    assert one.readings.differences(CORRECTED) == {
        "amplification_factor": ("all_eigenvalues", "lateral_modes")
    }
    with pytest.raises(ConfigError, match="conventions"):
        load_config(path, {"conventions": "published"})
    text = Path(path).read_text(encoding="utf-8")
    bad = tmp_path / "bad.toml"
    bad.write_text('conventions = {pole_area = "round"}\n' + text, encoding="utf-8")
    run = subprocess.run(
        [sys.executable, "-m", "ambopt", "validate", str(bad)], capture_output=True, text=True
    )
    assert run.returncode == 2 and "conventions.pole_area" in run.stdout + run.stderr
    assert "Traceback" not in run.stderr


@pytest.fixture(scope="module")
def ch9_reference():
    from ambopt.optimize.evaluate import Evaluator
    from ambopt.optimize.problem import load_problem

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
    from reproduce import CH9_READINGS, TABLE10

    # the reference's readings with the corrected model's Hiperco iron (under eq. 29, the
    # reference's own iron, design B fails zone A: test_reproduction_page.py)
    prob, base = load_problem(example_path("hemb_opt_3600"))
    conv = CH9_READINGS["reference, Hiperco iron"][0]
    prob = prob.model_copy(update={"overrides": {**prob.overrides, "conventions": conv}})
    ev = Evaluator(prob, base)
    return {p: (ev([x[v.name] for v in prob.variables]), x) for p, x in TABLE10.items()}


@pytest.mark.parametrize("point", "ABC")
def test_published_ch9_designs_levitate_and_carry_their_loads(ch9_reference, point):
    """§ 9.2: the Pareto points A, B, C of Table 10, with the reference's readings (and
    the Hiperco iron) on the ch. 9 base, pass every constraint of § 9.1.3: they lift off
    the catchers (eq. 166, gravity only), carry their Table 11 load with the unbalance in
    zone A of ISO 14839-2 (D_max including the static eccentricity below 0.3 of the
    clearance) and stay under 175 °F.  Coils driven unipolar: with I_b − i_c < 0
    allowed, A and C stay on their catchers (docs/reproduction.md, hand calculation)."""
    e, x = ch9_reference[point]
    assert e.status == "ok", e.reason
    r = e.extra["results"]
    assert r["levitation"]["success"] and r["levitation"]["lift_margin_m"] > 0
    op = r["unbalance_transient"]
    assert op["steady_state_reached"] and op["status"] == "ok"
    assert op["max_excursion_ratio"] < 0.3
    assert e.objectives[1] == pytest.approx(x["static_load"])  # the load carried, N


def test_fig97_top_coil_current_of_point_a(ch9_reference):
    """Fig. 97: design A's +z coil carries 11.2 A in steady operation.  It is set by the
    load per bearing ((8251.1 N + W)/2) over the actuator's force per ampere; the rotor
    weight is known to 0.15-0.7 kN only (docs/reproduction.md), ±3.5 % of that load, and
    the iron path is the reference's unstated stator outline: 10 %."""
    op = ch9_reference["A"][0].extra["results"]["unbalance_transient"]
    coils = op["steady_coil_currents_A"]["AMB-A"]
    assert coils["+z"] == pytest.approx(11.2, rel=0.10)
    assert coils["+y"] == pytest.approx(4.0, rel=0.02)  # the bias current: no y load
    # unipolar coils: I_b − i_c < 0 is clipped to 0.  Fig. 97 prints 3.5 A here, which no
    # unipolar drive can carry with +z at 11.2 A and a 4.0 A bias: a consistency check of
    # the drive convention (docs/reproduction.md), not a validation against the figure
    assert coils["-z"] == 0.0


def test_table3_turns_enter_per_pole_coil():
    """Table 3 prints "Number of coil turns N 500" for the C-core loop of eq. 28 (MMF N·I).
    ``turns`` means the turns of one pole coil for every bearing (issue 14), and a C-core
    loop threads its two coils: the shipped heavy rotor holds 250 per coil, and the model's
    loop MMF turns are the printed 500."""
    cfg = load_config(example_path("heavy_rotor_hemb"))
    from ambopt.actuators.build import build_actuator

    for b in cfg.bearings:
        assert b.layout == "c_core" and b.turns == 500 / 2
        act = build_actuator(b, cfg)
        assert act.turns == 500 and act.pole_coil_turns == 250
