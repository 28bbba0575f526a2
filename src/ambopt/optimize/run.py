"""The optimization driver: a seeded pymoo search whose evaluations go through any
``concurrent.futures.Executor`` and into the run's store.

Objectives enter the search normalized by the problem's reference bounds,
z = (value − best) / (worst − best) (0 at best, 1 at worst, whatever the sense), and one
aggregated constraint, the staged violation CV of ``evaluate``; both are taken at
``algorithm.rank_digits`` significant digits (``optimize.ranking``: another BLAS kernel
or processor then takes the same path), the store keeps every digit.  A design without
finite objectives gets z = 2 (only its CV matters under constraint domination).  Each
generation: its evaluations are taken from the store or submitted to the executor and
stored the moment they finish; every feasible non-dominated design joins the run's
archive (``optimize.convergence``); then a checkpoint row (population, objectives,
violations, the population's and the archive's hypervolume and the archive's growth over
the convergence window) and one progress line.  With a ``[termination]`` table (or
``until_converged``) the run stops once the archive's hypervolume grows by less than the
tolerance over the window; the run's ``convergence`` says whether it did, either way.
``resume`` replays the same seeded search over the stored evaluations and continues after
the last one.
"""

from __future__ import annotations

import json
import math
import time
from collections.abc import Callable
from concurrent.futures import Executor, Future, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pymoo.core.problem import Problem

from .convergence import ParetoArchive, convergence_verdict, relative_change
from .evaluate import Evaluation, Evaluator
from .problem import ProblemConfig, TerminationConfig
from .ranking import round_significant
from .store import Store, StoreError, design_key

__all__ = [
    "ExecutorFailedError",
    "InlineExecutor",
    "RunResult",
    "executor_failure",
    "make_evaluator",
    "run_optimization",
    "run_settings",
]


class InlineExecutor(Executor):
    """Runs each task in this process (``--workers 1``).  The driver does not submit to
    it: it evaluates and stores one design at a time (``_completed``), so that a kill
    loses at most the design in progress."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        f: Future = Future()
        try:
            f.set_result(fn(*args, **kwargs))
        except Exception as exc:  # Ctrl-C and SystemExit propagate: they stop the run
            f.set_exception(exc)
        return f


class ExecutorFailedError(RuntimeError):
    """The executor kept failing on a design (a pool that breaks again and again, workers
    that die); every evaluation finished before it is in the store."""


#: attempts of a design whose executor fails (a worker killed, a pool broken, a lost Dask
#: worker) before the run stops: a design that kills its worker each time ends the run
#: instead of being scored
MAX_ATTEMPTS = 3


def executor_failure(exc: BaseException) -> bool:
    """True for a failure of the executor rather than of the evaluation: a broken process
    pool, a cancelled future, a lost Dask worker or connection, a task that could not be
    pickled or unpickled (a worker without ambopt, or another version of it).
    (``Evaluator`` never raises, so what else comes out of a future is the evaluation's
    own error.)"""
    import pickle
    from concurrent.futures import BrokenExecutor, CancelledError

    if isinstance(exc, BrokenExecutor | CancelledError | ImportError | pickle.PickleError):
        return True
    mod = type(exc).__module__ or ""
    return mod.startswith(("distributed", "dask")) or type(exc).__name__ in (
        "KilledWorker", "CommClosedError", "FutureCancelledError", "WorkerLostError",
    )  # fmt: skip


class _Executors:
    """The run's executor, renewed (``renew``) when a process pool breaks."""

    def __init__(self, executor: Executor, renew: Callable[[], Executor] | None) -> None:
        self.current = executor
        self._renew = renew

    def renew(self, why: BaseException) -> None:
        if self._renew is None:
            raise ExecutorFailedError(f"the executor broke ({type(why).__name__}: {why}) and "
                                      "cannot be renewed") from why  # fmt: skip
        old, self.current = self.current, self._renew()
        if self.current is not old:  # the broken one's processes must not linger
            old.shutdown(wait=False, cancel_futures=True)


