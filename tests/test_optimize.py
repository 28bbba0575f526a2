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
from ambopt.optimize.problem import ConstraintSpec, load_problem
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


def _count(db: Path) -> int:
    import sqlite3

    with sqlite3.connect(str(db)) as con:
        return int(con.execute("SELECT COUNT(*) FROM evaluations").fetchone()[0])


def _statuses(db: Path) -> set:
    import sqlite3

    with sqlite3.connect(str(db)) as con:
        return {r[0] for r in con.execute("SELECT DISTINCT status FROM evaluations")}


@pytest.fixture(scope="module")
def zdt_run(tmp_path_factory):
    """An uninterrupted seeded ZDT1 run (16 × 12, evaluations of 10 ms) to compare with."""
    tmp = tmp_path_factory.mktemp("zdt_run")
    prob = _write(tmp, "zs", "analytic:zdt1", delay_s=0.01, population=16, generations=12,
                  seed=3)  # fmt: skip
    full = tmp / "full"
    p = _cli("optimize", str(prob), "--out", str(full))
    assert p.wait(120) == 0, p.stderr.read()
    return prob, full, json.loads((full / "optimization.json").read_text())["n_computed"]


def _run_until(prob: Path, out: Path, n: int, *extra: str):
    """Start a run and return it once its store holds at least ``n`` evaluations.  The
    run gets the default SIGINT disposition: a test suite started in the background (by
    a non-interactive shell) ignores SIGINT, and its children would inherit that."""

    def default_sigint():
        signal.signal(signal.SIGINT, signal.SIG_DFL)

    p = _cli("optimize", str(prob), "--out", str(out), *extra, preexec_fn=default_sigint)
    db = out / "evaluations.sqlite"
    t0 = time.time()
    while time.time() - t0 < 90:
        time.sleep(0.02)
        try:
            if db.exists() and _count(db) >= n:
                return p
        except Exception:  # the file being created
            continue
    p.kill()
    raise AssertionError(f"the run did not reach {n} evaluations")


@pytest.mark.parametrize("sig", ["SIGKILL", "SIGINT", "SIGTERM"])
@pytest.mark.parametrize("workers", ["1", "2"])
def test_killed_or_interrupted_run_resumes_exactly(zdt_run, tmp_path, sig, workers):
    """A signal at a seeded random point of a run (1 or 2 worker processes), then
    --resume: the final front equals the uninterrupted run's, and no finished evaluation
    is computed twice: the evaluations stored before the signal plus those the resume
    computes are exactly those of the uninterrupted run.  SIGINT and SIGTERM stop the run
    within a second (exit 130 / 143, saying where to resume); no worker outlives its
    driver, a SIGKILLed one included."""
    prob, full, n_full = zdt_run
    rng = np.random.default_rng([ord(c) for c in sig + workers])
    at = int(rng.integers(10, n_full - 20))
    cut = tmp_path / "cut"
    p = _run_until(prob, cut, at, "--workers", workers)
    kids = subprocess.run(["pgrep", "-P", str(p.pid)], capture_output=True, text=True).stdout
    t0 = time.time()
    p.send_signal(getattr(signal, sig))
    _out, err = p.communicate(timeout=30)
    stopped_in = time.time() - t0
    if sig != "SIGKILL":
        assert p.returncode == {"SIGINT": 130, "SIGTERM": 143}[sig], err
        assert stopped_in < 1.0 and "--resume" in err and "Traceback" not in err
    time.sleep(0.7)  # a worker watches its parent every 0.5 s
    alive = [k for k in kids.split() if Path(f"/proc/{k}").exists()
             and "zombie" not in Path(f"/proc/{k}/status").read_text().lower()]  # fmt: skip
    assert not alive, f"workers outlived the driver: {alive}"
    n_before = _count(cut / "evaluations.sqlite")
    assert at <= n_before < n_full
    q = _cli("optimize", str(prob), "--out", str(cut), "--resume", "--workers", workers)
    _out, err = q.communicate(timeout=120)
    assert q.returncode == 0, err
    assert _front(cut) == _front(full)
    resumed = json.loads((cut / "optimization.json").read_text())["n_computed"]
    assert n_before + resumed == n_full


