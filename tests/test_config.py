"""Config validation: shipped examples, and bad input named by field path and range."""

from __future__ import annotations

import numpy as np
import pytest

import ambopt
from ambopt.config import ConfigError, example_names, example_path, parse_config

from conftest import STEEL


def _base(**over):
    d = {
        "name": "t",
        "materials": {"steel": dict(STEEL)},
        "rotor": {
            "sections": [
                {"length_m": 1.0, "outer_diameter_m": 0.1, "material": "steel", "n_elements": 10}
            ]
        },
        "bearings": [{"name": "A", "node": 2, "kyy_N_per_m": 1e6, "kzz_N_per_m": 1e6}],
    }
    d.update(over)
    return d


def _problems(d):
    with pytest.raises(ConfigError) as exc:
        parse_config(d)
    return "\n".join(exc.value.problems)


@pytest.mark.parametrize("name", example_names())
def test_shipped_examples_validate(name):
    cfg = ambopt.load_config(example_path(name))
    assert cfg.name == name


def test_example_rotors_match_the_reference_numbers():
    homb = ambopt.build_system(ambopt.load_config(example_path("homb_rotor")))
    assert homb.rotor.n_nodes == 23
    assert homb.rotor.length == pytest.approx(1.0, rel=1e-12)
    assert homb.rotor.mass == pytest.approx(61.1, rel=1e-3)
    heavy = ambopt.load_config(example_path("heavy_rotor_hemb"))
    hs = ambopt.build_system(heavy)
    assert hs.rotor.mass == pytest.approx(624.4, rel=1e-4)
    assert hs.rotor.length == pytest.approx(2.0, rel=1e-12)
    assert [b.node for b in heavy.bearings] == [7, 21]
    assert [s.node for s in heavy.sensors] == [6, 20]


def test_unknown_key_named():
    d = _base()
    d["rotor"]["sections"][0]["lenght_m"] = 1.0
    assert "rotor.sections.0.lenght_m: unknown key" in _problems(d)


def test_negative_length_names_field_and_range():
    d = _base()
    d["rotor"]["sections"][0]["length_m"] = -1.0
    msg = _problems(d)
    assert "rotor.sections.0.length_m" in msg and "greater than 0" in msg and "-1.0" in msg


def test_impossible_geometry():
    d = _base()
    d["rotor"]["sections"][0]["inner_diameter_m"] = 0.2
    assert "inner_diameter_m (0.2) must be < outer_diameter_m" in _problems(d)


def test_references_checked():
    d = _base(
        disks=[
            {
                "node": 40,
                "mass_kg": 1.0,
                "polar_inertia_kg_m2": 0.0,
                "transverse_inertia_kg_m2": 0.0,
            }
        ],
        sensors=[{"name": "s", "node": 2, "bearing": "nope"}],
    )
    d["rotor"]["sections"][0]["material"] = "unobtainium"
    msg = _problems(d)
    assert "rotor.sections.0.material: unknown material 'unobtainium'" in msg
    assert "disks.0.node: 40 is out of range 1..11" in msg
    assert "sensors.0.bearing: unknown bearing 'nope'" in msg


def test_material_needs_shear_data():
    d = _base()
    d["materials"]["steel"] = {"density_kg_per_m3": 7850.0, "youngs_modulus_Pa": 2e11}
    assert "give shear_modulus_Pa" in _problems(d)
    d["materials"]["steel"]["shear_modulus_Pa"] = 5e10
    assert "shear_modulus_Pa > youngs_modulus_Pa / 3" in _problems(d)
    # issue 34: E, G and ν given together must agree (E/(2(1 + ν)) = 7.69e10 Pa here)
    d["materials"]["steel"].update(shear_modulus_Pa=9e10, poisson_ratio=0.3)
    assert "disagree: E/(2(1 + ν)) = 7.692e+10 Pa against shear_modulus_Pa = 9e+10" in (
        _problems(d))  # fmt: skip
    d["materials"]["steel"]["shear_modulus_Pa"] = 7.8e10  # 1.4 % off: table rounding
    parse_config(d)


def test_disk_one_way_only():
    d = _base(disks=[{"node": 2, "mass_kg": 1.0, "outer_diameter_m": 0.3}])
    assert "either by inertias or by geometry" in _problems(d)


def test_damping_validation():
    d = _base()
    d["rotor"]["damping"] = {"model": "rayleigh", "pairs": [[0.1, 100.0]]}
    assert "exactly two pairs" in _problems(d)


def test_explicit_node_positions_equal_generated_mesh():
    a = parse_config(_base())
    d = _base()
    del d["rotor"]["sections"][0]["n_elements"]
    d["rotor"]["node_positions_m"] = list(np.linspace(0, 1, 11))
    b = parse_config(d)
    ra, rb = ambopt.build_system(a), ambopt.build_system(b)
    assert abs(ra.K - rb.K).max() <= 1e-9 * abs(ra.K).max()
    d["rotor"]["sections"] = [
        {"length_m": 0.55, "outer_diameter_m": 0.1, "material": "steel"},
        {"length_m": 0.45, "outer_diameter_m": 0.1, "material": "steel"},
    ]
    assert "lacks the end of section 0 at 0.55 m" in _problems(d)
    d["rotor"]["sections"][0]["n_elements"] = 3
    assert "give n_elements although node_positions_m is set" in _problems(d)


