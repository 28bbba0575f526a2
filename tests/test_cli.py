"""End to end: the `ambopt` command on the shipped examples and on bad input."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import ambopt
from ambopt.cli import main
from ambopt.config import example_names

CONTRACT_ROTOR = {"mass_kg", "length_m", "n_nodes", "n_dof"}
CONTRACT_MODAL = {
    "speed_rpm",
    "natural_frequencies_hz",
    "damping_ratios",
    "whirl",
    "max_real_part_per_s",
    "stable",
    "max_amplification_factor",
}


def _run(*args):
    return subprocess.run(
        [sys.executable, "-m", "ambopt", *args], capture_output=True, text=True, timeout=300
    )


@pytest.mark.parametrize("name", ["homb_rotor", "heavy_rotor_hemb"])
def test_analyze_examples(tmp_path, name, capsys):
    out = tmp_path / name
    assert main(["analyze", ambopt.example_path(name), "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    assert CONTRACT_ROTOR <= set(res["rotor"]) and CONTRACT_MODAL <= set(res["modal"])
    assert res["rotor"]["n_dof"] == 6 * res["rotor"]["n_nodes"]
    assert res["modal"]["stable"] is True
    assert len(res["modal"]["natural_frequencies_hz"]) == 8
    assert res["campbell"]["synchronous_crossings"]
    for png in ("rotor_profile.png", "mode_shapes.png", "campbell.png", "bearing_AMB-A.png"):
        data = (out / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    html = (out / "report.html").read_text()
    assert "campbell.png" in html and res["name"] in html and "bearing_AMB-A.png" in html
    assert res["bearings"][0]["load_capacity_N"] > 0
    assert "report.html" in capsys.readouterr().out


def test_geometric_design_reports_its_feasibility(tmp_path):
    out = tmp_path / "b"
    assert main(["analyze", ambopt.example_path("homb_design_b"), "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    b = res["bearings"][0]
    assert b["mass_kg"] > 0 and b["coil_resistance_ohm"] > 0 and b["feasible"] is False
    bad = {c["name"] for c in b["constraints"] if not c["satisfied"]}
    assert bad == {"coil_width", "magnet_arc"}
    assert "violated by" in (out / "report.html").read_text()


def test_losses_and_thermal_sections_and_plots(tmp_path):
    """Design A: power_loss_W with every contract key, the thermal section with the hot
    spot in °C and °F against the 175 °F limit, the loss and temperature plots."""
    out = tmp_path / "a"
    assert main(["analyze", ambopt.example_path("hemb_design_a"), "--out", str(out)]) == 0
    res = json.loads((out / "results.json").read_text())
    pl = res["power_loss_W"]
    keys = {"total", "ohmic", "rotor_rotational_hysteresis", "rotor_alternating_hysteresis",
            "rotor_eddy", "windage", "stator_core"}  # fmt: skip
    assert keys <= set(pl) and pl["total"] > 0
    assert pl["per_bearing"][0]["operating_point"] == "static"
    th = res["thermal"]
    assert th["hot_spot_F"] == pytest.approx(th["hot_spot_C"] * 1.8 + 32)
    assert th["within_limit"] is True and th["limit_C"] == pytest.approx(79.44)
    for png in ("power_loss.png", "temperature_AMB-A.png"):
        data = (out / png).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    html = (out / "report.html").read_text()
    assert "Power loss" in html and "Stator temperature" in html


def test_report_rerenders_from_saved_results(tmp_path):
    out = tmp_path / "r"
    assert main(["analyze", ambopt.example_path("homb_rotor"), "--out", str(out)]) == 0
    (out / "campbell.png").unlink()
    (out / "report.html").unlink()
    assert main(["report", str(out)]) == 0
    assert (out / "campbell.png").is_file() and (out / "report.html").is_file()


def test_bad_config_exits_2_naming_the_field(tmp_path):
    text = ambopt.config.example_text("homb_rotor").replace(
        "outer_diameter_m = 0.100", "outer_diameter_m = -0.100"
    )
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    for cmd in ("validate", "analyze"):
        r = _run(cmd, str(bad))
        assert r.returncode == 2, r.stderr
        assert "rotor.sections.1.outer_diameter_m" in r.stderr
        assert "greater than 0" in r.stderr
        assert "Traceback" not in r.stderr


def test_malformed_toml_and_missing_file_exit_2(tmp_path):
    bad = tmp_path / "broken.toml"
    bad.write_text("[rotor\nname=")
    r = _run("validate", str(bad))
    assert r.returncode == 2 and "malformed TOML" in r.stderr and "Traceback" not in r.stderr
    r = _run("analyze", str(tmp_path / "nope.toml"))
    assert r.returncode == 2 and "file not found" in r.stderr
    r = _run("report", str(tmp_path))
    assert r.returncode == 2 and "no results.json" in r.stderr
    r = _run("example", "no_such_example")
    assert r.returncode == 2 and "unknown example" in r.stderr


def test_validate_ok_and_examples(tmp_path, capsys):
    assert main(["example", "--list"]) == 0
    lines = capsys.readouterr().out.splitlines()
    listed = [ln for ln in lines if "optimization problem" not in ln]
    assert listed == example_names() and {"homb_rotor", "heavy_rotor_hemb"} <= set(listed)
    assert any(ln.startswith("homb_opt_3600 ") for ln in lines)
    f = tmp_path / "ex.toml"
    assert main(["example", "heavy_rotor_hemb", "--out", str(f)]) == 0
    assert main(["validate", str(f)]) == 0
    assert "valid" in capsys.readouterr().out


def test_notebook_helpers_accept_result_objects(tmp_path):
    from ambopt.report import plot_campbell, plot_mode_shapes, plot_rotor, save_figure

    cfg = ambopt.load_config(ambopt.example_path("homb_rotor"))
    system = ambopt.build_system(cfg)
    res = ambopt.analyze(cfg)
    figs = [
        plot_rotor(system),
        plot_rotor(res),
        plot_mode_shapes(res.modal, 3),
        plot_campbell(res.campbell, 3600.0),
    ]
    for i, fig in enumerate(figs):
        assert save_figure(fig, tmp_path / f"{i}.png").stat().st_size > 5000
    d = res.to_dict()
    assert d["modal"]["natural_frequencies_hz"] == pytest.approx(
        res.modal.natural_frequencies_hz.tolist()
    )


def test_unbuildable_model_exits_2(tmp_path):
    """Valid keys, impossible model: modal damping on a massless shaft that carries one
    point mass (a singular mass matrix; an all-massless rotor is refused by validation)."""
    text = ambopt.config.example_text("homb_rotor").replace(
        "density_kg_per_m3 = 7850.0", "density_kg_per_m3 = 0.0"
    )
    text += "\n[[point_masses]]\nnode = 12\nmass_kg = 10.0\n"
    bad = tmp_path / "massless.toml"
    bad.write_text(text)
    r = _run("analyze", str(bad), "--out", str(tmp_path / "o"))
    assert r.returncode == 2, r.stderr
    assert "positive-definite mass matrix" in r.stderr and "Traceback" not in r.stderr


def test_output_paths_are_checked_before_any_work(tmp_path, capsys):
    """An --out that is a file is refused before the analysis runs (it was found only when
    writing), and a config name cannot lead the default out/NAME outside out/."""
    f = tmp_path / "taken"
    f.write_text("x")
    assert main(["analyze", ambopt.example_path("homb_rotor"), "--out", str(f)]) == 2
    err = capsys.readouterr()
    assert "exists and is not a folder" in err.err and "analyzing" not in err.out
    text = Path(ambopt.example_path("homb_rotor")).read_text(encoding="utf-8")
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('name = "homb_rotor"', 'name = "../../escape"'))
    assert main(["analyze", str(bad)]) == 2
    assert "cannot be a folder name" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("option", "value", "says"),
    [
        ("--seed", "-1", "argument --seed: -1 is outside 0..4294967295"),
        ("--population", "2", "argument --population: 2 is outside 4..10000"),
        ("--generations", "0", "argument --generations: 0 is outside 1..100000"),
        ("--workers", "x", "argument --workers: 'x' is not an integer"),
    ],
)
def test_optimize_options_are_refused_by_name_before_any_work(tmp_path, option, value, says):
    """Issue 34: ``--seed -1`` had started the run and failed inside it without naming the
    option.  Each bad number is refused by argparse (exit 2) naming its option and range,
    and no run folder is made."""
    out = tmp_path / "run"
    p = subprocess.run([sys.executable, "-m", "ambopt", "optimize",
                        ambopt.example_path("homb_opt_3600"), "--out", str(out), option, value],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert p.returncode == 2 and says in p.stderr, p.stderr
    assert not out.exists()


def test_validate_checks_a_problem_file_as_optimize_does(tmp_path):
    """Issue 34: ``validate`` on a problem file listed nine schema errors of a config.  It
    is recognized and loaded as ``optimize`` loads it (base, paths, keys, expressions),
    without evaluating a design: a shipped problem is valid, a bad key exits 2 naming it."""
    prob = ambopt.example_path("homb_opt_3600")
    p = subprocess.run([sys.executable, "-m", "ambopt", "validate", prob],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert p.returncode == 0 and "valid problem (homb_opt_3600: 10 variables" in p.stdout
    text = Path(prob).read_text(encoding="utf-8")
    base = ambopt.example_path("homb_opt_base")
    text = text.replace('base = "homb_opt_base"', f'base = "{base}"')
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace("power_loss_W.total", "power_loss_W.totl"), encoding="utf-8")
    p = subprocess.run([sys.executable, "-m", "ambopt", "validate", str(bad)],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert p.returncode == 2 and "nearest: power_loss_W.total" in p.stderr, p.stderr
    assert "Traceback" not in p.stderr


def test_plot_file_names_of_bearings_that_sanitize_alike_are_unique():
    """Issue 34: bearings named ``A/B`` and ``A?B`` both became ``bearing_A_B.png`` and one
    plot overwrote the other; the second now gets a suffix, case ignored."""
    from ambopt.report.render import _file_safe_names

    names = _file_safe_names(["A/B", "A?B", "a_b", "AMB-A"])
    assert names == {"A/B": "A_B", "A?B": "A_B_2", "a_b": "a_b_3", "AMB-A": "AMB-A"}


@pytest.mark.skipif(not Path("/proc/self").exists(), reason="needs Linux's /proc")
def test_an_output_folder_that_cannot_be_written_is_refused_before_any_stage(tmp_path, capsys):
    """Issue 34: an --out under /proc (or read-only, or on a full file system) was found
    only after all the work, as an internal error.  A probe file is written first: exit 2
    naming the path, no stage run, and nothing left behind where the probe made folders."""
    assert main(["analyze", ambopt.example_path("homb_rotor"), "--out", "/proc/ambopt/x"]) == 2
    err = capsys.readouterr()
    assert "--out /proc/ambopt/x: cannot be written" in err.err and "analyzing" not in err.out
    ok = tmp_path / "a" / "b"
    from ambopt.cli import _probe

    _probe(ok, "--out")
    assert not (tmp_path / "a").exists()  # the folders the probe made are removed again