def test_a_worker_killed_mid_run_is_replaced_and_its_design_retried(zdt_run, tmp_path):
    """SIGKILL to one worker process breaks the pool: the pool is renewed and the designs
    in flight are submitted again, never stored as failed designs; the run ends on the
    uninterrupted front."""
    prob, full, _n = zdt_run
    out = tmp_path / "w"
    p = _run_until(prob, out, 40, "--workers", "2")
    ps = subprocess.run(["ps", "-o", "pid=,args=", "--ppid", str(p.pid)], capture_output=True,
                        text=True).stdout  # fmt: skip
    workers = [ln.split()[0] for ln in ps.splitlines() if "resource_tracker" not in ln]
    assert workers
    os.kill(int(workers[0]), signal.SIGKILL)
    _out, err = p.communicate(timeout=120)
    assert p.returncode == 0, err
    assert _front(out) == _front(full)
    assert _statuses(out / "evaluations.sqlite") <= {"ok", "infeasible"}


def test_an_executor_that_keeps_failing_stops_the_run_keeping_what_finished(tmp_path):
    """A design whose executor fails three times ends the run (ExecutorFailedError) instead
    of being scored; the designs finished before it are stored, and a resume with a
    healthy executor finishes the run on the front of an uninterrupted one."""
    from concurrent.futures import Executor, Future
    from concurrent.futures.process import BrokenProcessPool

    from ambopt.optimize.run import ExecutorFailedError
    from ambopt.optimize.store import Store

    prob, base = load_problem(_write(tmp_path, "z", "analytic:zdt1", population=12,
                                     generations=3))  # fmt: skip
    ev = make_evaluator(prob, base)

    class Breaking(Executor):
        def __init__(self, fail_after: int) -> None:
            self.n, self.fail_after, self.renewed = 0, fail_after, 0

        def submit(self, fn, /, *args, **kwargs):
            f: Future = Future()
            self.n += 1
            if self.n > self.fail_after and args[0] == self.victim:
                f.set_exception(BrokenProcessPool("a worker died"))
            else:
                f.set_result(fn(*args, **kwargs))
            return f

    ex = Breaking(15)
    ex.victim = None

    def renew():
        ex.renewed += 1
        return ex

    # the victim: the 16th design the run computes (found from an uninterrupted run)
    ref = run_optimization(prob, ev, tmp_path / "ref", seed=3)
    order = [d["x"] for d in Store(tmp_path / "ref" / "evaluations.sqlite").all()]
    ex.victim = order[15]
    with pytest.raises(ExecutorFailedError, match="failed 3 times"):
        run_optimization(prob, ev, tmp_path / "r", ex, seed=3, renew=renew)
    assert ex.renewed == 2
    # stored: generation 1 and every design of generation 2 but the victim
    first_two = [d for d in Store(tmp_path / "ref" / "evaluations.sqlite").all()
                 if d["generation"] <= 2]  # fmt: skip
    store = Store(tmp_path / "r" / "evaluations.sqlite")
    kept = store.all()
    store.close()
    assert len(kept) == len(first_two) - 1 and ex.victim not in [d["x"] for d in kept]
    assert all(d["status"] != "failed" for d in kept)
    r = run_optimization(prob, ev, tmp_path / "r", seed=3, resume=True)
    assert r.n_computed == ref.n_computed - len(kept)
    assert np.array_equal(r.X, ref.X)


