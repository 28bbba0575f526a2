"""Optimization throughput (issue 7).

Measures, side by side in one run:

* the driver's own overhead: evaluations per second on the analytic ZDT1 problem
  (store, checkpoints, pymoo) — the ceiling for any model;
* the staged HOMB evaluator (``homb_opt_3600``): evaluations per second inline on a
  random sample within the bounds, split by the stage where designs stop;
* a short run of the study with ``--workers`` processes and, from its rate, the expected
  wall time of the full study (60 x 150 = 9000 evaluations).  ``--full`` runs the full
  study instead.

Usage: ``python benchmarks/optimize.py [--workers 2] [--sample 40] [--full]``.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from collections import Counter
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import ambopt
from ambopt.optimize.problem import load_problem
from ambopt.optimize.run import InlineExecutor, make_evaluator, run_optimization


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sample", type=int, default=40)
    ap.add_argument("--full", action="store_true")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    # 1. driver overhead
    z = tmp / "zdt1.toml"
    z.write_text('name = "zdt1"\nbase = "analytic:zdt1"\n[algorithm]\npopulation = 60\n'
                 "generations = 50\n")  # fmt: skip
    prob, base = load_problem(z)
    t0 = time.perf_counter()
    r = run_optimization(prob, make_evaluator(prob, base), tmp / "z", InlineExecutor())
    dt = time.perf_counter() - t0
    print(f"driver (ZDT1, 3000 evaluations): {r.n_evaluations / dt:8.0f} evaluations/s")
    # 2. the staged evaluator on random designs
    prob, base = load_problem(ambopt.example_path("homb_opt_3600"))
    ev = make_evaluator(prob, base)
    rng = np.random.default_rng(0)
    lo = np.array([v.lower for v in prob.variables])
    hi = np.array([v.upper for v in prob.variables])
    ev(list(lo + 0.5 * (hi - lo)))  # compile the kernels, warm the caches
    stages: Counter = Counter()
    times: dict[str, list[float]] = {}
    t0 = time.perf_counter()
    for _ in range(args.sample):
        e = ev(list(lo + (hi - lo) * rng.random(lo.size)))
        key = "feasible" if e.feasible else f"stopped after {e.stage or 'none'}"
        stages[key] += 1
        times.setdefault(key, []).append(e.seconds)
    dt = time.perf_counter() - t0
    print(f"HOMB evaluator, {args.sample} random designs inline: "
          f"{args.sample / dt:6.2f} evaluations/s")  # fmt: skip
    for k, n in sorted(stages.items()):
        print(f"    {k:28s} {n:4d} designs, {np.mean(times[k]):6.3f} s each")
    # 3. the study with worker processes
    pop, gens = (60, 150) if args.full else (60, 20)
    import multiprocessing
    import os

    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")  # as the CLI does for its workers
    t0 = time.perf_counter()
    ctx = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(args.workers, mp_context=ctx) as ex:
        r = run_optimization(prob, ev, tmp / "homb", ex, population=pop, generations=gens)
    dt = time.perf_counter() - t0
    from ambopt.optimize.store import Store

    recs = Store(tmp / "homb" / "evaluations.sqlite").all()
    feas = [d["seconds"] for d in recs if d["status"] == "ok"]
    print(f"homb_opt_3600, {pop} x {gens} with {args.workers} workers: {dt:7.1f} s, "
          f"{r.n_computed / dt:5.2f} evaluations/s, {len(feas)} feasible evaluations of "
          f"{np.mean(feas) if feas else float('nan'):.3f} s each")  # fmt: skip
    if not args.full and feas:
        bound = 9000 * np.mean(feas) / args.workers / 60
        print(f"full study (9000 evaluations) if every design were feasible: <= {bound:4.1f} min "
              f"(make demo, the full run: 8.6 min of search)")  # fmt: skip
    shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