def _completed(pool: _Executors, evaluator, X: np.ndarray, todo: dict[int, str]):
    """Yield (index, evaluation, exception) as designs finish: inline, one at a time (the
    caller stores each before the next starts); otherwise all submitted, in completion
    order.  A design whose executor fails is submitted again (to a renewed pool when the
    pool broke), at most ``MAX_ATTEMPTS`` times in all; it is never yielded as a failed
    design.  A KeyboardInterrupt or SystemExit is not caught."""
    if isinstance(pool.current, InlineExecutor):
        from ..threads import one_blas_thread

        # one limit for the batch (entering one costs 0.75 ms, as much as a design that
        # stops at the geometry stage); the caller stores each design inside it
        with one_blas_thread():
            for i in todo:
                try:
                    ev, err = evaluator([float(v) for v in X[i]]), None
                except Exception as exc:  # recorded as a failed design
                    ev, err = None, exc
                yield i, ev, err
        return
    from concurrent.futures import BrokenExecutor

    pending = list(todo)
    attempts = dict.fromkeys(pending, 0)

    def failed(i: int, exc: BaseException) -> None:
        attempts[i] += 1
        if attempts[i] >= MAX_ATTEMPTS:
            raise ExecutorFailedError(
                f"the executor failed {attempts[i]} times on a design in flight "
                f"({type(exc).__name__}: {exc})"
            ) from exc

    while pending:
        futures, again, broken = {}, [], None
        for k, i in enumerate(pending):
            try:  # a pool that broke during the submission refuses the rest
                futures[pool.current.submit(evaluator, [float(v) for v in X[i]])] = i
            except Exception as exc:
                if not executor_failure(exc):
                    raise
                for j in pending[k:]:
                    failed(j, exc)
                again.extend(pending[k:])
                broken = exc
                break
        for f in as_completed(futures):
            i = futures[f]
            try:
                ev = f.result()
            except Exception as exc:
                if not executor_failure(exc):
                    yield i, None, exc  # the evaluation's own error: a failed design
                    continue
                failed(i, exc)
                again.append(i)
                if isinstance(exc, BrokenExecutor):
                    broken = exc
                continue
            yield i, ev, None
        if broken is not None:
            pool.renew(broken)
        pending = again


def make_evaluator(problem: ProblemConfig, base: str | Path):
    """The evaluator of a problem (rotordynamic, or analytic for ``analytic:NAME``)."""
    if problem.base.startswith("analytic:"):
        from .testproblems import AnalyticEvaluator

        return AnalyticEvaluator(problem.base[9:], float(problem.overrides.get("delay_s", 0.0)))
    ev = Evaluator(problem, base)
    ev.base_data()  # read once here, so that the data travels to remote workers
    return ev


@dataclass
class RunResult:
    """What a run leaves: every evaluation of the final population and the history."""

    problem: ProblemConfig
    X: np.ndarray
    Z: np.ndarray  # normalized objectives (minimization)
    cv: np.ndarray
    evaluations: list[Evaluation]
    history: list[dict[str, Any]] = field(default_factory=list)
    n_evaluations: int = 0
    n_computed: int = 0
    seconds: float = 0.0
    convergence: dict[str, Any] = field(default_factory=dict)

    @property
    def front(self) -> list[int]:
        """Indices of the feasible non-dominated designs of the final population."""
        return pareto_indices(self.Z, self.cv)


def pareto_indices(Z: np.ndarray, cv: np.ndarray) -> list[int]:
    """Feasible designs that no other feasible design dominates, one per distinct point.

    pymoo's fast non-dominated sort (minimization: a dominates b when it is no worse in
    every objective and better in one); 9000 designs of 3 objectives take 5 ms, against
    2.5 s for the pairwise loop it replaced (which the tests keep as the reference).

    Parameters
    ----------
    Z : ndarray
        Objectives to minimize, shape (n_designs, n_objectives).
    cv : ndarray
        Constraint violation of each design (≤ 0: feasible), shape (n_designs,).

    Returns
    -------
    list of int
        Indices of the non-dominated feasible designs in increasing order; of designs
        with the same objectives (to 12 decimals) the first only.
    """
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    feas = np.flatnonzero(np.asarray(cv) <= 0)
    if feas.size == 0:
        return []
    first = NonDominatedSorting().do(np.asarray(Z, dtype=float)[feas],
                                     only_non_dominated_front=True)  # fmt: skip
    out = sorted(int(feas[i]) for i in np.atleast_1d(first))
    seen, uniq = set(), []
    for i in out:
        k = tuple(np.round(Z[i], 12))
        if k not in seen:
            seen.add(k)
            uniq.append(i)
    return uniq