def test_a_store_in_use_damaged_or_emptied_is_refused_and_left_untouched(zdt_run, tmp_path):
    """A second run on a store in use; a truncated, zeroed, emptied or foreign file: each
    exits 2 naming the file, with no traceback, and the file keeps its bytes."""
    from ambopt.optimize.store import Store

    prob, full, _n = zdt_run
    held = tmp_path / "held"
    shutil.copytree(full, held)
    lock = Store(held / "evaluations.sqlite", lock=True)
    try:
        p = _cli("optimize", str(prob), "--out", str(held), "--resume")
        _out, err = p.communicate(timeout=60)
        assert p.returncode == 2 and "in use by another run" in err and "Traceback" not in err
    finally:
        lock.close()
    hashed = tmp_path / "run#1?%"  # characters an SQLite URI must escape
    shutil.copytree(full, hashed)
    p = _cli("optimize", str(prob), "--out", str(hashed), "--resume")
    _out, err = p.communicate(timeout=60)
    assert p.returncode == 0, err
    assert sorted(x.name for x in tmp_path.iterdir() if x.name.startswith("run")) == [hashed.name]
    good = (full / "evaluations.sqlite").read_bytes()
    bad = {"truncated": good[: len(good) // 3], "zeroed": bytes(len(good)), "emptied": b"",
           "foreign": b"not a database at all\n" * 100}  # fmt: skip
    for name, data in bad.items():
        d = tmp_path / name
        d.mkdir()
        (d / "evaluations.sqlite").write_bytes(data)
        p = _cli("optimize", str(prob), "--out", str(d), "--resume")
        _out, err = p.communicate(timeout=60)
        assert p.returncode == 2, (name, err)
        assert "evaluations.sqlite" in err and "Traceback" not in err, (name, err)
        assert (d / "evaluations.sqlite").read_bytes() == data, name
    # issue 34: a record whose bytes were flipped (the file itself intact) exited 1 with a
    # raw decoding error; it is a damaged store, named, exit 2, and left as it is
    import sqlite3

    for name, damage in (("record", "UPDATE evaluations SET record = substr(record, 1, 10) "
                                    "|| '@@' || substr(record, 13) WHERE rowid = 1"),
                         ("text", "UPDATE evaluations SET record = CAST(X'80FF7B' AS TEXT) "
                                  "WHERE rowid = 2")):  # fmt: skip
        d = tmp_path / f"flipped_{name}"
        shutil.copytree(full, d)
        with sqlite3.connect(d / "evaluations.sqlite") as con:
            con.execute(damage)
        data = (d / "evaluations.sqlite").read_bytes()
        p = _cli("optimize", str(prob), "--out", str(d), "--resume")
        _out, err = p.communicate(timeout=60)
        assert p.returncode == 2 and "damaged (" in err and "Traceback" not in err, (name, err)
        assert (d / "evaluations.sqlite").read_bytes() == data, name


def test_a_resume_after_editing_the_base_config_is_refused(tmp_path):
    """The stored settings hold the SHA-256 of the base config's content: after a value
    of the base changes, --resume exits 2 naming it (and any other setting that
    differs); a comment added to the base changes nothing and the resume goes on."""
    for name in ("homb_opt_3600", "homb_opt_base"):
        shutil.copy(ambopt.example_path(name), tmp_path / f"{name}.toml")
    prob, base = tmp_path / "homb_opt_3600.toml", tmp_path / "homb_opt_base.toml"
    out = tmp_path / "o"
    args = ("optimize", str(prob), "--out", str(out), "--population", "4", "--generations", "1")
    p = _cli(*args)
    assert p.wait(300) == 0, p.stderr.read()
    base.write_text(base.read_text() + "\n# a comment only\n")
    p = _cli(*args, "--resume")
    _out, err = p.communicate(timeout=300)
    assert p.returncode == 0, err
    text = base.read_text()
    assert "density_kg_per_m3 = 7850.0" in text
    base.write_text(text.replace("density_kg_per_m3 = 7850.0", "density_kg_per_m3 = 7800.0", 1))
    p = _cli(*args, "--resume", "--seed", "9")
    _out, err = p.communicate(timeout=300)
    assert p.returncode == 2 and "Traceback" not in err
    assert "base_config_sha256" in err and "seed (stored 1, now 9)" in err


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


def test_a_cluster_whose_workers_run_other_versions_is_refused():
    """``--scheduler`` compares ambopt, the numerical libraries and Dask's transport on
    every worker with this process: equal versions pass; a worker with another ambopt or
    numpy (here: this process pretends to run others) is refused, naming the package, the
    worker and both versions."""
    distributed = pytest.importorskip("distributed")
    from ambopt.cli import UsageError, check_cluster_versions

    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=1,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:  # fmt: skip
        check_cluster_versions(client)
        addr = next(iter(client.scheduler_info()["workers"]))
        with pytest.raises(UsageError) as err:
            check_cluster_versions(client, here={"ambopt": "9.9.9", "numpy": "1.0",
                                                 "python": "3.11"})  # fmt: skip
    msg = str(err.value)
    assert f"ambopt {ambopt.__version__} on worker {addr} (here 9.9.9)" in msg
    assert "numpy" in msg and "(here 1.0)" in msg and "python" not in msg


class _FirstTryLosesItsConnection:
    """An evaluator whose first attempt at every third design fails as a lost Dask
    connection would (markers in a folder: shared however the task is pickled)."""

    def __init__(self, inner, folder: Path) -> None:
        self.inner, self.folder = inner, folder

    def __call__(self, x):
        from distributed.comm.core import CommClosedError

        from ambopt.optimize.store import design_key

        key = design_key(np.asarray(x, dtype=float))
        mark = self.folder / key
        if int(key, 16) % 3 == 0 and not mark.exists():
            mark.write_text("lost")
            raise CommClosedError("connection to the worker lost")
        return self.inner(x)


def test_dask_resubmits_a_design_whose_connection_was_lost(tmp_path):
    """With impure tasks a resubmitted design is a new Dask task (with Dask's default
    pure=True the executor handed back the same failed future, so a retry never ran): the
    run ends on the front of an uninterrupted one, nothing stored as failed."""
    distributed = pytest.importorskip("distributed")
    from ambopt.optimize.store import Store

    prob, base = load_problem(_write(tmp_path, "z", "analytic:zdt1", population=8,
                                     generations=3))  # fmt: skip
    ev = make_evaluator(prob, base)
    (tmp_path / "marks").mkdir()
    flaky = _FirstTryLosesItsConnection(ev, tmp_path / "marks")
    with distributed.LocalCluster(n_workers=1, processes=False, threads_per_worker=2,
                                  dashboard_address=None) as cluster:  # fmt: skip
        with distributed.Client(cluster) as client:
            r = run_optimization(prob, flaky, tmp_path / "d", client.get_executor(pure=False),
                                 seed=3)  # fmt: skip
    assert any((tmp_path / "marks").iterdir())  # some designs did lose their first try
    ref = run_optimization(prob, ev, tmp_path / "ref", seed=3)
    assert np.array_equal(r.X, ref.X)
    recs = Store(tmp_path / "d" / "evaluations.sqlite").all()
    assert all(d["status"] != "failed" for d in recs)


def test_a_lost_dask_worker_is_not_a_design(zdt_run, tmp_path):
    """SIGKILL to one of two Dask worker processes mid-run: the scheduler reruns its tasks
    elsewhere (or the driver resubmits them after a KilledWorker); the run ends on the
    uninterrupted front with no design stored as failed."""
    distributed = pytest.importorskip("distributed")
    prob, full, _n = zdt_run
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster:  # fmt: skip
        with distributed.Client(cluster) as client:
            pids = list(client.run(os.getpid).values())
        out = tmp_path / "dask"
        p = _run_until(prob, out, 40, "--scheduler", cluster.scheduler_address)
        os.kill(pids[0], signal.SIGKILL)
        _out, err = p.communicate(timeout=180)
        assert p.returncode == 0, err
    assert _front(out) == _front(full)
    assert _statuses(out / "evaluations.sqlite") <= {"ok", "infeasible"}


# ---------------------------------------------------------------- rotordynamic problem
@pytest.fixture(scope="module")
def homb_problem():
    prob, base = load_problem(ambopt.example_path("homb_opt_3600"))
    return prob, Evaluator(prob, base)


def test_shipped_problems_load():
    for name in ("homb_opt_3600", "homb_opt_7200", "homb_opt_9000", "homb_opt_2stage_3600",
                 "homb_opt_2stage_7200", "homb_opt_2stage_9000", "hemb_opt_3600",
                 "homb_opt_surrogate_3600"):  # fmt: skip
        prob, base = load_problem(ambopt.example_path(name))
        assert base.exists() and prob.n_var in (10, 12)


def test_every_shipped_problem_loads_from_where_ambopt_example_writes_it(tmp_path):
    """The README's workflow: ``ambopt example NAME --out my_study.toml`` in any folder,
    then ``ambopt optimize my_study.toml``.  The problem's ``base = "homb_opt_base"``
    names a shipped example that is not next to the copy; it must resolve to the
    shipped one (it ended in an AttributeError, issue 34).  Every shipped problem loads
    from such a copy, and one runs a generation end to end through the CLI."""
    from ambopt.config.examples import problem_names

    names = problem_names()
    assert "homb_opt_3600" in names and "hemb_opt_3600" in names
    for name in names:
        out = tmp_path / f"{name}_copy.toml"
        run = subprocess.run([sys.executable, "-m", "ambopt", "example", name, "--out",
                              str(out)], capture_output=True, text=True, cwd=tmp_path)  # fmt: skip
        assert run.returncode == 0, run.stderr
        _prob, base = load_problem(out)
        assert base.exists() and base.parent != tmp_path, name
    run = subprocess.run([sys.executable, "-m", "ambopt", "optimize", "homb_opt_3600_copy.toml",
                          "--population", "4", "--generations", "1", "--out", "run"],
                         capture_output=True, text=True, cwd=tmp_path, timeout=600)  # fmt: skip
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    assert (tmp_path / "run" / "optimization.json").exists()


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
    assert e.stage == "levitation" and e.status == "failed"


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
    """The stability stage (the eigenvalues of the full lateral loop, which the reduction's
    check solves) against the full closed-loop modal analysis on every DOF (the modal
    stage) of the same designs: max real part and max AF agree within 1e-7, the round-off
    of the y and z planes' nearly double eigenvalues (about √ε; measured 4e-9 and 2e-9 with
    the half-order complex eigenvalues of the isotropic loop, 7e-9 and 2e-9 before).
    Before issue 15's last change the stage solved the reduced plant, within 1e-4."""
    prob, ev = homb_problem
    both = [*prob.constraints,
            *(ConstraintSpec(name=f"modal_{k}", key=f"modal.{k}", limit=1e12)
              for k in ("max_real_part_per_s", "max_amplification_factor"))]  # fmt: skip
    ev = Evaluator(prob.model_copy(update={"constraints": both}), ev.base_path)
    assert "modal" in ev.stages and "stability" in ev.stages
    for gp, gd, n in ((43.4, 0.77, 54), (20.0, 0.3, 120)):
        x = [0.04, 5e-4, 0.018, 0.036, 0.002, 0.002, n, 0.09, gp, gd]
        got = ev(x).extra["results"]
        for k in ("max_real_part_per_s", "max_amplification_factor"):
            assert got["stability"][k] == pytest.approx(got["modal"][k], rel=1e-7)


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
    assert p.returncode == 2 and "argument --workers: 0 is outside 1..1024" in p.stderr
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


# ---------------------------------------------------------------- nothing unconverged scores
def test_an_unconverged_static_equilibrium_is_infeasible_with_that_reason():
    """Table 10's design A without catchers under a 40 kN static load, four times its load
    capacity: there is no equilibrium, so the unbalance transient's start is not one, and
    the design fails its unbalance-transient stage saying so (not with the closed gap that
    follows).  At its own 8 kN load the same design passes."""
    sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))
    from reproduce import CH9_READINGS, TABLE10

    from ambopt.optimize.problem import ConstraintSpec

    prob, base = load_problem(ambopt.example_path("hemb_opt_3600"))
    keep = ConstraintSpec(name="excursion", key="unbalance_transient.max_excursion_ratio",
                          limit=1e9)  # fmt: skip
    over = {**prob.overrides, "catchers": [],
            "conventions": CH9_READINGS["reference, Hiperco iron"][0],
            "bearings.*.coil_drive": "unipolar"}  # fmt: skip
    ev = Evaluator(prob.model_copy(update={"overrides": over, "constraints": [keep],
                                           "objectives": prob.objectives[:1]}), base)  # fmt: skip
    out = {}
    for load in (8000.0, 40000.0):
        e = ev([{**TABLE10["A"], "static_load": load}[v.name] for v in ev.problem.variables])
        out[load] = e
    assert out[8000.0].status == "ok" and out[8000.0].feasible
    bad = out[40000.0]
    # the problem reads no levitation key: the stage before is the model build
    assert ev.stages == ("geometry", "build", "unbalance_transient")
    assert not bad.feasible and bad.stage == "build" and bad.status == "failed"
    assert bad.reason.startswith("unbalance_transient: ")
    assert "static equilibrium it starts from did not converge" in bad.reason
    assert bad.extra["results"]["unbalance_transient"]["static_equilibrium_converged"] is False