def test_overrides():
    cfg = ambopt.load_config(example_path("homb_rotor"), overrides={"operating.speed_rpm": 1234.0})
    assert cfg.operating.speed_rpm == 1234.0
    cfg2 = ambopt.apply_overrides(cfg, {"bearings.1.turns": 50})
    assert cfg2.bearings[1].turns == 50 and cfg.bearings[1].turns != 50
    with pytest.raises(ConfigError) as exc:
        ambopt.apply_overrides(cfg, {"bearings.1.kyy_N_per_m": 1.0})
    assert "bearings.1.kyy_N_per_m: unknown key" in exc.value.report()
    with pytest.raises(ConfigError):
        ambopt.apply_overrides(cfg, {"operating.speed_rpm": -5.0})
    with pytest.raises(ConfigError):
        ambopt.apply_overrides(cfg, {"bearings.9.turns": 1})


def test_malformed_toml(tmp_path):
    p = tmp_path / "bad.toml"
    p.write_text("name = 'x'\n[rotor\n", encoding="utf-8")
    with pytest.raises(ConfigError) as exc:
        ambopt.load_config(p)
    assert "malformed TOML" in exc.value.report()


@pytest.mark.parametrize(
    ("name", "overrides", "field", "says"),
    [
        ("hemb_opt_base", {"catchers.1.name": "CB-A"}, "catchers", "duplicate names"),
        (  # 1e300 rpm had run, diverged, and reported a steady amplitude of 0.0
            "homb_rotor",
            {"operating.speed_rpm": 1e300},
            "operating.speed_rpm",
            "less than or equal to 1000000",
        ),
        (  # divided by zero in analyze before (the rotor's mass)
            "heavy_rotor_hemb",
            {"materials.steel.density_kg_per_m3": 0.0},
            "materials",
            "massless",
        ),
        ("homb_rotor", {"sensors.1.name": "S-A"}, "sensors", "duplicate names"),
        ("homb_rotor", {"bearings.1.node": 5}, "bearings.1.node", "one radial bearing"),
        ("hemb_opt_base", {"catchers.0.clearance_m": 6e-4}, "catchers.0.clearance_m", "air gap"),
        (
            "homb_rotor",
            {"analysis.sensitivity_min_frequency_hz": 3000.0},
            "analysis.sensitivity_min_frequency_hz",
            "below",
        ),
        (
            "hemb_opt_base",
            {"transient.levitation.initial_position_m": [0.0, -1.0]},
            "transient.levitation.initial_position_m",
            "beyond the clearance",
        ),
        (  # issue 34: a second slope steeper than the first, or below vacuum's
            "homb_opt_base",
            {"magnetic_materials.homb_iron.mu2_H_per_m": 1e-3},
            "magnetic_materials.homb_iron",
            "need μ₀ ≤ mu2_H_per_m < mu1_H_per_m",
        ),
        (
            "homb_opt_base",
            {"magnetic_materials.homb_iron.mu2_H_per_m": 1e-7},
            "magnetic_materials.homb_iron",
            "mu2_H_per_m = 1e-07 H/m",
        ),
        (  # issue 34: a NUL was found only when a file was named by it, after the work
            "homb_rotor",
            {"name": "a\x00b"},
            "name",
            "control character (U+0000 at position 2)",
        ),
        ("homb_rotor", {"bearings.0.name": "x" * 300}, "bearings.0.name", "at most 100"),
        (  # issue 34: an IndexError in analyze after a clean validate
            "homb_rotor",
            {"analysis.response_nodes": []},
            "analysis.response_nodes",
            "at least 1 item",
        ),
        (  # issue 34: a 1e-9 m section had ARPACK fail after 90 s
            "homb_rotor",
            {"rotor.sections.0.length_m": 1e-9},
            "rotor.sections.0",
            "are degenerate",
        ),
        (  # issue 34: the rotor lost 90 % of its mass with only a balance warning
            "homb_rotor",
            {"rotor.sections.1.mass_outer_diameter_m": 0.01},
            "rotor.sections.1",
            "mass_outer_diameter_m (0.01) must be at least outer_diameter_m (0.1)",
        ),
        (  # issue 34: iron less permeable than vacuum
            "homb_opt_base",
            {"magnetic_materials.homb_iron": {"model": "linear", "permeability_H_per_m": 1e-7}},
            "magnetic_materials.homb_iron",
            "below μ₀",
        ),
    ],
)
def test_inconsistent_configs_are_refused_by_name(name, overrides, field, says):
    """Issue 13: accepted before, each now refused naming the field and the rule."""
    with pytest.raises(ConfigError) as exc:
        ambopt.load_config(example_path(name), overrides)
    msg = str(exc.value)
    assert field in msg and says in msg, msg


def test_set_paths_shares_untouched_branches_and_leaves_its_input_as_it_is():
    """A design's config is its base with a few paths set: the new tree copies the dicts
    and lists along those paths only, and the base (every optimization's design reads it)
    is never changed; a path below a value is refused as before."""
    import copy

    from ambopt.config.loader import ConfigError, _set_paths

    base = {"a": {"b": [1, {"c": 2}], "d": {"e": 3}}, "f": {"g": None}}
    before = copy.deepcopy(base)
    out = _set_paths(base, {"a.b.1.c": 5, "a.h.i": 6, "a.b.0": 7}, "t")
    assert base == before
    assert out == {"a": {"b": [7, {"c": 5}], "d": {"e": 3}, "h": {"i": 6}}, "f": {"g": None}}
    assert out["a"]["d"] is base["a"]["d"] and out["f"] is base["f"]  # shared, untouched
    assert out["a"] is not base["a"] and out["a"]["b"] is not base["a"]["b"]
    for bad in ("a.d.e.x", "f.g.x", "a.b.9"):
        with pytest.raises(ConfigError, match="no such place"):
            _set_paths(base, {bad: 1}, "t")
    assert base == before