def hypervolume(
    Z: np.ndarray, cv: np.ndarray, ref: float = 1.1, front: list[int] | None = None
) -> float:
    """Hypervolume of the feasible designs in normalized objectives (reference point
    ``ref`` in every objective; designs beyond it do not count).  ``front``: the indices
    of ``pareto_indices`` when already known."""
    from pymoo.indicators.hv import HV

    idx = pareto_indices(Z, cv) if front is None else front
    if not idx:
        return 0.0
    pts = Z[idx]
    pts = pts[np.all(pts < ref, axis=1)]
    if not len(pts):
        return 0.0
    return float(HV(ref_point=np.full(Z.shape[1], ref))(pts))


def _normalize(problem: ProblemConfig, ev: Evaluation) -> np.ndarray:
    """The normalized objectives of an evaluation, from its values rounded to the
    problem's ``rank_digits``."""
    z = np.empty(len(problem.objectives))
    raw = [ev.objectives[k] if k < len(ev.objectives) else math.nan
           for k in range(len(problem.objectives))]  # fmt: skip
    vals = round_significant([math.nan if v is None else float(v) for v in raw],
                             problem.algorithm.rank_digits)  # fmt: skip
    for k, o in enumerate(problem.objectives):
        v = vals[k]
        best, worst = o.reference
        if not math.isfinite(v):
            z[k] = 2.0
            continue
        z[k] = (v - best) / (worst - best)
        if o.sense == "max" and best < worst:  # a maximized objective given as (low, high)
            z[k] = 1.0 - z[k]
    return z


class _Proxy(Problem):
    """The pymoo view of the problem; evaluation is delegated to the driver."""

    def __init__(self, problem: ProblemConfig, batch: Callable) -> None:
        xl = np.array([v.lower for v in problem.variables])
        xu = np.array([v.upper for v in problem.variables])
        super().__init__(n_var=len(xl), n_obj=len(problem.objectives), n_ieq_constr=1,
                         xl=xl, xu=xu)  # fmt: skip
        self.batch = batch

    def _evaluate(self, X, out, *args, **kwargs):
        Z, cv = self.batch(X)
        out["F"] = Z
        out["G"] = cv[:, None]


def _algorithm(problem: ProblemConfig, name: str, population: int,
               initial: np.ndarray | None = None):  # fmt: skip
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.operators.sampling.rnd import FloatRandomSampling

    from .initial import InitialSampling

    a = problem.algorithm
    sampling = FloatRandomSampling() if initial is None else InitialSampling(initial)
    if name == "ncga":
        from .ncga import NCGA

        return NCGA(pop_size=population, sort_noise=a.ncga_sort_noise, sampling=sampling,
                    crossover=SBX(prob=a.crossover_probability, eta=a.crossover_eta,
                                  prob_var=1.0),
                    mutation=PM(eta=a.mutation_eta))  # fmt: skip
    from pymoo.algorithms.moo.nsga2 import NSGA2

    return NSGA2(pop_size=population, sampling=sampling,
                 crossover=SBX(prob=a.crossover_probability, eta=a.crossover_eta),
                 mutation=PM(eta=a.mutation_eta))  # fmt: skip