def test_a_transient_without_steady_state_does_not_score(homb_problem):
    """Cut to 0.06 s, the unbalance transient of a feasible design has not settled (its
    orbit changes by more than 1 % from one window to the next): the steady amplitude,
    ratio and zone are null, the last window's amplitude is reported as such, and the
    design fails its unbalance-transient stage; at its default length it settles."""
    prob, ev = homb_problem
    x = [0.04, 5e-4, 0.018, 0.036, 0.002, 0.002, 54, 0.09, 43.387, 0.769]
    over = {**prob.overrides, "transient.unbalance.duration_s": 0.06}
    e = Evaluator(prob.model_copy(update={"overrides": over}), ev.base_path)(x)
    u = e.extra["results"]["unbalance_transient"]
    assert u["status"] == "ok" and u["steady_state_reached"] is False
    assert u["steady_amplitude_m"] is None and u["zone"] is None
    assert u["clearance_ratio"] is None and u["final_window_amplitude_m"] > 0
    assert not e.feasible and "no steady state" in e.reason and e.stage == "levitation"
    assert ev(x).extra["results"]["unbalance_transient"]["steady_state_reached"] is True


def test_a_nan_loss_component_makes_the_total_nan():
    """The total used to sum only the finite components, so a failed core-loss model
    scored as a lower loss; a component skipped for want of data is not summed."""
    from ambopt.analysis.power import BearingLoss

    comp = {"ohmic": 10.0, "stator_core": float("nan"), "windage": 2.0}
    assert np.isnan(BearingLoss("a", "heteropolar", comp, [], {}).total)
    skipped = BearingLoss("a", "heteropolar", comp, [], {"skipped_components": ["stator_core"]})
    assert skipped.total == 12.0


