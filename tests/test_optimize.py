"""Optimization (issue 7): NSGA-II and NCGA on ZDT1–3 and TNK, determinism, kill and
resume, a Dask cluster run, failing designs, random designs through the staged
evaluator, the report in headless Chromium."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ambopt
from ambopt.optimize.evaluate import Evaluation, Evaluator
from ambopt.optimize.problem import load_problem
from ambopt.optimize.run import make_evaluator, run_optimization

# ---------------------------------------------------------------- algorithms on benchmarks
# Hypervolumes of the final population (reference point 1.1, 1.1; the true fronts give
# 0.8710 (ZDT1), 0.5377 (ZDT2), 1.3276 (ZDT3)) after 60 individuals x 150 generations,
# mean of seeds 1-3, measured: NSGA-II 0.8515 / 0.5113 / 1.3040, NCGA (sort noise 0.1)
# 0.8421 / 0.5008 / 1.2638; strict NCGA (no noise) 0.7506 / 0.2752 / 1.1154.
THRESHOLD = {"zdt1": 0.83, "zdt2": 0.49, "zdt3": 1.24}


def _hv_runs(name: str, make, seeds=(1, 2, 3), n_gen=150) -> float:
    from pymoo.indicators.hv import HV
    from pymoo.optimize import minimize
    from pymoo.problems import get_problem

    hv = HV(ref_point=np.array([1.1, 1.1]))
    p = get_problem(name)
    return float(np.mean([hv(minimize(p, make(), ("n_gen", n_gen), seed=s).F) for s in seeds]))


@pytest.mark.parametrize("name", ["zdt1", "zdt2", "zdt3"])
def test_nsga2_and_ncga_reach_the_zdt_fronts(name):
    """Both above the stated thresholds; NCGA within 4 % of NSGA-II; the strict NCGA
    sort (no perturbation) loses diversity and ends lower than the perturbed one."""
    from pymoo.algorithms.moo.nsga2 import NSGA2

    from ambopt.optimize.ncga import NCGA

    h_nsga = _hv_runs(name, lambda: NSGA2(pop_size=60))
    h_ncga = _hv_runs(name, lambda: NCGA(pop_size=60, sort_noise=0.1))
    assert h_nsga > THRESHOLD[name]
    assert h_ncga > THRESHOLD[name] * 0.98
    assert h_ncga > 0.96 * h_nsga
    if name == "zdt1":
        h_strict = _hv_runs(name, lambda: NCGA(pop_size=60, sort_noise=0.0))
        assert h_strict < h_ncga - 0.05


def _write(tmp: Path, name: str, base: str, **alg) -> Path:
    lines = [f'name = "{name}"', f'base = "{base}"']
    delay = alg.pop("delay_s", None)
    if delay is not None:
        lines += ["[overrides]", f"delay_s = {delay}"]
    lines.append("[algorithm]")
    lines += [f"{k} = {json.dumps(v)}" for k, v in alg.items()]
    p = tmp / f"{name}.toml"
    p.write_text("\n".join(lines) + "\n")
    return p


@pytest.mark.parametrize("algorithm", ["nsga2", "ncga"])
def test_constrained_tnk_front(tmp_path, algorithm):
    """TNK through the full driver (store, checkpoints): every Pareto design satisfies
    both constraints; the hypervolume (objectives divided by 1.1, reference point 1.1)
    passes 0.53 (measured 0.5524 NSGA-II, 0.5527 NCGA)."""
    prob, base = load_problem(_write(tmp_path, "tnk", "analytic:tnk", population=60,
                                     generations=100, seed=2))  # fmt: skip
    r = run_optimization(prob, make_evaluator(prob, base), tmp_path / algorithm,
                         algorithm=algorithm)  # fmt: skip
    assert r.history[-1]["hypervolume"] > 0.53
    for i in r.front:
        x1, x2 = r.X[i]
        assert x1**2 + x2**2 - 1 - 0.1 * np.cos(16 * np.arctan2(x1, x2)) >= -1e-12
        assert (x1 - 0.5) ** 2 + (x2 - 0.5) ** 2 <= 0.5 + 1e-12


def test_same_seed_same_front_and_other_seed_differs(tmp_path):
    prob, base = load_problem(_write(tmp_path, "z", "analytic:zdt1", population=20,
                                     generations=10))  # fmt: skip
    ev = make_evaluator(prob, base)
    a = run_optimization(prob, ev, tmp_path / "a", seed=5)
    b = run_optimization(prob, ev, tmp_path / "b", seed=5)
    c = run_optimization(prob, ev, tmp_path / "c", seed=6)
    assert np.array_equal(a.X, b.X) and not np.array_equal(a.X, c.X)
    with pytest.raises(FileExistsError):
        run_optimization(prob, ev, tmp_path / "a", seed=5)
    with pytest.raises(ValueError, match="resume"):
        run_optimization(prob, ev, tmp_path / "a", seed=7, resume=True)


def _cli(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "ambopt", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)  # fmt: skip


def _front(out: Path) -> list:
    """Designs and objectives of the front (not the evaluation times)."""
    front = json.loads((out / "optimization.json").read_text())["front"]
    return [(f["x"], f["objectives"]) for f in front]


def test_killed_run_resumes_to_the_same_front(tmp_path):
    """SIGKILL in the middle of a generation (evaluations take 5 ms), then --resume: the
    final front equals that of an uninterrupted run with the same seed, and no finished
    evaluation is computed twice."""
    prob = _write(tmp_path, "zs", "analytic:zdt1", delay_s=0.005, population=16,
                  generations=12, seed=3)  # fmt: skip
    full, cut = tmp_path / "full", tmp_path / "cut"
    p = _cli("optimize", str(prob), "--out", str(full))
    assert p.wait(120) == 0, p.stderr.read()
    p = _cli("optimize", str(prob), "--out", str(cut))
    db = cut / "evaluations.sqlite"
    t0 = time.time()
    while time.time() - t0 < 60:
        time.sleep(0.05)
        if db.exists():
            import sqlite3

            try:
                with sqlite3.connect(str(db)) as con:
                    n = con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
            except sqlite3.OperationalError:
                continue
            if n >= 16 * 5 + 7:  # in the middle of generation 6
                break
    p.send_signal(signal.SIGKILL)
    p.wait(30)
    assert not (cut / "optimization.json").exists()
    import sqlite3

    with sqlite3.connect(str(db)) as con:
        n_before = con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0]
    assert 0 < n_before < 16 * 12
    q = _cli("optimize", str(prob), "--out", str(cut), "--resume")
    _out, err = q.communicate(timeout=120)
    assert q.returncode == 0, err
    assert _front(cut) == _front(full)
    total = json.loads((cut / "optimization.json").read_text())
    assert total["n_computed"] <= 16 * 12 - n_before + 16  # at most one batch redone


def test_dask_local_cluster_gives_the_local_front(tmp_path):
    """A real scheduler and two worker processes on loopback (``--scheduler``) give the
    same front as the inline runner."""
    distributed = pytest.importorskip("distributed")
    prob = _write(tmp_path, "zd", "analytic:zdt2", population=12, generations=6, seed=4)
    local = tmp_path / "local"
    p = _cli("optimize", str(prob), "--out", str(local))
    assert p.wait(120) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:  # fmt: skip
        d = tmp_path / "dask"
        q = _cli("optimize", str(prob), "--out", str(d), "--scheduler", cluster.scheduler_address)
        _out, err = q.communicate(timeout=180)
        assert q.returncode == 0, err
    assert _front(d) == _front(local)


# ---------------------------------------------------------------- rotordynamic problem
@pytest.fixture(scope="module")
def homb_problem():
    prob, base = load_problem(ambopt.example_path("homb_opt_3600"))
    return prob, Evaluator(prob, base)


def test_shipped_problems_load():
    for name in ("homb_opt_3600", "homb_opt_7200", "homb_opt_9000", "homb_opt_2stage_3600",
                 "hemb_opt_3600"):  # fmt: skip
        prob, base = load_problem(ambopt.example_path(name))
        assert base.exists() and prob.n_var in (10, 12)


def test_failing_design_is_infeasible_with_its_reason(homb_problem, tmp_path):
    """An air gap the circuit cannot carry and an evaluator that raises: both are
    recorded as infeasible designs with their reason, and a run with them completes."""
    _prob, ev = homb_problem
    x = [0.04, 5e-4, 0.018, 0.036, 0.002, 0.002, 54, 0.09, 43.387, 0.769]
    good = ev(x)
    assert good.status == "ok" and good.feasible and all(np.isfinite(good.objectives))
    bad = list(x)
    bad[7] = 0.055  # the coil space radius inside the pole tips
    e = ev(bad)
    assert not e.feasible and e.reason and e.status in ("infeasible", "failed")

    class Flaky:
        def __call__(self, xx):
            if xx[0] > 0.05:
                raise RuntimeError("model exploded")
            return Evaluation(list(xx), [xx[0], 1 - xx[0]], {}, {}, 0.0, "x", "ok")

    tprob, _base = load_problem(_write(tmp_path, "f", "analytic:zdt1", population=8,
                                      generations=3))  # fmt: skip
    r = run_optimization(tprob, Flaky(), tmp_path / "flaky")
    from ambopt.optimize.store import Store

    recs = Store(tmp_path / "flaky" / "evaluations.sqlite").all()
    failed = [d for d in recs if d["status"] == "failed"]
    assert failed and all("model exploded" in d["reason"] for d in failed)
    assert len(r.history) == 3


def test_a_transient_that_stops_early_fails_its_stage(homb_problem):
    """A design whose static sag under gravity exceeds its air gap: the unbalance
    transient stops at t = 0 ("closed an air gap"); the design must fail there instead of
    scoring the zero amplitude of an empty record."""
    prob, ev = homb_problem
    # a design the first full study scored as feasible with zero vibration
    x = [0.034575, 0.000669577, 0.026028, 0.079514, 0.002084, 0.003354, 45.788121, 0.092971,
         13.678332, 0.215231]  # fmt: skip
    # the § 8.1 levitation requirement stops it first: its rotor sinks, it never lifts
    e = ev(x)
    assert not e.feasible and e.reason == "levitation: violates levitation"
    assert e.extra["results"]["levitation"]["lift_margin_m"] < -1e-4
    # without that requirement, the unbalance transient must fail its stage
    cons = [c for c in prob.constraints if c.name != "levitation"]
    ev = Evaluator(prob.model_copy(update={"constraints": cons}), ev.base_path)
    e = ev(x)
    assert e.extra["results"]["unbalance_transient"]["status"] == "the rotor closed an air gap"
    assert not e.feasible and "unbalance transient stopped" in e.reason
    assert e.stage == "levitation"
    from ambopt.optimize.evaluate import TransientFailedError, _require_ok

    with pytest.raises(TransientFailedError, match="closed an air gap"):
        _require_ok({"status": "the rotor closed an air gap"}, "unbalance transient")


@settings(
    max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(st.lists(st.floats(0.0, 1.0), min_size=10, max_size=10))
def test_random_designs_never_raise(homb_problem, u):
    prob, ev = homb_problem
    x = [v.lower + ui * (v.upper - v.lower) for v, ui in zip(prob.variables, u, strict=True)]
    e = ev(x)
    assert isinstance(e, Evaluation) and e.cv >= 0
    assert e.status in ("ok", "infeasible", "failed")
    assert e.feasible or e.reason


def test_reduced_stability_equals_the_full_modal_analysis(homb_problem):
    """The stability stage's eigenvalues of the reduced plant against the full closed-loop
    modal analysis: max real part and max AF agree within 1e-4 (measured 2e-6)."""
    _, ev = homb_problem
    for gp, gd, n in ((43.4, 0.77, 54), (20.0, 0.3, 120)):
        x = [0.04, 5e-4, 0.018, 0.036, 0.002, 0.002, n, 0.09, gp, gd]
        got = {}
        for fast in (True, False):
            ev.fast_stability = fast
            got[fast] = ev(x).extra["results"]["modal"]
        ev.fast_stability = True
        for k in ("max_real_part_per_s", "max_amplification_factor"):
            assert got[True][k] == pytest.approx(got[False][k], rel=1e-4)


def test_two_stage_problem_uses_separate_gains(homb_problem):
    prob, base = load_problem(ambopt.example_path("homb_opt_2stage_3600"))
    ev = Evaluator(prob, base)
    assert prob.two_stage and prob.n_var == 12
    x = [0.04, 5e-4, 0.018, 0.036, 0.002, 0.002, 54, 0.09, 43.4, 0.77, 20.0, 0.3]
    lev = ev.config(x, "levitation")
    op = ev.config(x, "operation")
    assert lev.bearings[0].control.proportional == pytest.approx(43.4)
    assert op.bearings[0].control.proportional == pytest.approx(20.0)


# ---------------------------------------------------------------- report in a browser
def _chromium() -> str | None:
    for c in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(c):
            return shutil.which(c)
    return None


def test_report_renders_in_headless_chromium(tmp_path):
    """The run report of a three-objective problem (DTLZ2) opens in headless Chromium
    (software WebGL) and its interactive 3-D front is drawn: plotly's plot and its WebGL
    scene are in the rendered DOM, and a screenshot is not blank."""
    exe = _chromium()
    if exe is None:
        if os.environ.get("AMBOPT_REQUIRE_CHROMIUM"):
            pytest.fail("chromium is required here (scripts/ensure_chromium.sh)")
        pytest.skip("no chromium on this machine")
    prob, base = load_problem(_write(tmp_path, "r", "analytic:dtlz2", population=16,
                                     generations=5))  # fmt: skip
    r = run_optimization(prob, make_evaluator(prob, base), tmp_path / "run")
    from ambopt.report.optimization import write_run

    write_run(r, tmp_path / "run")
    assert len(r.front) > 0
    page = (tmp_path / "run" / "report.html").resolve()
    flags = [exe, "--headless", "--no-sandbox", "--use-angle=swiftshader",
             "--enable-unsafe-swiftshader", "--virtual-time-budget=8000",
             "--window-size=1200,900"]  # fmt: skip
    dom = subprocess.run([*flags, "--dump-dom", page.as_uri()], capture_output=True,
                         text=True, timeout=120).stdout  # fmt: skip
    assert "js-plotly-plot" in dom and "gl-container" in dom
    shot = tmp_path / "shot.png"
    subprocess.run([*flags, f"--screenshot={shot}", page.as_uri()], capture_output=True,
                   timeout=120)  # fmt: skip
    from matplotlib.image import imread

    img = imread(shot)
    assert img.shape[0] > 500 and float(img[..., :3].std()) > 0.02


# ---------------------------------------------------------------- problem files
def test_expressions_are_safe_and_exact():
    from ambopt.optimize.expr import ExpressionError, evaluate, names_in

    assert evaluate("-0.4 * g + sqrt(a) ** 2 / max(1, 2)", {"g": 1e-3, "a": 4.0}) == (
        pytest.approx(-4e-4 + 2.0)
    )
    assert names_in("w * l + pi") == {"w", "l"}
    for bad in ("__import__('os')", "a.real", "[1, 2]", "open('x')", "a if a else 1"):
        with pytest.raises(ExpressionError):
            evaluate(bad, {"a": 1.0})


def test_results_keys_with_wildcards_and_names():
    from ambopt.optimize.problem import lookup

    a = {"name": "A", "constraints": [{"name": "cw", "violation": -1.0}]}
    b = {"name": "B", "constraints": [{"name": "cw", "violation": 2.0}]}
    res = {"bearings": [a, b]}
    assert lookup(res, "bearings.*.constraints.cw.violation") == [-1.0, 2.0]
    assert lookup(res, "bearings.1.name") == ["B"]
    assert lookup(res, "bearings.*.missing") == []


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ('name = "p"\nbase = "homb_opt_base"\ncolour = 1\n', "colour"),
        (
            'name = "p"\nbase = "homb_opt_base"\n[[variables]]\nname = "a"\npaths = ["x"]\n'
            'lower = 2.0\nupper = 1.0\n[[objectives]]\nname = "m"\nkey = "bearings.*.mass_kg"\n'
            "reference = [0, 1]\n",
            "variables.0",
        ),
        (
            'name = "p"\nbase = "homb_opt_base"\n[[variables]]\nname = "a"\npaths = ["x"]\n'
            'lower = 0.0\nupper = 1.0\n[[objectives]]\nname = "m"\nkey = "nowhere.x"\n'
            "reference = [0, 1]\n",
            "objectives.0.key",
        ),
        (
            'name = "p"\nbase = "no_such_base"\n[[variables]]\nname = "a"\npaths = ["x"]\n'
            'lower = 0.0\nupper = 1.0\n[[objectives]]\nname = "m"\nkey = "variables.a"\n'
            "reference = [0, 1]\n",
            "base",
        ),
        ("name = [\n", "malformed TOML"),
        (  # a NaN limit would silently disable the constraint
            'name = "p"\nbase = "homb_opt_base"\n[[variables]]\nname = "a"\npaths = ["x"]\n'
            'lower = 0.0\nupper = 1.0\n[[objectives]]\nname = "m"\nkey = "variables.a"\n'
            'reference = [0, 1]\n[[constraints]]\nname = "c"\nkey = "variables.a"\n'
            "limit = nan\n",
            "constraints.0.limit",
        ),
        (
            'name = "p"\nbase = "homb_opt_base"\n[[variables]]\nname = "a"\npaths = ["x"]\n'
            'lower = 0.0\nupper = 1.0\n[[objectives]]\nname = "m"\nkey = "variables.a"\n'
            "reference = [0, nan]\n",
            "objectives.0.reference",
        ),
    ],
)
def test_bad_problem_files_exit_2_naming_the_field(tmp_path, text, field):
    f = tmp_path / "p.toml"
    f.write_text(text)
    cmd = [sys.executable, "-m", "ambopt", "optimize", str(f), "--out", str(tmp_path / "o")]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and field in p.stderr and "Traceback" not in p.stderr


def test_workers_0_is_refused(tmp_path):
    """--workers 0 used to mean 1 silently."""
    cmd = [sys.executable, "-m", "ambopt", "optimize", ambopt.example_path("homb_opt_3600"),
           "--out", str(tmp_path / "o"), "--workers", "0"]  # fmt: skip
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "--workers must be >= 1" in p.stderr
    assert "Traceback" not in p.stderr and not (tmp_path / "o").exists()


def test_inline_run_stores_each_design_before_the_next_and_resumes(tmp_path):
    """With --workers 1 a kill in the middle of a generation keeps every design finished
    before it (they were lost with the whole generation), and the resumed run computes
    exactly the designs that were not stored and ends on the same front."""
    from ambopt.optimize.store import Store

    prob, base = load_problem(_write(tmp_path, "z", "analytic:zdt1", population=20,
                                     generations=3))  # fmt: skip
    ev = make_evaluator(prob, base)
    calls = {"n": 0}

    def killed_at_27(x):
        calls["n"] += 1
        if calls["n"] == 27:  # the 7th design of the second generation
            raise KeyboardInterrupt
        return ev(x)

    with pytest.raises(KeyboardInterrupt):
        run_optimization(prob, killed_at_27, tmp_path / "r", seed=3)
    store = Store(tmp_path / "r" / "evaluations.sqlite")
    assert store.count() == 26
    store.close()
    r = run_optimization(prob, ev, tmp_path / "r", seed=3, resume=True)
    ref = run_optimization(prob, ev, tmp_path / "ref", seed=3)
    assert r.n_computed == ref.n_computed - 26
    assert np.array_equal(r.X, ref.X)
