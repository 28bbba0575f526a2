"""Convergence and reproducibility of a search (``optimize.convergence``,
``optimize.ranking``).

- Rounding to significant digits against hand-rounded decimals.
- The archive against a brute-force non-dominated filter, and its hypervolume never falls.
- A run on ZDT1 (Zitzler, Deb & Thiele 2000) with ``--until-converged`` stops on the
  criterion before its cap, with the archive's hypervolume within 1 % of the closed-form
  value of the true front f2 = 1 − √f1 up to the reference point (1.1, 1.1):
  ∫₀¹ (1.1 − 1 + √f) df + 0.1 · 1.1 = 0.1 + 2/3 + 0.11 = 0.876667.
- A study run twice, once with every objective and violation perturbed by a relative 1e-11
  (round-off's size), gives the identical front design for design at the default six
  digits; with the rounding off (17 digits) the same perturbation changes the front, so
  the check can fail: ZDT1's f1 is x1 alone, and designs that inherit x1 unchanged tie in
  it exactly, ties that round-off then breaks.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ambopt.optimize.convergence import ParetoArchive, convergence_verdict, relative_change
from ambopt.optimize.evaluate import Evaluation
from ambopt.optimize.problem import load_problem
from ambopt.optimize.ranking import round_significant
from ambopt.optimize.run import make_evaluator, run_optimization, run_settings

ZDT1_HV = 0.1 + 2.0 / 3.0 + 0.11


def test_round_significant_against_hand_rounded_decimals():
    from decimal import ROUND_HALF_EVEN, Decimal

    got = round_significant([123456789.0, -0.000123456789, 2.5e-12, 0.0, 1.0000005, 9.9999996],
                            6)  # fmt: skip
    # the double nearest 1.0000005 lies just below the tie: its exact decimal expansion
    # (Decimal of the double) rounds down
    double = 1.0000005
    exact = Decimal(double).quantize(Decimal("0.00001"), rounding=ROUND_HALF_EVEN)
    want = [123457000.0, -0.000123457, 2.5e-12, 0.0, float(exact), 10.0]
    assert got.tolist() == want
    odd = round_significant([math.nan, math.inf, -math.inf], 4)
    assert math.isnan(odd[0]) and odd[1] == math.inf and odd[2] == -math.inf
    x = np.random.default_rng(0).standard_normal(50) * 1e3
    assert np.array_equal(round_significant(x, 17), x)  # 17 digits: every double as it is
    assert np.all(round_significant(np.abs(x) + 1e-300, 6) > 0)  # a violation stays > 0
    with pytest.raises(ValueError, match="1 to 17"):
        round_significant([1.0], 0)


def test_archive_keeps_the_non_dominated_feasible_points_and_only_grows():
    rng = np.random.default_rng(4)
    arc = ParetoArchive(3)
    allZ, allcv, hv = [], [], []
    for _ in range(12):
        Z = rng.random((25, 3))
        cv = np.where(rng.random(25) < 0.3, rng.random(25), 0.0)
        arc.add(Z, cv)
        allZ.append(Z)
        allcv.append(cv)
        hv.append(arc.hypervolume())
    Z = np.vstack(allZ)[np.concatenate(allcv) <= 0]
    brute = [z for z in Z if not any(np.all(o <= z) and np.any(o < z) for o in Z)]
    assert sorted(map(tuple, arc.Z)) == sorted(map(tuple, brute))
    assert all(b >= a for a, b in itertools.pairwise(hv))
    assert relative_change(hv, 3) == pytest.approx((hv[-1] - hv[-4]) / hv[-1])


def test_verdict_on_a_known_history():
    hv = [0.0, 0.5, 0.8, 0.9, 0.95, 0.9504, 0.9506, 0.9507, 0.9507]
    v = convergence_verdict(hv, 1e-3, 3)
    assert v["converged"] and v["first_generation"] == 8  # 0.9507 vs 0.95: 7.4e-4
    assert v["change"] == pytest.approx((0.9507 - 0.9504) / 0.9507)
    assert not convergence_verdict(hv[:7], 1e-3, 3)["converged"]  # 0.9506 vs 0.9: 5.3 %
    assert convergence_verdict(hv[:3], 1e-3, 3)["change"] is None


def test_until_converged_stops_zdt1_before_its_cap_near_the_true_front(tmp_path):
    p = tmp_path / "z.toml"
    p.write_text('name = "z"\nbase = "analytic:zdt1"\n[algorithm]\npopulation = 40\n'
                 "generations = 1000\nseed = 1\n")  # fmt: skip
    out = tmp_path / "run"
    r = subprocess.run([sys.executable, "-m", "ambopt", "optimize", str(p), "--out", str(out),
                        "--until-converged"], capture_output=True, text=True)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "converged: stopped at generation" in r.stdout
    summary = json.loads((out / "optimization.json").read_text())
    conv, hist = summary["convergence"], summary["history"]
    assert conv["converged"] and conv["stopped_on_convergence"]
    assert len(hist) == conv["first_generation"] < 1000
    assert conv["change"] < 1e-3 <= relative_change([h["archive_hypervolume"]
                                                      for h in hist[:-1]], 20)  # fmt: skip
    assert conv["hypervolume"] == pytest.approx(ZDT1_HV, rel=0.01)
    assert conv["hypervolume"] <= ZDT1_HV  # no front beats the true one
    assert "converged: stopped at generation" in (out / "report.html").read_text()
    # the population may lose designs; the archive never does
    arch = [h["archive_hypervolume"] for h in hist]
    assert all(b >= a for a, b in itertools.pairwise(arch))
    assert all(h["archive_hypervolume"] >= h["hypervolume"] - 1e-12 for h in hist)


def test_a_run_without_a_criterion_says_whether_it_converged(tmp_path):
    p = tmp_path / "z.toml"
    p.write_text('name = "z"\nbase = "analytic:zdt1"\n[algorithm]\npopulation = 20\n'
                 "generations = 80\nseed = 1\n")  # fmt: skip
    prob, base = load_problem(p)
    res = run_optimization(prob, make_evaluator(prob, base), tmp_path / "run")
    assert len(res.history) == 80  # the cap, as before
    assert res.convergence["converged"] is False  # ZDT1 is far from its front at 80
    assert not res.convergence["stopped_on_convergence"]
    assert res.convergence["change"] > 1e-3


def test_termination_is_not_part_of_the_run_settings(tmp_path):
    """A resume may add or change the stopping rule, as it may the generation count:
    the path is the same, only its end differs."""
    a = tmp_path / "a.toml"
    a.write_text('name = "z"\nbase = "analytic:zdt1"\n')
    b = tmp_path / "b.toml"
    b.write_text('name = "z"\nbase = "analytic:zdt1"\n[termination]\ntolerance = 0.01\n'
                 "window = 5\n")  # fmt: skip
    pa, _ = load_problem(a)
    pb, base = load_problem(b)
    ev = make_evaluator(pa, base)
    assert run_settings(pa, ev, "nsga2", 20, 1) == run_settings(pb, ev, "nsga2", 20, 1)
    assert pb.termination.window == 5


class _Perturbed:
    """An evaluator whose objectives and violation carry a relative noise ``rel``, the
    same for a design whenever it is evaluated (seeded by the design's bytes)."""

    def __init__(self, inner, rel: float) -> None:
        self.inner, self.rel = inner, rel

    def __call__(self, x) -> Evaluation:
        e = self.inner(x)
        h = hashlib.sha256(np.asarray(x, dtype=float).tobytes()).digest()
        r = np.random.default_rng(int.from_bytes(h[:8], "little"))
        obj = [v * (1.0 + self.rel * r.standard_normal()) for v in e.objectives]
        cv = e.cv * (1.0 + self.rel * r.standard_normal())
        return Evaluation(e.x, obj, e.constraints, e.violations, cv, e.stage, e.status,
                          e.reason, e.seconds)  # fmt: skip


def _front(tmp: Path, base: str, algo: str, digits: int, rel: float, tag: str) -> np.ndarray:
    p = tmp / f"{tag}.toml"
    p.write_text(f'name = "p"\nbase = "analytic:{base}"\n[algorithm]\nname = "{algo}"\n'
                 "population = 20\ngenerations = 40\nseed = 3\n"
                 f"rank_digits = {digits}\n")  # fmt: skip
    prob, b = load_problem(p)
    res = run_optimization(prob, _Perturbed(make_evaluator(prob, b), rel), tmp / tag)
    return res.X[res.front]


@pytest.mark.parametrize(("base", "algo"), [("zdt1", "nsga2"), ("tnk", "nsga2"),
                                            ("zdt1", "ncga")])  # fmt: skip
def test_round_off_sized_noise_leaves_the_front_identical(tmp_path, base, algo):
    clean = _front(tmp_path, base, algo, 6, 0.0, "a")
    noisy = _front(tmp_path, base, algo, 6, 1e-11, "b")
    assert clean.shape == noisy.shape and np.array_equal(clean, noisy)
    # without the rounding the same noise takes another path: the check has teeth
    raw = _front(tmp_path, base, algo, 17, 0.0, "c")
    raw_noisy = _front(tmp_path, base, algo, 17, 1e-11, "d")
    assert raw.shape != raw_noisy.shape or not np.array_equal(raw, raw_noisy)


def _kernel_run(tmp: Path, kernel: str) -> subprocess.Popen:
    import os

    env = {**os.environ, "OPENBLAS_CORETYPE": kernel}
    out = tmp / kernel
    return subprocess.Popen([sys.executable, "-m", "ambopt", "optimize",
                             "examples/homb_opt_3600.toml", "--out", str(out), "--population",
                             "16", "--generations", "8", "--seed", "3"], env=env,
                            cwd=Path(__file__).parents[1], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)  # fmt: skip


def test_the_ch8_study_takes_the_same_path_on_two_blas_kernels(tmp_path):
    """The ch. 8 study (16 × 8, seed 3) with OpenBLAS's Haswell and Sandybridge kernels:
    the stored values differ in their last digits (the kernels round differently; without
    the rounding, 30 × 40 runs part at generation 4), the designs of every generation are
    the same."""
    import os
    import sqlite3

    probe = "import numpy, threadpoolctl; print([i.get('architecture') for i in " \
            "threadpoolctl.threadpool_info() if i['internal_api'] == 'openblas'])"  # fmt: skip
    for k in ("Haswell", "Sandybridge"):
        got = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True,
                             env={**os.environ, "OPENBLAS_CORETYPE": k}).stdout  # fmt: skip
        if k not in got:
            pytest.skip(f"OpenBLAS does not run its {k} kernel here ({got.strip()})")
    runs = {k: _kernel_run(tmp_path, k) for k in ("Haswell", "Sandybridge")}
    for p in runs.values():
        assert p.wait(timeout=600) == 0, p.stderr.read()
    rows = {}
    for k in runs:
        with sqlite3.connect(tmp_path / k / "evaluations.sqlite") as c:
            rows[k] = {r[0]: r[1:] for r in c.execute(
                "select key, generation, objectives, cv from evaluations")}  # fmt: skip
    a, b = rows["Haswell"], rows["Sandybridge"]
    assert a.keys() == b.keys() and len(a) > 100
    assert all(a[k][0] == b[k][0] for k in a)  # each design in the same generation
    differ = sum(a[k][1:] != b[k][1:] for k in a)
    if differ == 0:
        pytest.skip("the two kernels gave bit-identical values: nothing to show here")
    # the full values are stored: the front's order comes from the rounded ones only
    diffs = [abs(x - y) / max(abs(x), 1e-300)
             for k in a for x, y in zip(json.loads(a[k][1]), json.loads(b[k][1]), strict=True)
             if x is not None and y is not None and x != y]  # fmt: skip
    assert max(diffs, default=0.0) < 1e-6