# ---------------------------------------------------------------- problem files at load time
def _mutated(name: str, edit) -> list[str]:
    """The load-time problems of a shipped problem after ``edit(data)``."""
    import copy
    import tomllib

    from ambopt.optimize.problem import ProblemConfig, check_against_base

    path = Path(ambopt.example_path(name))
    data = copy.deepcopy(tomllib.loads(path.read_text()))
    edit(data)
    prob = ProblemConfig.model_validate(data)
    base = Path(ambopt.example_path(prob.base))
    return check_against_base(prob, base)


def _set(group: str, i: int, **kw):
    def edit(d):
        d[group][i].update(kw)

    return edit


@pytest.mark.parametrize(
    ("name", "edit", "says"),
    [
        ("homb_opt_3600", _set("objectives", 1, key="unbalance_transient.steady_amplitud_m"),
         ["objectives.1.key: no stage", "nearest: unbalance_transient.steady_amplitude_m"]),
        ("hemb_opt_3600", _set("constraints", 0, key="bearings.*.constraints.magnet_arc.violation"),
         ["constraints.0.key", "constraints are coil_length"]),
        ("homb_opt_3600", _set("objectives", 0, key="bearings.AMB-X.mass_kg"),
         ["objectives.0.key", "bearings are AMB-A, AMB-B"]),
        ("homb_opt_3600", _set("objectives", 1, key="unbalance_transient.zone"),
         ["objectives.1.key", "is a text"]),
        ("hemb_opt_3600", _set("constraints", 5, key="levitation.lift_margin_m"),
         ["constraints.5.key", 'op = "true" needs true or false']),
        ("homb_opt_3600", _set("variables", 0, paths=["bearings.*.geometry.pole_lenght_m"]),
         ["variables.0.paths", "no field 'pole_lenght_m' (nearest: pole_length_m"]),
        ("homb_opt_3600", _set("variables", 1, lower=-0.001),
         ["variables.1.lower: -0.001 is outside the range of bearings.*.air_gap_m",
          "greater than 0"]),
        ("hemb_opt_3600", _set("variables", 1, type="float"),
         ["variables.1.type", "takes an integer"]),
        ("hemb_opt_3600", _set("variables", 0, type="int"),
         ["variables.0.type", "takes a float"]),
        ("homb_opt_3600", lambda d: d["derived"][0].update(paths=["transient.levitation.start_m"]),
         ["derived.0.paths", "no field 'start_m'"]),
        ("homb_opt_3600", lambda d: d["overrides"].update({"operating.speed": 1.0}),
         ["overrides: operating.speed:", "nearest: n_speeds, speed_rpm"]),
        ("homb_opt_3600", lambda d: d["overrides"].update({"operating.speed_rpm": -5.0}),
         ["with the overrides: operating.speed_rpm"]),
    ],
)  # fmt: skip
def test_problem_keys_paths_and_bounds_are_checked_at_load(name, edit, says):
    """Each refused before the first evaluation, naming the field, with the valid range,
    kind or nearest keys; the shipped problems themselves load clean."""
    problems = _mutated(name, edit)
    text = "\n".join(problems)
    assert all(s in text for s in says), text
    assert len(problems) == 1, text
    assert _mutated(name, lambda d: None) == []