def run_optimization(
    problem: ProblemConfig,
    evaluator: Callable[[list[float]], Evaluation],
    out_dir: str | Path,
    executor: Executor | None = None,
    *,
    algorithm: str | None = None,
    population: int | None = None,
    generations: int | None = None,
    seed: int | None = None,
    resume: bool = False,
    renew: Callable[[], Executor] | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    on_generation: Callable[[dict[str, Any]], None] | None = None,
    initial: np.ndarray | None = None,
    until_converged: bool = False,
) -> RunResult:
    """Run (or resume) an optimization; see the module docstring.

    ``until_converged``: stop on the convergence criterion, the problem's
    ``[termination]`` or its defaults (``optimize.convergence``), the generation count
    (the surrogate's budget) being the cap.
    ``renew`` makes a new executor when ``executor`` (a process pool) breaks.  The store is
    locked while the run goes on and closed however the run ends.  ``initial``: designs
    (rows of the problem's variables, ``optimize.initial.read_initial``) that start the
    first population, the rest random (NSGA-II and NCGA); a resume replays the stored ones
    when it is not given.

    Raises
    ------
    FileExistsError
        When ``out_dir`` already holds a run and ``resume`` is False.
    ValueError
        When resuming a run of another problem or with other settings (the message names
        each setting that differs), or when ``initial`` is given to the surrogate search or
        does not fit the problem (``optimize.initial.check_initial``).
    StoreError
        When the store is in use by another run, or is damaged or empty.
    ExecutorFailedError
        When the executor fails ``MAX_ATTEMPTS`` times on one design.
    """
    a = problem.algorithm
    name = algorithm or a.name
    pop = population or a.population
    n_gen = generations or a.generations
    seed = a.seed if seed is None else seed
    if initial is not None and name == "surrogate":
        raise ValueError("initial designs: the surrogate search starts from its own Latin "
                         "hypercube; --initial works with nsga2 and ncga")  # fmt: skip
    if initial is not None:
        from .initial import check_initial

        initial = check_initial(initial, problem, pop)
    out = Path(out_dir)
    db_path = out / "evaluations.sqlite"
    if db_path.exists() and not resume:  # checked again under the lock
        raise FileExistsError(f"{db_path} exists: pass --resume to continue it, or another --out")
    store = Store(db_path, lock=True)  # a --resume with nothing to resume starts the run
    try:
        if store.existed and not resume:
            raise FileExistsError(f"{db_path} exists: pass --resume to continue it, or "
                                  "another --out")  # fmt: skip
        stop = problem.termination or (TerminationConfig() if until_converged else None)
        return _run(store, problem, evaluator, executor, renew, name, pop, n_gen, seed,
                    store.existed, on_progress, on_generation, initial, stop)  # fmt: skip
    finally:
        store.close()


def run_settings(
    problem: ProblemConfig,
    evaluator,
    name: str,
    pop: int,
    seed: int,
    generations: int = 1,
    initial: np.ndarray | None = None,
) -> dict:
    """What identifies a run: a resume must find all of it unchanged.  The base config
    enters by the SHA-256 of its content (with the problem's overrides), so that editing
    it between a kill and ``--resume`` cannot mix two models in one store; the ambopt
    version, because a new version may compute other numbers.  The generation count is
    not in it: a resume may extend a run (the seeded search replays the same
    generations first); a surrogate run's start size is, which the generation count
    sets only when the start would be the whole default budget.  Initial designs enter by
    their SHA-256 (absent without them, as in the stores of earlier versions)."""
    from .. import __version__
    from .initial import initial_digest

    fingerprint = getattr(evaluator, "fingerprint", None)
    # [termination] decides only where the same path stops, as the generation count does
    dump = problem.model_dump(mode="json", exclude={"termination"})
    out = {"problem": dump, "algorithm": name,
           "population": pop, "seed": seed, "ambopt_version": __version__,
           **(fingerprint() if callable(fingerprint) else {})}  # fmt: skip
    if initial is not None:
        out["initial_designs"] = {"count": len(initial), "sha256": initial_digest(initial)}
    if name == "surrogate":  # its start's size: a resume must replay the same one
        from .surrogate import initial_size, with_budget

        sc = with_budget(problem.algorithm.surrogate, pop, generations)
        out["surrogate_initial"] = initial_size(sc, len(problem.variables))
    return out


def settings_differences(old: dict, new: dict) -> list[str]:
    """Human-readable differences of two run settings (nested keys dotted)."""
    out: list[str] = []

    def walk(a: Any, b: Any, path: str) -> None:
        if isinstance(a, dict) and isinstance(b, dict):
            for k in sorted(set(a) | set(b), key=str):
                walk(a.get(k, "(absent)"), b.get(k, "(absent)"), f"{path}.{k}" if path else k)
        elif a != b:
            out.append(f"{path} (stored {_short(a)}, now {_short(b)})")

    walk(old, new, "")
    return out


def _short(v: Any) -> str:
    t = json.dumps(v) if not isinstance(v, str) else v
    return t if len(t) <= 60 else t[:57] + "..."


