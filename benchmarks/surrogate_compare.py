"""Hypervolume against true evaluations: NSGA-II, NCGA and the surrogate loop (issue 16).

For each problem, algorithm and seed a run is made (or resumed, so a killed benchmark goes
on where it stopped) into ``--out/<problem>/<algorithm>-<seed>``; then every run's store is
read in the order its evaluations were stored, and the hypervolume of the archive (every
design evaluated so far, normalized objectives, reference point 1.1) is taken after each
evaluation.  Written: ``curves.csv`` (problem, algorithm, seed, evaluations, hypervolume,
seconds), ``summary.csv`` and ``summary.md`` (final hypervolume, mean ± standard deviation
over the seeds; the true evaluations and the wall time at which the mean curve first
passes 95 % of NSGA-II's mean final hypervolume) and ``hypervolume.png``.

Problems: ZDT1-3 and TNK (analytic, 60 × 150 for the genetic searches, run in this
process) and ``homb`` (the ch. 8 study homb_opt_3600, 60 × 150, run by the CLI with
``--workers``).  The surrogate budget is ``--budget-analytic`` (default 450, a twentieth)
and ``--budget-homb`` (default 1800, a fifth).

Each row also gives the front's size at the end of the runs (mean and smallest: the
surrogate's front is its archive's, a genetic search's its final population's).

Usage: ``python benchmarks/surrogate_compare.py [--problems zdt1,zdt2,zdt3,tnk,homb]
[--seeds 1,2,3] [--algorithms nsga2,ncga,surrogate] [--workers 2]
[--out benchmarks/results/surrogate]``.
"""

from __future__ import annotations

import argparse
import csv
import json
import re
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import ambopt
from ambopt.optimize.problem import load_problem
from ambopt.optimize.run import make_evaluator, run_optimization
from ambopt.optimize.surrogate import hypervolume_of

ALGORITHMS = ("nsga2", "ncga", "surrogate")


def _problem_file(problem: str, algorithm: str, seed: int, budget: int, folder: Path) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / f"{problem}-{algorithm}-{seed}.toml"
    if problem == "homb":
        text = Path(ambopt.example_path("homb_opt_3600")).read_text()
        base = ambopt.example_path("homb_opt_base")
        text = text.replace('base = "homb_opt_base"', f'base = "{base}"')
        text = text.replace('name = "nsga2"', f'name = "{algorithm}"')
        text = text.replace("seed = 1", f"seed = {seed}")
        # fixed budgets, 60 × 150 as the reference: a shipped [termination] table or cap
        # would end each run elsewhere
        text = re.sub(r"\n\[termination\]\n(?:[a-z_]+ = [^\n]*\n)*", "\n", text)
        text = re.sub(r"(?m)^generations = \d+$", "generations = 150", text)
    else:
        text = (f'name = "{problem}"\nbase = "analytic:{problem}"\n[algorithm]\n'
                f'name = "{algorithm}"\npopulation = 60\ngenerations = 150\n'
                f"seed = {seed}\n")  # fmt: skip
    if algorithm == "surrogate":
        text += f"\n[algorithm.surrogate]\nevaluations = {budget}\nbatch = 20\n"
    p.write_text(text)
    return p


def _run(problem: str, algorithm: str, seed: int, budget: int, out: Path, workers: int) -> Path:
    run_dir = out / problem / f"{algorithm}-{seed}"
    if (run_dir / "done").exists():
        return run_dir
    prob_file = _problem_file(problem, algorithm, seed, budget, out / "problems")
    resume = (run_dir / "evaluations.sqlite").exists()
    t0 = time.perf_counter()
    if problem == "homb":
        cmd = [sys.executable, "-m", "ambopt", "optimize", str(prob_file), "--out", str(run_dir),
               "--workers", str(workers)]  # fmt: skip
        if resume:
            cmd.append("--resume")
        subprocess.run(cmd, check=True)
    else:
        prob, base = load_problem(prob_file)
        run_optimization(prob, make_evaluator(prob, base), run_dir, resume=resume)
    (run_dir / "done").write_text(f"{time.perf_counter() - t0:.1f}\n")
    print(f"{problem} {algorithm} seed {seed}: {time.perf_counter() - t0:.0f} s", flush=True)
    return run_dir