def test_a_key_no_stage_produces_exits_2_before_any_evaluation(tmp_path):
    text = Path(ambopt.example_path("homb_opt_3600")).read_text()
    text = text.replace(
        'base = "homb_opt_base"', f'base = "{ambopt.example_path("homb_opt_base")}"'
    )
    f = tmp_path / "p.toml"
    f.write_text(text.replace("power_loss_W.total", "power_loss_W.totl"))
    cmd = [sys.executable, "-m", "ambopt", "optimize", str(f), "--out", str(tmp_path / "o")]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "Traceback" not in p.stderr
    assert "no stage produces 'power_loss_W.totl'; nearest: power_loss_W.total" in p.stderr
    assert not (tmp_path / "o").exists()


def test_pareto_csv_columns_are_unique(tmp_path):
    """Ch. 9's static load is a variable and an objective: its objective column is told
    apart instead of repeating the name."""
    import csv
    from types import SimpleNamespace

    from ambopt.report.optimization import write_pareto_csv

    prob, _base = load_problem(ambopt.example_path("hemb_opt_3600"))
    ev = Evaluation([1.0] * prob.n_var, [1.0, 2.0, 3.0], {}, {}, 0.0, "x", "ok")
    p = write_pareto_csv(SimpleNamespace(problem=prob, front=[0], evaluations=[ev]),
                         tmp_path / "pareto.csv")  # fmt: skip
    header = next(csv.reader(p.open()))
    assert len(header) == len(set(header)) and "static_load (objective)" in header


