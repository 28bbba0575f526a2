"""Surrogate-assisted search (``optimize.surrogate``): its parts against closed forms and
independent implementations, the loop against NSGA-II on ZDT1 and TNK, and a killed run's
resume."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from ambopt.optimize.problem import load_problem
from ambopt.optimize.run import make_evaluator, run_optimization
from ambopt.optimize.surrogate import (
    Kriging,
    hypervolume_of,
    latin_hypercube,
    select_infill,
)


def _write(tmp: Path, title: str, base: str, surrogate: dict | None = None, **alg) -> Path:
    lines = [f'name = "{title}"', f'base = "{base}"']
    delay = alg.pop("delay_s", None)
    if delay is not None:
        lines += ["[overrides]", f"delay_s = {delay}"]
    lines.append("[algorithm]")
    lines += [f"{k} = {json.dumps(v)}" for k, v in alg.items()]
    if surrogate:
        lines.append("[algorithm.surrogate]")
        lines += [f"{k} = {json.dumps(v)}" for k, v in surrogate.items()]
    p = tmp / f"{title}.toml"
    p.write_text("\n".join(lines) + "\n")
    return p


def test_latin_hypercube_fills_every_stratum_once():
    """Each variable's range cut in n equal strata holds exactly one design; the same seed
    gives the same sample."""
    lo, hi = np.array([0.0, -2.0, 10.0]), np.array([1.0, 2.0, 30.0])
    X = latin_hypercube(16, lo, hi, seed=5)
    for j in range(3):
        strata = np.floor((X[:, j] - lo[j]) / (hi[j] - lo[j]) * 16).astype(int)
        assert sorted(strata) == list(range(16))
    np.testing.assert_array_equal(X, latin_hypercube(16, lo, hi, seed=5))


def test_hypervolume_of_matches_pymoo():
    """The exact 2-D sweep equals pymoo's hypervolume on random fronts (to 1e-12), and a
    point beyond the reference adds nothing."""
    from pymoo.indicators.hv import HV

    rng = np.random.default_rng(0)
    for _ in range(20):
        P = rng.random((rng.integers(1, 30), 2)) * 1.2
        inside = P[np.all(P < 1.1, axis=1)]
        ref = HV(ref_point=np.full(2, 1.1))(inside) if len(inside) else 0.0
        assert hypervolume_of(P) == pytest.approx(ref, abs=1e-12)
    assert hypervolume_of(np.array([[0.5, 0.5], [1.2, 0.0]])) == pytest.approx(0.36)


def test_kriging_interpolates_and_knows_its_uncertainty():
    """On a smooth 2-D function the model reproduces its 30 training values to 1e-3 of the
    range, predicts 200 unseen points to 3 % of the range, and its standard deviation is
    smallest at the data and largest away from them."""
    rng = np.random.default_rng(1)
    U = latin_hypercube(30, np.zeros(2), np.ones(2), seed=1)

    def f(U):
        return np.sin(3 * U[:, 0]) + 2 * U[:, 1] ** 2 + U[:, 0] * U[:, 1]

    m = Kriging(2, seed=0).fit(U, f(U))
    span = np.ptp(f(U))
    assert np.max(np.abs(m.predict(U) - f(U))) < 1e-3 * span
    V = rng.random((200, 2))
    assert np.max(np.abs(m.predict(V) - f(V))) < 3e-2 * span
    _, s_at = m.predict(U, std=True)
    _, s_far = m.predict(np.array([[1.6, 1.6]]), std=True)
    assert s_at.max() < s_far[0]


def test_select_infill_prefers_the_largest_improvement_and_then_uncertainty():
    """With a front {(0, 1), (1, 0)}: a candidate predicted at (0.4, 0.4) improves the
    hypervolume most and is taken first; a dominated one is never taken while another
    improves; ineligible ones never; with nothing left to improve, the most uncertain."""
    front = np.array([[0.0, 1.0], [1.0, 0.0]])
    mean = np.array([[0.4, 0.4], [0.8, 0.8], [0.2, 0.2], [0.5, 0.5]])
    std = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.0], [0.3, 0.3]])
    eligible = np.array([True, True, False, True])
    pick = select_infill(mean, std, eligible, front, q=3, kappa=0.0)
    assert pick[0] == 0 and 2 not in pick
    # after (0.4, 0.4) joins the front, (0.5, 0.5) and (0.8, 0.8) improve nothing: the
    # uncertain one comes next
    assert pick[1] == 3
    # with κ = 1 the optimism counts: two candidates predicted alike, the uncertain one
    # (optimistic point (0.3, 0.3)) improves more than the certain one (0.45, 0.45)
    mean2 = np.array([[0.45, 0.45], [0.45, 0.45]])
    std2 = np.array([[0.0, 0.0], [0.15, 0.15]])
    assert select_infill(mean2, std2, np.ones(2, bool), front, q=1, kappa=1.0) == [1]
    assert select_infill(mean2, std2, np.ones(2, bool), front, q=1, kappa=0.0) == [0]


def test_select_infill_weighs_feasibility_and_spreads_a_batch():
    """Front {(0, 1), (1, 0)}.  Gains by hand (reference point 1.1): (0.3, 0.3) adds
    0.49 − 0 = 0.49 of area below the front's corner (0.7 × 0.7), (0.4, 0.4) 0.36.  Weighed
    by a probability of feasibility 0.5 against 1, (0.4, 0.4) wins (0.36 > 0.245).  Two
    candidates 0.01 apart in the unit cube, predicted at (0.2, 0.2) (gain 0.64) and
    (0.25, 0.19) (0.6075; after the first joins, 0.75 × 0.01 = 0.0075), and a far one at
    (0.9, 0.195) (after the first, 0.1 × 0.005 = 0.0005): without an exclusion radius the
    batch takes the neighbour second, with one of 0.05 the far one."""
    front = np.array([[0.0, 1.0], [1.0, 0.0]])
    mean = np.array([[0.3, 0.3], [0.4, 0.4]])
    std = np.zeros((2, 2))
    ok = np.ones(2, bool)
    assert select_infill(mean, std, ok, front, q=1, kappa=0.0) == [0]
    assert select_infill(mean, std, ok, front, q=1, kappa=0.0,
                         weight=np.array([0.5, 1.0])) == [1]  # fmt: skip
    mean3 = np.array([[0.2, 0.2], [0.25, 0.19], [0.9, 0.195]])
    U = np.array([[0.5, 0.5], [0.51, 0.5], [0.9, 0.1]])
    close = select_infill(mean3, np.zeros((3, 2)), np.ones(3, bool), front, q=2, kappa=0.0)
    assert close == [0, 1]  # without spreading, the neighbour improves most next
    spread = select_infill(mean3, np.zeros((3, 2)), np.ones(3, bool), front, q=2, kappa=0.0,
                           U=U, min_distance=0.05)  # fmt: skip
    assert spread == [0, 2]


class _Settings:
    def __init__(self, **kw):
        self.evaluations, self.initial, self.batch = 40, None, 5
        self.inner_generations, self.kappa, self.max_train = 10, 1.0, 200
        self.__dict__.update(kw)


def test_a_tiny_all_feasible_start_does_not_stop_the_loop():
    """A budget of 4 on an unconstrained problem: a start of 3 designs (fewer than the 3
    an objective model needs once one is missing, no violation to model) and then a fresh
    sample instead of a model; the loop spends its budget."""
    from ambopt.optimize.surrogate import surrogate_search

    def evaluate(X):
        return np.column_stack([X[:, 0], 1 - X[:, 0] + X[:, 1]]), np.zeros(len(X))

    arc = surrogate_search(np.zeros(2), np.ones(2), 2, evaluate,
                           _Settings(evaluations=4, batch=2), population=8, seed=0)  # fmt: skip
    assert len(arc.X) == 4


def test_a_failed_worker_does_not_wreck_the_violation_model():
    """One design of the start carries the driver's CV = 1e6 of a worker that raised,
    the others a staged violation 2·max(x₀ − 0.5, 0) in [0, 1]: with the violation capped
    for the model, at least 80 % of the infill designs are feasible (x₀ ≤ 0.5)."""
    from ambopt.optimize.surrogate import surrogate_search

    calls = {"n": 0}

    def evaluate(X):
        Z = np.column_stack([X[:, 1], 1 - X[:, 1] + X[:, 0] ** 2])
        cv = 2 * np.maximum(X[:, 0] - 0.5, 0.0)
        if calls["n"] == 0:
            cv[3] = 1e6
        calls["n"] += 1
        return Z, cv

    arc = surrogate_search(np.zeros(2), np.ones(2), 2, evaluate,
                           _Settings(evaluations=60, initial=20), population=20,
                           seed=1)  # fmt: skip
    infill = arc.X[20:]
    assert len(infill) == 40 and np.mean(infill[:, 0] <= 0.5) >= 0.8


def _hv_nsga2_zdt1(tmp: Path) -> float:
    prob, base = load_problem(_write(tmp, "zn", "analytic:zdt1", population=60,
                                     generations=150, seed=1))  # fmt: skip
    r = run_optimization(prob, make_evaluator(prob, base), tmp / "nsga2")
    return r.history[-1]["hypervolume"]


def test_surrogate_reaches_95_percent_of_nsga2_on_zdt1_with_a_tenth_of_its_evaluations(
    tmp_path,
):
    """ZDT1 (30 variables): NSGA-II 60 × 150 (9000 evaluations) reaches a hypervolume of
    0.851 (seed 1; reference point 1.1); the surrogate loop with a budget of 300 true
    evaluations, a thirtieth, passes 95 % of it (measured: 0.863 at 300, 95 % first
    passed at 210).  Every stored evaluation is one of the budget."""
    hv_ga = _hv_nsga2_zdt1(tmp_path)
    prob, base = load_problem(_write(tmp_path, "zs", "analytic:zdt1", {"evaluations": 300,
                                     "batch": 20}, name="surrogate", population=60,
                                     generations=150, seed=1))  # fmt: skip
    r = run_optimization(prob, make_evaluator(prob, base), tmp_path / "sur")
    assert r.n_computed == 300 and len(r.X) == 300
    assert r.history[-1]["hypervolume"] >= 0.95 * hv_ga
    # the start: 11 d − 1 = 329 capped at half the budget; then batches of 20
    counts = [h["evaluations"] for h in r.history]
    assert counts == [150, 170, 190, 210, 230, 250, 270, 290, 300]


def test_surrogate_on_tnk_keeps_its_constraints_true(tmp_path):
    """TNK: the constraints are cheap and evaluated truly inside the inner search; with 150
    true evaluations the front satisfies both and reaches 95 % of NSGA-II's 60 × 100
    hypervolume (0.552)."""
    prob, base = load_problem(_write(tmp_path, "ts", "analytic:tnk", {"evaluations": 150,
                                     "batch": 10, "initial": 40}, name="surrogate",
                                     population=40, generations=100, seed=2))  # fmt: skip
    r = run_optimization(prob, make_evaluator(prob, base), tmp_path / "tnk")
    assert r.history[-1]["hypervolume"] > 0.95 * 0.552
    for i in r.front:
        assert r.evaluations[i].feasible


def _cli(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "ambopt", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)  # fmt: skip


def _count(db: Path) -> int:
    import sqlite3

    with sqlite3.connect(str(db)) as con:
        return int(con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])


def _front(out: Path) -> list:
    front = json.loads((out / "optimization.json").read_text())["front"]
    return [(f["x"], f["objectives"]) for f in front]


def test_a_killed_surrogate_run_resumes_to_the_same_front(tmp_path):
    """SIGKILL in the middle of a surrogate run (after the design of experiments, inside
    the infill iterations), then --resume: the resumed run replays the stored evaluations,
    refits the same models and ends on the uninterrupted run's front; no stored evaluation
    is computed again."""
    prob = _write(tmp_path, "zk", "analytic:zdt1", {"evaluations": 80, "initial": 30,
                  "batch": 10, "inner_generations": 20}, name="surrogate", population=20,
                  generations=40, seed=4, delay_s=0.02)  # fmt: skip
    full = tmp_path / "full"
    p = _cli("optimize", str(prob), "--out", str(full))
    assert p.wait(300) == 0, p.stderr.read()
    cut = tmp_path / "cut"

    def default_sigint():
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    q = _cli("optimize", str(prob), "--out", str(cut), preexec_fn=default_sigint)
    db = cut / "evaluations.sqlite"
    t0 = time.time()
    while time.time() - t0 < 200:
        time.sleep(0.02)
        try:
            if db.exists() and _count(db) >= 55:
                break
        except Exception:
            continue
    q.send_signal(signal.SIGKILL)
    q.communicate(timeout=30)
    n_before = _count(db)
    assert 55 <= n_before < 80
    r = _cli("optimize", str(prob), "--out", str(cut), "--resume")
    _out, err = r.communicate(timeout=300)
    assert r.returncode == 0, err
    assert _front(cut) == _front(full)
    resumed = json.loads((cut / "optimization.json").read_text())["n_computed"]
    assert n_before + resumed == 80


def test_no_true_evaluation_violates_a_closed_form_constraint(tmp_path):
    """TNK's two constraints are closed-form (the evaluator's cheap constraints): the
    screened start, the inner search and the filled batches keep every true evaluation
    inside them, where an unscreened Latin hypercube of the box has about half its designs
    outside (checked here, so the test can fail)."""
    from ambopt.optimize.testproblems import AnalyticEvaluator

    prob, base = load_problem(_write(tmp_path, "tc", "analytic:tnk", {"evaluations": 80,
                                     "batch": 10, "initial": 30}, name="surrogate",
                                     population=30, generations=100, seed=4))  # fmt: skip
    ev = make_evaluator(prob, base)
    r = run_optimization(prob, ev, tmp_path / "tnk")
    import sqlite3

    with sqlite3.connect(tmp_path / "tnk" / "evaluations.sqlite") as con:
        X = np.array([json.loads(x) for (x,) in con.execute("SELECT x FROM evaluations")])
    assert len(X) == 80 == r.n_computed
    assert np.all(AnalyticEvaluator("tnk").cheap_constraints(X) <= 0)
    lhs = latin_hypercube(30, np.full(2, 1e-12), np.full(2, np.pi), 4)
    assert np.mean(np.any(ev.cheap_constraints(lhs) > 0, axis=1)) > 0.3


def test_the_rotordynamic_cheap_constraints_are_the_geometry_stage_verdict():
    """The ch. 8 study's closed-form constraints (the actuators' coil, magnet and size
    limits) say of 40 random designs exactly what the geometry stage of the full
    evaluation says (about one in twenty-five of the box passes)."""
    from ambopt.threads import one_blas_thread

    prob, base = load_problem("examples/homb_opt_3600.toml")
    ev = make_evaluator(prob, base)
    assert {c.name for c in ev.cheap_specs()} == {"coil_length", "coil_width", "magnet_arc",
                                                  "outer_diameter", "actuator_length"}  # fmt: skip
    lo = np.array([v.lower for v in prob.variables])
    hi = np.array([v.upper for v in prob.variables])
    X = lo + np.random.default_rng(2).random((300, lo.size)) * (hi - lo)
    ok = np.all(ev.cheap_constraints(X) <= 0, axis=1)
    assert 3 <= ok.sum() <= 60
    pick = np.concatenate([np.flatnonzero(ok)[:10], np.flatnonzero(~ok)[:30]])
    with one_blas_thread():
        for i in pick:
            e = ev(list(X[i]))
            passed_geometry = e.stage != "" or e.status == "ok"
            assert passed_geometry == ok[i], (i, e.reason)


def test_no_feasible_design_by_half_the_budget_changes_the_strategy():
    """Nothing is ever feasible (CV = 1 + |x₀ − 0.37| + ½ |x₁ − 0.61|): at half the budget
    the loop says so and spends the rest on a genetic search of true evaluations, which
    lowers the least violation further."""
    from ambopt.optimize.surrogate import surrogate_search

    notes = []

    at_note = []

    def on_iteration(it, arc, note=""):
        if note:
            notes.append((len(arc.U), note))
            at_note.append(float(arc.cv[: len(arc.U) - 20].min()))  # before its first batch

    def evaluate(X):  # never feasible; least violating at the interior point x = (0.37, 0.61)
        return (np.column_stack([X[:, 1], 1 - X[:, 1]]),
                1.0 + np.abs(X[:, 0] - 0.37) + 0.5 * np.abs(X[:, 1] - 0.61))  # fmt: skip

    arc = surrogate_search(np.zeros(3), np.ones(3), 2, evaluate,
                           _Settings(evaluations=200, initial=20, batch=10), population=20,
                           seed=3, on_iteration=on_iteration)  # fmt: skip
    assert len(notes) == 1 and "no feasible design" in notes[0][1]
    assert 120 <= notes[0][0] < 130  # the first generation of the search after half
    assert len(arc.U) == 200
    assert arc.cv.min() < at_note[0]  # the genetic search went on improving


def test_a_kernel_matrix_that_is_not_positive_definite_gets_a_larger_diagonal(monkeypatch):
    """The ch. 8 loop once stopped on scikit-learn's "not returning a positive definite
    matrix" (designs 2 % apart at a short length scale): a fit that meets it is tried
    again with a larger diagonal (``JITTER``), and a fit that works is the same fit."""
    from sklearn.gaussian_process import GaussianProcessRegressor

    from ambopt.optimize import surrogate

    U = latin_hypercube(20, np.zeros(2), np.ones(2), 0)
    y = np.sin(3 * U[:, 0]) + U[:, 1]
    plain = Kriging(2, 0).fit(U, y)
    real_fit = GaussianProcessRegressor.fit
    tried = []

    def fit(self, X, Y):
        tried.append(self.alpha)
        if self.alpha < 1e-7:
            raise np.linalg.LinAlgError("not returning a positive definite matrix")
        return real_fit(self, X, Y)

    monkeypatch.setattr(GaussianProcessRegressor, "fit", fit)
    k = Kriging(2, 0).fit(U, y)
    assert tried[:3] == [1e-10, 1e-8, 1e-6] and k.gp.alpha == 1e-6
    assert np.allclose(k.predict(U), plain.predict(U), atol=1e-3 * np.ptp(y))
    assert surrogate.JITTER[0] == 1e-10  # scikit-learn's default: a working fit unchanged