def _curve(run_dir: Path, problem: str, algorithm: str, seed: int) -> list[tuple]:
    """(evaluations, hypervolume, seconds) after each stored evaluation."""
    prob_file = run_dir.parent.parent / "problems" / f"{problem}-{algorithm}-{seed}.toml"
    prob, _ = load_problem(prob_file)
    refs = [o.reference for o in prob.objectives]
    senses = [o.sense for o in prob.objectives]
    with sqlite3.connect(str(run_dir / "evaluations.sqlite")) as con:
        rows = con.execute("SELECT objectives, cv, seconds, created FROM evaluations "
                           "ORDER BY rowid").fetchall()  # fmt: skip
    front = np.zeros((0, len(refs)))
    out = []
    t_start = rows[0][3] - rows[0][2]
    step = max(1, len(rows) // 400)
    for n, (obj, cv, _s, created) in enumerate(rows, start=1):
        vals = json.loads(obj)
        if cv <= 0 and all(v is not None for v in vals):
            z = []
            for v, (best, worst), sense in zip(vals, refs, senses, strict=True):
                zk = (v - best) / (worst - best)
                z.append(1.0 - zk if sense == "max" and best < worst else zk)
            z = np.array(z)
            if np.all(z < 1.1) and not np.any(np.all(front <= z, axis=1)):
                front = np.vstack([front[~np.all(z <= front, axis=1)], z])
        if n % step == 0 or n == len(rows):
            out.append((n, hypervolume_of(front), created - t_start))
    return out


def _front_size(run_dir: Path) -> int:
    """Designs on the run's front (optimization.json of a CLI run; else the last
    checkpoint's front count)."""
    js = run_dir / "optimization.json"
    if js.exists():
        return len(json.loads(js.read_text())["front"])
    with sqlite3.connect(str(run_dir / "evaluations.sqlite")) as con:
        row = con.execute("SELECT data FROM checkpoints ORDER BY generation DESC LIMIT 1"
                          ).fetchone()  # fmt: skip
    return int(json.loads(row[0])["front"]) if row else 0


def _first_pass(curve: list[tuple], target: float) -> tuple[float, float]:
    for n, hv, sec in curve:
        if hv >= target:
            return float(n), float(sec)
    return float("nan"), float("nan")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--problems", default="zdt1,zdt2,zdt3,tnk,homb")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--algorithms", default=",".join(ALGORITHMS))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--budget-analytic", type=int, default=450)
    ap.add_argument("--budget-homb", type=int, default=1800)
    ap.add_argument("--out", default="benchmarks/results/surrogate")
    ap.add_argument("--analyse-only", action="store_true")
    args = ap.parse_args()
    out = Path(args.out)
    problems = args.problems.split(",")
    seeds = [int(s) for s in args.seeds.split(",")]
    algorithms = [a for a in args.algorithms.split(",") if a]
    curves: dict[tuple, list] = {}
    for problem in problems:
        budget = args.budget_homb if problem == "homb" else args.budget_analytic
        for seed in seeds:
            for alg in ALGORITHMS:
                run_dir = out / problem / f"{alg}-{seed}"
                if not args.analyse_only and alg in algorithms:
                    _run(problem, alg, seed, budget, out, args.workers)
                if (run_dir / "done").exists():
                    curves[(problem, alg, seed)] = _curve(run_dir, problem, alg, seed)
    with open(out / "curves.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["problem", "algorithm", "seed", "evaluations", "hypervolume", "seconds"])
        for (p, a, s), c in curves.items():
            for n, hv, sec in c:
                w.writerow([p, a, s, n, f"{hv:.6f}", f"{sec:.2f}"])
    lines = ["| problem | algorithm | runs | true evaluations | final hypervolume (mean ± sd) "
             "| evaluations to 95 % of NSGA-II's final (mean) | wall time to it (mean) "
             "| front designs (mean, fewest) |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]  # fmt: skip
    rows = []
    for problem in problems:
        ga = [curves[k][-1][1] for k in curves if k[0] == problem and k[1] == "nsga2"]
        if not ga:
            continue
        target = 0.95 * float(np.mean(ga))
        for alg in ALGORITHMS:
            runs = [curves[k] for k in curves if k[0] == problem and k[1] == alg]
            if not runs:
                continue
            final = np.array([c[-1][1] for c in runs])
            sizes = [_front_size(out / problem / f"{k[1]}-{k[2]}") for k in curves
                     if k[0] == problem and k[1] == alg]  # fmt: skip
            hits = np.array([_first_pass(c, target) for c in runs])
            n_eval = np.mean([c[-1][0] for c in runs])
            rows.append([problem, alg, len(runs), n_eval, final.mean(), final.std(),
                         np.nanmean(hits[:, 0]) if np.any(np.isfinite(hits[:, 0])) else np.nan,
                         np.nanmean(hits[:, 1]) if np.any(np.isfinite(hits[:, 1])) else np.nan,
                         int(np.sum(np.isfinite(hits[:, 0]))), float(np.mean(sizes)),
                         int(min(sizes))])  # fmt: skip
            r = rows[-1]
            reach = (f"{r[6]:.0f} ({r[8]} of {r[2]} runs)" if np.isfinite(r[6])
                     else "not reached")  # fmt: skip
            wall = f"{r[7]:.0f} s" if np.isfinite(r[7]) else "–"
            lines.append(f"| {problem} | {alg} | {r[2]} | {r[3]:.0f} | {r[4]:.4f} ± {r[5]:.4f} "
                         f"| {reach} | {wall} | {r[9]:.0f}, {r[10]} |")  # fmt: skip
    with open(out / "summary.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["problem", "algorithm", "runs", "evaluations", "hv_mean", "hv_sd",
                    "evaluations_to_95", "seconds_to_95", "runs_reaching_95", "front_mean",
                    "front_min"])  # fmt: skip
        w.writerows(rows)
    (out / "summary.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    _plot(curves, problems, out / "hypervolume.png")


def _plot(curves: dict, problems: list[str], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    probs = [p for p in problems if any(k[0] == p for k in curves)]
    fig, axes = plt.subplots(1, len(probs), figsize=(4.2 * len(probs), 3.6), squeeze=False)
    colours = {"nsga2": "tab:blue", "ncga": "tab:green", "surrogate": "tab:red"}
    for ax, problem in zip(axes[0], probs, strict=True):
        for alg in ALGORITHMS:
            runs = [curves[k] for k in curves if k[0] == problem and k[1] == alg]
            if not runs:
                continue
            grid = np.unique(np.geomspace(10, max(c[-1][0] for c in runs), 80).astype(int))
            vals = np.array([np.interp(grid, [x[0] for x in c], [x[1] for x in c],
                                       right=np.nan) for c in runs])  # fmt: skip
            mean = np.nanmean(vals, axis=0)
            ax.plot(grid, mean, color=colours[alg], label=alg)
            ax.fill_between(grid, np.nanmin(vals, axis=0), np.nanmax(vals, axis=0),
                            color=colours[alg], alpha=0.2)  # fmt: skip
        ax.set_xscale("log")
        ax.set_xlabel("true evaluations")
        ax.set_ylabel("hypervolume of the archive")
        ax.set_title(problem)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