def _pareto_by_pairs(Z: np.ndarray, cv: np.ndarray) -> list[int]:
    """The definition, pair by pair (the O(n²) loop the driver used before): feasible
    designs no feasible design dominates, the first of equal points only."""
    feas = [i for i in range(len(cv)) if cv[i] <= 0]
    out = [
        i
        for i in feas
        if not any(np.all(Z[j] <= Z[i]) and np.any(Z[j] < Z[i]) for j in feas if j != i)
    ]
    seen, uniq = set(), []
    for i in out:
        k = tuple(np.round(Z[i], 12))
        if k not in seen:
            seen.add(k)
            uniq.append(i)
    return uniq  # fmt: skip


@pytest.mark.parametrize("name", ["zdt1", "zdt2", "zdt3"])
def test_fast_non_dominated_sort_gives_the_pairwise_front(tmp_path, name):
    """pymoo's non-dominated sort (``pareto_indices``) against the pairwise definition:
    the final population of a seeded ZDT run through the driver, 1500 random designs of
    the same problem, and a coarse random set with ties in one objective, repeated
    points and infeasible designs give the same indices."""
    from ambopt.optimize.run import _normalize, pareto_indices
    from ambopt.optimize.testproblems import AnalyticEvaluator

    prob, base = load_problem(_write(tmp_path, "z", f"analytic:{name}", population=40,
                                     generations=25))  # fmt: skip
    r = run_optimization(prob, make_evaluator(prob, base), tmp_path / "run")
    assert pareto_indices(r.Z, r.cv) == _pareto_by_pairs(r.Z, r.cv) == list(r.front)
    assert len(r.front) > 5
    rng = np.random.default_rng(7)
    ev = AnalyticEvaluator(name)
    evs = [ev(list(x)) for x in rng.random((1500, prob.n_var))]
    Z = np.array([_normalize(prob, e) for e in evs])
    cv = np.array([e.cv for e in evs])
    front = pareto_indices(Z, cv)
    assert front == _pareto_by_pairs(Z, cv) and len(front) > 3
    Z = np.round(rng.random((600, 3)), 2)  # coarse grid: many ties and repeats
    cv = np.where(rng.random(600) < 0.25, 1.0, 0.0)
    assert pareto_indices(Z, cv) == _pareto_by_pairs(Z, cv)
    assert pareto_indices(Z, np.ones(600)) == []


def test_each_stage_records_its_seconds(homb_problem):
    """An evaluation keeps the wall time of every stage it ran (stored with it in
    evaluations.sqlite); they add up to no more than the evaluation's own."""
    _, ev = homb_problem
    x = [0.04, 5e-4, 0.018, 0.036, 0.002, 0.002, 54, 0.09, 43.387, 0.769]
    e = ev(x)
    st = e.extra["stage_seconds"]
    assert e.status == "ok" and list(st) == list(ev.stages)
    assert all(v > 0 for v in st.values()) and sum(st.values()) <= e.seconds


