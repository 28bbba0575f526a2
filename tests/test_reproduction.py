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
    ("homb_opt_7200", "overrides", 0.36, "§ 8.3.1: 0.36 kg·mm at 7200 rpm"),
    ("homb_opt_9000", "overrides", 0.3, "§ 8.3.1: 0.3 kg·mm at 9000 rpm"),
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
