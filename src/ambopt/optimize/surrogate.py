"""Surrogate-assisted multi-objective search (the bi-level loop of the reference's § 10.2).

The loop (``surrogate_search``) spends a budget of true evaluations:

1. a Latin-hypercube design of experiments of ``initial`` designs (``latin_hypercube``),
   evaluated truly;
2. Kriging models (``Kriging``) of every normalized objective, trained on the designs that
   reached it, and of the staged constraint violation CV, trained on all;
3. NSGA-II on the models' predicted means, started from the true non-dominated designs and
   the previous iteration's population, with predicted feasibility μ_CV ≤ ½ and the
   problem's cheap constraints, if it has any, evaluated truly on every inner design;
4. ``batch`` infill designs from its final population (``select_infill``): greedy
   hypervolume improvement of the optimistic prediction μ − κσ over the true front, each
   pick added to the front at its mean (the "Kriging believer"), and the candidate of
   largest predicted uncertainty when none improves it;
5. true evaluation of the infill through the staged evaluator and the store (a design
   that fails a cheap stage, geometry or stability, costs milliseconds there and teaches
   the CV model), retraining, until the budget is spent.

Kriging: scikit-learn's Gaussian-process regressor with the kernel
σ_f² Matérn-5/2(ℓ₁…ℓ_d) + σ_l² (σ₀² + x·x′) + σ_n², i.e. an anisotropic stationary part,
a linear trend (universal Kriging with a linear basis: objectives such as mass or loss trend
across the box, and without it the mean falls back to a constant away from the data) and a
small nugget; inputs scaled to the unit cube, outputs standardized.  scikit-learn rather
than SMT: it is packaged on every platform (PyPI wheels and Debian), its kernels compose,
and its maximum-likelihood fit with restarts is the reference implementation; SMT's KRG is
the same model with a heavier dependency set.  The hyperparameters are fitted by maximum
likelihood on at most ``max_train`` designs (the best non-domination ranks), warm-started
from the previous iteration's; the posterior then conditions on every design.

Everything is seeded from the run's seed and computed with one BLAS thread, so a killed
run replays to the same designs and resumes to the same front.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from pymoo.core.problem import Problem

__all__ = [
    "Kriging",
    "hypervolume_of",
    "latin_hypercube",
    "select_infill",
    "surrogate_search",
    "with_budget",
]


def latin_hypercube(n: int, lower: NDArray, upper: NDArray, seed: int) -> NDArray:
    """A Latin-hypercube sample of ``n`` designs in a box (scipy's ``qmc``, seeded).

    Parameters
    ----------
    n : int
        Number of designs.
    lower, upper : ndarray
        The box, shape (d,), in the variables' units.
    seed : int
        Seed.

    Returns
    -------
    ndarray
        Shape (n, d): one design per row, every variable's range cut in n strata.
    """
    from scipy.stats import qmc

    u = qmc.LatinHypercube(d=lower.size, seed=np.random.default_rng(seed)).random(n)
    return lower + u * (upper - lower)


class Kriging:
    """A Gaussian-process model of one quantity on the unit cube (module docstring).

    Parameters
    ----------
    d : int
        Number of inputs.
    seed : int
        Seed of the likelihood restarts.
    """

    def __init__(self, d: int, seed: int) -> None:
        self.d = d
        self.seed = seed
        self.kernel = None  # the fitted kernel, warm start of the next fit
        self.gp = None

    def _kernel(self):
        from sklearn.gaussian_process.kernels import (
            ConstantKernel,
            DotProduct,
            Matern,
            WhiteKernel,
        )

        return (
            ConstantKernel(1.0, (1e-3, 1e3)) * Matern(np.ones(self.d), (1e-2, 1e2), nu=2.5)
            + ConstantKernel(0.1, (1e-4, 1e2)) * DotProduct(1.0, (1e-2, 1e2))
            + WhiteKernel(1e-6, (1e-10, 1e-2))
        )

    def fit(self, U: NDArray, y: NDArray, train: NDArray | None = None) -> Kriging:
        """Fit the hyperparameters on ``U[train]`` and condition on all of ``U``.

        Parameters
        ----------
        U : ndarray
            Inputs in the unit cube, shape (n, d).
        y : ndarray
            Values, shape (n,).
        train : ndarray of int, optional
            Rows for the likelihood fit (default all).

        Returns
        -------
        Kriging
            Itself.
        """
        import warnings

        from sklearn.exceptions import ConvergenceWarning
        from sklearn.gaussian_process import GaussianProcessRegressor

        idx = np.arange(len(U)) if train is None else np.asarray(train)
        first = self.kernel is None
        kernel = self._kernel() if first else self.kernel
        with warnings.catch_warnings():  # a hyperparameter at its bound is not an error
            warnings.simplefilter("ignore", ConvergenceWarning)
            fit = GaussianProcessRegressor(kernel, normalize_y=True, random_state=self.seed,
                                           n_restarts_optimizer=2 if first else 0,
                                           ).fit(U[idx], y[idx])  # fmt: skip
            self.kernel = fit.kernel_
            if idx.size == len(U):
                self.gp = fit
            else:
                self.gp = GaussianProcessRegressor(self.kernel, normalize_y=True,
                                                   optimizer=None).fit(U, y)  # fmt: skip
        return self

    def predict(self, U: NDArray, std: bool = False) -> Any:
        """Mean (and standard deviation) at ``U``, shape (m,) each."""
        return self.gp.predict(U, return_std=std)


def _front_2d(P: NDArray) -> NDArray:
    """Non-dominated points of a 2-D set, sorted by the first objective."""
    P = P[np.lexsort((P[:, 1], P[:, 0]))]
    keep = [0]
    for i in range(1, len(P)):
        if P[i, 1] < P[keep[-1], 1]:
            keep.append(i)
    return P[keep]


def hypervolume_of(P: NDArray, ref: float = 1.1) -> float:
    """Hypervolume dominated by a set of points (minimization) up to the reference point
    ``ref`` in every objective; exact sweep in 2-D, pymoo's algorithm otherwise.

    Parameters
    ----------
    P : ndarray
        Points, shape (n, k).
    ref : float, default 1.1
        Reference point coordinate.

    Returns
    -------
    float
        The hypervolume (0 for no point inside the reference box).
    """
    P = np.asarray(P, dtype=float)
    if P.size == 0:
        return 0.0
    P = P[np.all(P < ref, axis=1)]
    if not len(P):
        return 0.0
    if P.shape[1] == 2:
        F = _front_2d(P)
        widths = np.diff(np.append(F[:, 0], ref))
        return float(np.sum(widths * (ref - F[:, 1])))
    from pymoo.indicators.hv import HV

    return float(HV(ref_point=np.full(P.shape[1], ref))(P))


def select_infill(
    mean: NDArray,
    std: NDArray,
    eligible: NDArray,
    front: NDArray,
    q: int,
    kappa: float,
    ref: float = 1.1,
) -> list[int]:
    """Greedy batch infill by hypervolume improvement of the optimistic prediction.

    Pick j maximizes HV(front ∪ {μ_j − κσ_j}) − HV(front) over the eligible candidates;
    μ_j then joins the front (the Kriging believer) and the next pick is made.  When no
    candidate improves the front, the one of largest Σσ (the predicted uncertainty) is
    taken instead.

    Parameters
    ----------
    mean, std : ndarray
        Predicted normalized objectives and their standard deviations, shape (m, k).
    eligible : ndarray of bool
        Candidates that may be chosen (predicted feasible, not already evaluated).
    front : ndarray
        The true feasible non-dominated points, shape (p, k).
    q : int
        Number of picks.
    kappa : float
        Weight of the standard deviation in the optimistic prediction.
    ref : float, default 1.1
        Hypervolume reference point.

    Returns
    -------
    list of int
        The chosen candidates, at most ``q`` (fewer when fewer are eligible).
    """
    opt = mean - kappa * std
    P = np.asarray(front, dtype=float).reshape(-1, mean.shape[1])
    free = set(np.flatnonzero(eligible).tolist())
    chosen: list[int] = []
    while free and len(chosen) < q:
        base = hypervolume_of(P, ref)
        best, pick = 1e-12, None
        for j in sorted(free):
            gain = hypervolume_of(np.vstack([P, opt[j]]), ref) - base
            if gain > best:
                best, pick = gain, j
        if pick is None:
            pick = max(sorted(free), key=lambda j: float(np.sum(std[j])))
        chosen.append(pick)
        free.discard(pick)
        P = np.vstack([P, mean[pick]])
    return chosen


@dataclass(frozen=True)
class Archive:
    """Every design evaluated so far: the designs X (the variables' units, exactly as
    evaluated), their unit-cube inputs U, normalized objectives Z (NaN where a design did
    not reach an objective) and constraint violations cv."""

    X: NDArray
    U: NDArray
    Z: NDArray
    cv: NDArray


def _training_rows(Z: NDArray, cv: NDArray, n: int) -> NDArray:
    """At most ``n`` rows for a likelihood fit: the best ranks of a non-dominated sort on
    the objectives and the violation together (a missing objective counts as 1e3), so the
    model is most faithful near the front and the feasibility boundary."""
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    if len(Z) <= n:
        return np.arange(len(Z))
    key = np.where(np.isfinite(Z), Z, 1e3)
    key = np.column_stack([key, np.maximum(cv, 0.0)])
    ranks = NonDominatedSorting().do(key, n_stop_if_ranked=n)
    return np.sort(np.concatenate(ranks)[:n])


def surrogate_search(
    lower: NDArray,
    upper: NDArray,
    n_obj: int,
    evaluate: Callable[[NDArray], tuple[NDArray, NDArray]],
    settings: Any,
    population: int,
    seed: int,
    cheap: Callable[[NDArray], NDArray] | None = None,
    on_iteration: Callable[[int, Archive], bool | None] | None = None,
) -> Archive:
    """Run the bi-level loop of the module docstring.

    Parameters
    ----------
    lower, upper : ndarray
        The variables' box, shape (d,).
    n_obj : int
        Number of objectives.
    evaluate : callable
        True evaluation of designs X (rows, variables' units): returns normalized
        objectives (NaN where not reached), shape (n, n_obj), and violations (n,).
    settings : SurrogateConfig
        ``evaluations`` (budget), ``initial``, ``batch``, ``inner_generations``,
        ``kappa``, ``max_train``.
    population : int
        Inner NSGA-II population.
    seed : int
        The run's seed.
    cheap : callable, optional
        The problem's cheap constraints of designs X, shape (n, c), ≤ 0 feasible:
        evaluated truly inside the inner search.
    on_iteration : callable, optional
        Called with the iteration (0: the initial design) and the archive after each;
        a true return value ends the search there (a convergence criterion).

    Returns
    -------
    Archive
        Every design evaluated.
    """
    from ..threads import one_blas_thread

    d = lower.size
    span = upper - lower
    budget = int(settings.evaluations)
    n0 = initial_size(settings, d)
    rng = np.random.default_rng(seed)
    X = latin_hypercube(n0, lower, upper, seed)
    Z, cv = evaluate(X)
    arc = Archive(X, (X - lower) / span, Z, cv)
    if on_iteration and on_iteration(0, arc):
        return arc
    models = [Kriging(d, seed + 7 * k) for k in range(n_obj)]
    cv_model = Kriging(d, seed + 997)
    prev: NDArray | None = None
    it = 0
    while len(arc.U) < budget:
        it += 1
        q = min(int(settings.batch), budget - len(arc.U))
        with one_blas_thread():
            pick, C, prev = _iteration(arc, models, cv_model, cheap, lower, span, prev,
                                       settings, population, seed + it, q, rng)  # fmt: skip
        if not pick:  # every candidate already evaluated: sample the box afresh
            Cn = rng.random((q, d))
        else:
            Cn = C[pick]
        Xn = lower + Cn * span
        Zn, cvn = evaluate(Xn)
        arc = Archive(np.vstack([arc.X, Xn]), np.vstack([arc.U, Cn]), np.vstack([arc.Z, Zn]),
                      np.concatenate([arc.cv, cvn]))  # fmt: skip
        if on_iteration and on_iteration(it, arc):
            break
    return arc


def _iteration(arc, models, cv_model, cheap, lower, span, prev, settings, population, seed,
               q, rng):  # fmt: skip
    """One iteration's model fits, inner search and infill choice: (picks, candidates, the
    inner search's final population)."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize

    d = lower.size
    n_obj = len(models)
    train = _training_rows(arc.Z, arc.cv, int(settings.max_train))
    rows_of = [np.flatnonzero(np.isfinite(arc.Z[:, k])) for k in range(n_obj)]
    # the objectives are modelled once a few designs reach them; before, the search looks
    # for the feasible region on the violation model alone
    objectives = min(r.size for r in rows_of) >= 3
    if objectives:
        for k, (m, rows) in enumerate(zip(models, rows_of, strict=True)):
            m.fit(arc.U[rows], arc.Z[rows, k], np.searchsorted(rows, np.intersect1d(train, rows)))
    use_cv = bool(np.any(arc.cv > 0))
    if use_cv:
        # a design whose worker raised carries CV = 1e6 (the driver's mark), far above any
        # staged violation (at most the number of stages): cap it there, or that one
        # value would set the standardized model's scale
        staged = arc.cv[arc.cv < 1e3]
        cap = 1.0 + (float(staged.max()) if staged.size else 1.0)
        cv_model.fit(arc.U, np.minimum(arc.cv, cap), train)
    if not objectives and not use_cv:  # nothing to model yet: the caller samples afresh
        return [], arc.U[:0], prev
    n_cheap = cheap(lower[None, :]).shape[1] if cheap is not None else 0
    if objectives:
        inner = _InnerProblem(models, cv_model if use_cv else None, cheap, lower, span,
                              (1 if use_cv else 0) + n_cheap)  # fmt: skip
    else:
        inner = _InnerProblem([cv_model], None, cheap, lower, span, n_cheap)
    feas = arc.cv <= 0
    done = np.all(np.isfinite(arc.Z), axis=1) & feas
    init = arc.U[done][_nondominated(arc.Z[done])] if np.any(done) else arc.U[:0]
    if not objectives:  # the least violating designs seed the search for feasibility
        init = arc.U[np.argsort(arc.cv, kind="stable")[:population]]
    if prev is not None:
        init = np.vstack([init, prev])
    init = init[:population]
    if len(init) < population:
        init = np.vstack([init, rng.random((population - len(init), d))])
    res = minimize(inner, NSGA2(pop_size=population, sampling=init),
                   ("n_gen", int(settings.inner_generations)), seed=seed,
                   verbose=False)  # fmt: skip
    C = np.unique(res.pop.get("X"), axis=0)
    dist = np.min(np.max(np.abs(C[:, None, :] - arc.U[None, :, :]), axis=2), axis=1)
    fresh = dist > 1e-9
    if cheap is not None:
        fresh_ok = fresh & np.all(np.asarray(cheap(lower + C * span)) <= 0, axis=1)
        fresh = fresh_ok if np.any(fresh_ok) else fresh
    if not objectives:
        mu, sd = cv_model.predict(C, std=True)
        order = np.argsort(mu - float(settings.kappa) * sd, kind="stable")
        return [int(j) for j in order if fresh[j]][:q], C, C
    mean = np.empty((len(C), n_obj))
    std = np.empty((len(C), n_obj))
    for k, m in enumerate(models):
        mean[:, k], std[:, k] = m.predict(C, std=True)
    eligible = fresh.copy()
    if use_cv:
        eligible &= cv_model.predict(C) <= 0.5
    if not np.any(eligible):  # nothing predicted feasible: the fresh candidates
        eligible = fresh.copy()
    front = arc.Z[done][_nondominated(arc.Z[done])] if np.any(done) else arc.Z[:0]
    return select_infill(mean, std, eligible, front, q, float(settings.kappa)), C, C


class _InnerProblem(Problem):
    """The inner search's problem on the unit cube: the models' predicted means, the
    predicted violation μ_CV − ½ ≤ 0 and the cheap constraints evaluated truly."""

    def __init__(self, models, cv_model, cheap, lower, span, n_con) -> None:
        super().__init__(n_var=lower.size, n_obj=len(models), n_ieq_constr=n_con,
                         xl=0.0, xu=1.0)  # fmt: skip
        self.models, self.cv_model, self.cheap = models, cv_model, cheap
        self.lower, self.span = lower, span

    def _evaluate(self, U, out, *args, **kwargs):
        out["F"] = np.column_stack([m.predict(U) for m in self.models])
        g = []
        if self.cv_model is not None:
            g.append((self.cv_model.predict(U) - 0.5)[:, None])
        if self.cheap is not None:
            g.append(np.asarray(self.cheap(self.lower + U * self.span), dtype=float))
        if g:
            out["G"] = np.hstack(g)


def _nondominated(Z: NDArray) -> NDArray:
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    if not len(Z):
        return np.zeros(0, dtype=int)
    return np.atleast_1d(NonDominatedSorting().do(Z, only_non_dominated_front=True))


def initial_size(settings: Any, d: int) -> int:
    """Designs of the Latin-hypercube start: ``settings.initial``, default 11 d − 1 (Jones,
    Schonlau & Welch 1998), at most half of ``settings.evaluations`` (the other half for
    the infill), at least 3.  The run's settings record it, so a resume whose budget
    would change it is refused rather than replaying another start.

    Parameters
    ----------
    settings : SurrogateConfig
        The surrogate settings (``evaluations`` resolved).
    d : int
        Number of variables.

    Returns
    -------
    int
        The start's size.
    """
    return max(min(int(settings.initial or 11 * d - 1), int(settings.evaluations) // 2), 3)


def default_budget(population: int, generations: int) -> int:
    """The default budget of true evaluations: a tenth of a genetic search's.

    Parameters
    ----------
    population, generations : int
        The problem's genetic-search settings.

    Returns
    -------
    int
        ⌈population × generations / 10⌉, at least 4.
    """
    return max(math.ceil(population * generations / 10), 4)


def with_budget(settings: Any, population: int, generations: int) -> Any:
    """The surrogate settings with their budget resolved: ``evaluations`` as given, or
    `default_budget` of the genetic-search settings when unset.  The one place the
    driver, its run fingerprint and the progress line take the budget from.

    Parameters
    ----------
    settings : SurrogateConfig
        The problem's ``algorithm.surrogate``.
    population, generations : int
        The run's genetic-search settings (command-line overrides applied).

    Returns
    -------
    SurrogateConfig
        A copy with ``evaluations`` set (the same object when it was set).
    """
    if settings.evaluations is not None:
        return settings
    return settings.model_copy(update={"evaluations": default_budget(population, generations)})