@pytest.mark.parametrize(
    ("name", "edit", "says"),
    [
        ("homb_opt_3600", _set("variables", 6, lower=30.5),
         "variables.6\n  Value error, an integer variable needs whole-number bounds "
         "(got lower = 30.5"),
        ("homb_opt_3600", lambda d: d["objectives"][1].update(name=d["objectives"][0]["name"]),
         "objectives: each name once (repeated: mass)"),
        ("homb_opt_3600", lambda d: d["constraints"][1].update(name="coil_length"),
         "constraints: each name once (repeated: coil_length)"),
        ("homb_opt_3600", lambda d: d["variables"][1].update(paths=d["variables"][0]["paths"]),
         "variables.1 (air_gap).paths: 'bearings.*.geometry.pole_length_m' is also written by "
         "variables.0 (pole_length)"),
        ("homb_opt_3600", lambda d: d["derived"][0].update(paths=d["variables"][0]["paths"]),
         "derived.0.paths: 'bearings.*.geometry.pole_length_m' is also written by variables.0"),
    ],
)  # fmt: skip
def test_problem_files_are_checked_as_a_whole(name, edit, says):
    """Issue 34: an integer variable whose bounds are not whole numbers (a stored 30.83
    turns), two objectives or two constraints with one name, two variables or a derived
    quantity and a variable writing one config path: each refused at load, naming it.
    A two-stage problem's levitation and operation gains on one path are not a clash."""
    import copy
    import tomllib

    from pydantic import ValidationError

    from ambopt.optimize.problem import ProblemConfig

    data = copy.deepcopy(tomllib.loads(Path(ambopt.example_path(name)).read_text()))
    edit(data)
    with pytest.raises(ValidationError) as err:
        ProblemConfig.model_validate(data)
    assert says in str(err.value), str(err.value)
    two = tomllib.loads(Path(ambopt.example_path("homb_opt_2stage_3600")).read_text())
    ProblemConfig.model_validate(two)  # gains per stage on one path each: accepted


def test_a_base_that_is_a_problem_file_is_refused_by_name(tmp_path):
    """Issue 34: a problem whose base is a problem file (or itself) got a message about
    unbalances; it is refused as what it is, exit 2."""
    text = Path(ambopt.example_path("homb_opt_3600")).read_text()
    (tmp_path / "other.toml").write_text(text)
    for base in ("other.toml", "self.toml"):
        f = tmp_path / "self.toml"
        f.write_text(text.replace('base = "homb_opt_base"', f'base = "{base}"'))
        cmd = [sys.executable, "-m", "ambopt", "optimize", str(f), "--out", str(tmp_path / "o")]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        assert p.returncode == 2 and "is a problem file" in p.stderr, p.stderr
        assert "base" in p.stderr and not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("expression", "says"),
    [
        ("air_gap.real", "Attribute is not part of the language"),
        ("(lambda: 1)()", "only calls of abs, cos, max, min, sin, sqrt, tan"),
        ("[1,2][0]", "Subscript is not part of the language"),
        ("air_gap < 1", "Compare is not part of the language"),
        ("True + air_gap", "only numbers, not True"),
        ("10 ** 10 ** 10", "overflows at the midpoint"),
        ("air_gap / (air_gap - air_gap)", "float division by zero at air_gap = 0.00075"),
        ("sqrt(air_gap - 0.0005)", "math domain error at air_gap = 0.0003"),
        ("+".join(["1"] * 100000), "at most 2000 characters (got 199999)"),
    ],
)  # fmt: skip
def test_expressions_are_checked_at_load(expression, says):
    """Issue 34: expressions were checked only for their names, so these loaded and then
    failed every design (exit 0), or ended in a RecursionError.  Each construct outside
    the language is refused, and each expression is evaluated at the midpoint and the
    corners of its variables' box, where an overflow, a division by zero or a domain error
    is refused with the point; the shipped problems' expressions pass."""
    import copy
    import tomllib

    from pydantic import ValidationError

    from ambopt.optimize.problem import ProblemConfig

    data = tomllib.loads(Path(ambopt.example_path("homb_opt_3600")).read_text())
    bad = copy.deepcopy(data)
    bad["derived"][0]["expression"] = expression
    with pytest.raises(ValidationError) as err:
        ProblemConfig.model_validate(bad)
    assert "derived.0.expression: " + says in str(err.value), str(err.value)
    ProblemConfig.model_validate(data)