def _run(store, problem, evaluator, executor, renew, name, pop, n_gen, seed, existed,
         on_progress, on_generation, initial, stop) -> RunResult:  # fmt: skip
    stored_initial = store.meta("initial")
    if initial is None and stored_initial is not None:  # a resume replays its start
        from .initial import check_initial

        try:
            initial = check_initial(stored_initial, problem, pop)
        except ValueError as exc:
            raise StoreError(f"{store.path}: its stored initial designs are not usable "
                             f"({exc}); it was left as it is") from None  # fmt: skip
    settings = run_settings(problem, evaluator, name, pop, seed, n_gen, initial)
    old = store.meta("settings")
    if existed and old is None:
        raise StoreError(f"{store.path}: no run settings in it (an emptied or foreign store); "
                         "it was left as it is")  # fmt: skip
    if old is not None:
        old = {k: v for k, v in old.items() if k != "generations"}
        diff = settings_differences(old, settings)
        if diff:
            raise ValueError("resume refused: the stored run differs in " + "; ".join(diff)
                             + " (start a new run with another --out)")  # fmt: skip
    if initial is not None:  # before the settings that name them
        store.set_meta("initial", np.asarray(initial, dtype=float).tolist())
    store.set_meta("settings", {**settings, "generations": n_gen})
    pool = _Executors(executor or InlineExecutor(), renew)
    t_start = time.perf_counter()
    state = {"gen": 0, "n_eval": 0, "n_computed": 0}
    last: dict[str, Any] = {}

    def batch(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        keys = [design_key(x) for x in X]
        have = store.get_many(keys)
        evs: list[Evaluation | None] = [have.get(k) for k in keys]
        todo = {}
        for i, e in enumerate(evs):
            if e is None and keys[i] not in todo.values():
                todo[i] = keys[i]
        done = len(X) - len(todo)
        if on_progress:
            on_progress(done, len(X))
        for i, ev, exc in _completed(pool, evaluator, X, todo):
            if exc is not None:
                nan = [math.nan] * len(problem.objectives)
                why = f"worker: {type(exc).__name__}: {exc}"
                ev = Evaluation([float(v) for v in X[i]], nan, {}, {}, 1e6, "", "failed", why)
            store.put(keys[i], state["gen"], ev)
            evs[i] = ev
            state["n_computed"] += 1
            done += 1
            if on_progress:
                on_progress(done, len(X))
        for i, e in enumerate(evs):  # duplicates within the batch
            if e is None:
                evs[i] = next(evs[j] for j in range(len(X)) if keys[j] == keys[i] and evs[j])
        state["n_eval"] += len(X)
        last["evals"] = evs
        Z = np.array([_normalize(problem, e) for e in evs])
        cv = round_significant([max(float(e.cv), 0.0) for e in evs], digits)
        archive.add(Z, cv)
        return Z, cv

    digits = problem.algorithm.rank_digits
    archive = ParetoArchive(len(problem.objectives))
    crit = stop or TerminationConfig()  # the verdict's criterion when the run does not stop on it
    hv_archive: list[float] = []

    def converging(info: dict[str, Any]) -> bool:
        """Add the archive's state to a generation's row; True when the run should stop."""
        hv_archive.append(archive.hypervolume())
        change = relative_change(hv_archive, crit.window)
        info.update({"archive_front": archive.size, "archive_hypervolume": hv_archive[-1],
                     "hypervolume_change": change})  # fmt: skip
        return stop is not None and change is not None and change < stop.tolerance

    def verdict(stopped: bool) -> dict[str, Any]:
        v = convergence_verdict(hv_archive, crit.tolerance, crit.window)
        v["stopped_on_convergence"] = stopped
        v["criterion"] = "termination" if stop is not None else "default (not used to stop)"
        return v

    if name == "surrogate":
        return _run_surrogate(store, problem, evaluator, batch, last, state, pop, n_gen, seed,
                              t_start, on_generation, converging, verdict)  # fmt: skip
    proxy = _Proxy(problem, batch)
    algo = _algorithm(problem, name, pop, initial)
    algo.setup(proxy, seed=seed, termination=("n_gen", n_gen), verbose=False)
    history: list[dict[str, Any]] = []
    stopped = False
    while algo.has_next() and not stopped:
        state["gen"] = len(history) + 1
        algo.next()
        P = algo.pop
        Z, G = P.get("F"), P.get("G")
        cv = np.maximum(G[:, 0], 0.0)
        front = pareto_indices(Z, cv)
        hv = hypervolume(Z, cv, front=front)
        info = {
            "generation": len(history) + 1,
            "evaluations": state["n_eval"],
            "computed": state["n_computed"],
            "feasible": int(np.sum(cv <= 0)),
            "front": len(front),
            "hypervolume": hv,
            "seconds": time.perf_counter() - t_start,
        }
        stopped = converging(info)
        history.append(info)
        store.checkpoint(info["generation"], {**info, "X": P.get("X"), "Z": Z, "cv": cv})
        if on_generation:
            on_generation(info)
    P = algo.pop
    X = P.get("X")
    keys = [design_key(x) for x in X]
    have = store.get_many(keys)
    evs = [have[k] for k in keys]
    Z = P.get("F")
    cv = np.maximum(P.get("G")[:, 0], 0.0)
    store.set_meta("history", history)
    return RunResult(problem, X, Z, cv, evs, history, state["n_eval"], state["n_computed"],
                     time.perf_counter() - t_start, verdict(stopped))  # fmt: skip


def _run_surrogate(store, problem, evaluator, batch, last, state, pop, n_gen, seed, t_start,
                   on_generation, converging, verdict) -> RunResult:  # fmt: skip
    """The surrogate-assisted loop (``optimize.surrogate``) over the driver's store and
    executor: each iteration's true evaluations go through ``batch`` (taken from the store
    when a resumed run replays them), then a checkpoint row and one progress line."""
    from .surrogate import surrogate_search, with_budget

    a = problem.algorithm
    sc = with_budget(a.surrogate, pop, n_gen)
    lower = np.array([v.lower for v in problem.variables], dtype=float)
    upper = np.array([v.upper for v in problem.variables], dtype=float)
    n_obj = len(problem.objectives)

    def evaluate(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        Z, cv = batch(X)
        Z = Z.copy()
        for i, e in enumerate(last["evals"]):  # NaN where a design did not reach an objective
            for k in range(n_obj):
                v = e.objectives[k] if k < len(e.objectives) else math.nan
                if v is None or not math.isfinite(v):
                    Z[i, k] = math.nan
        return Z, cv

    history: list[dict[str, Any]] = []
    stopped = [False]

    def on_iteration(it: int, arc, note: str = "") -> bool:
        Zs = np.where(np.isfinite(arc.Z), arc.Z, 2.0)
        front = pareto_indices(Zs, arc.cv)
        info = {
            "generation": it + 1,
            "evaluations": len(arc.U),
            "computed": state["n_computed"],
            "feasible": int(np.sum(arc.cv <= 0)),
            "front": len(front),
            "hypervolume": hypervolume(Zs, arc.cv, front=front),
            "seconds": time.perf_counter() - t_start,
        }
        if note:  # a change of strategy (surrogate.surrogate_search)
            info["note"] = note
        stopped[0] = converging(info)
        history.append(info)
        store.checkpoint(info["generation"], {**info, "X": arc.X, "Z": Zs, "cv": arc.cv})
        state["gen"] = it + 2  # the generation the next evaluations are stored under
        if on_generation:
            on_generation(info)
        return stopped[0]

    state["gen"] = 1
    cheap = evaluator.cheap_constraints if getattr(evaluator, "has_cheap_constraints",
                                                   False) else None  # fmt: skip
    arc = surrogate_search(lower, upper, n_obj, evaluate, sc, pop, seed, cheap=cheap,
                           on_iteration=on_iteration)  # fmt: skip
    X = arc.X
    keys = [design_key(x) for x in X]
    have = store.get_many(keys)
    evs = [have[k] for k in keys]
    Z = np.where(np.isfinite(arc.Z), arc.Z, 2.0)
    store.set_meta("history", history)
    return RunResult(problem, X, Z, arc.cv, evs, history, state["n_eval"], state["n_computed"],
                     time.perf_counter() - t_start, verdict(stopped[0]))  # fmt: skip
