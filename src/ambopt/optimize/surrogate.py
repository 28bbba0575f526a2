"""Surrogate-assisted multi-objective search (the bi-level loop of the reference's § 10.2).

The loop (``surrogate_search``) spends a budget of true evaluations:

1. a Latin-hypercube design of experiments of ``initial`` designs (``latin_hypercube``),
   evaluated truly; with cheap constraints, drawn from larger hypercubes screened by
   them (``screened_start``: no true evaluation of a design that violates one);
2. Kriging models (``Kriging``) of every normalized objective, trained on the designs that
   reached it, and of the staged constraint violation CV, trained on all;
3. NSGA-II on the models' predicted means, started from the true non-dominated designs and
   the previous iteration's population, with predicted feasibility μ_CV ≤ ½ and the
   problem's cheap constraints, if it has any, evaluated truly on every inner design;
4. ``batch`` infill designs (``select_infill``): greedy hypervolume improvement of the
   optimistic prediction μ − κσ over the true front, weighed by the predicted probability
   of feasibility, each pick added to the front at its mean (the "Kriging believer") and
   excluding the candidates within ``SPREAD`` of it, and the candidate of largest
   predicted uncertainty when none improves it.  ``local_share`` of the batch is picked
   among perturbations of the true front's designs (where the violation model has data),
   the rest from the inner search's final population; only candidates that satisfy the
   cheap constraints are eligible, and a batch left short is filled with screened
   perturbations of the front;
5. true evaluation of the infill through the staged evaluator and the store (a design
   that fails a stage, stability or levitation, costs milliseconds there and teaches the
   CV model), retraining, until the budget is spent.

A search that has found no feasible design when half its budget is spent says so (the
iteration's ``note``) and changes strategy: the rest of the budget goes to a genetic
search on the true evaluations (NSGA-II under constraint domination, started from the
least violating designs and screened by the cheap constraints), which climbs the staged
violation stage by stage where the violation model, with its jumps at every stage
boundary, led the infill astray.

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
    "screened_start",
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


#: the diagonals tried in turn when a Gaussian-process fit meets a kernel matrix that is
#: not positive definite (scikit-learn's default 1e-10 first, so that a fit that works is
#: the same fit)
JITTER = (1e-10, 1e-8, 1e-6, 1e-4)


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
        for alpha in JITTER:  # a near-singular kernel matrix (designs close together at a
            # short length scale) gets a larger diagonal, never an end of the run
            try:
                with warnings.catch_warnings():  # a hyperparameter at its bound is no error
                    warnings.simplefilter("ignore", ConvergenceWarning)
                    fit = GaussianProcessRegressor(kernel, alpha=alpha, normalize_y=True,
                                                   random_state=self.seed,
                                                   n_restarts_optimizer=2 if first else 0,
                                                   ).fit(U[idx], y[idx])  # fmt: skip
                    gp = fit
                    if idx.size < len(U):  # the posterior on every design
                        gp = GaussianProcessRegressor(fit.kernel_, alpha=alpha,
                                                      normalize_y=True,
                                                      optimizer=None).fit(U, y)  # fmt: skip
            except (np.linalg.LinAlgError, ValueError):
                if alpha == JITTER[-1]:
                    raise
                continue
            self.kernel, self.gp = fit.kernel_, gp
            return self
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
    weight: NDArray | None = None,
    U: NDArray | None = None,
    min_distance: float = 0.0,
) -> list[int]:
    """Greedy batch infill by hypervolume improvement of the optimistic prediction.

    Pick j maximizes w_j (HV(front ∪ {μ_j − κσ_j}) − HV(front)) over the eligible
    candidates, w_j the predicted probability that j is feasible (1 without a violation
    model); μ_j then joins the front (the Kriging believer) and the next pick is made.
    When no candidate improves the front, the one of largest w_j Σσ (the predicted
    uncertainty) is taken instead.  A pick makes the candidates within ``min_distance`` of
    it (max-norm in the unit cube ``U``) ineligible for the rest of the batch, so a
    batch spreads over the regions that promise improvement rather than spending itself
    on one (local penalization in its simplest form; González et al. 2016).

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
    weight : ndarray, optional
        Probability of feasibility of each candidate, shape (m,) (default 1).
    U : ndarray, optional
        The candidates in the unit cube, shape (m, d); needed for ``min_distance``.
    min_distance : float, default 0
        Exclusion radius around each pick (max-norm, unit cube).

    Returns
    -------
    list of int
        The chosen candidates, at most ``q`` (fewer when fewer are eligible).
    """
    opt = mean - kappa * std
    w = np.ones(len(mean)) if weight is None else np.asarray(weight, dtype=float)
    P = np.asarray(front, dtype=float).reshape(-1, mean.shape[1])
    free = set(np.flatnonzero(eligible).tolist())
    chosen: list[int] = []
    while free and len(chosen) < q:
        base = hypervolume_of(P, ref)
        best, pick = 1e-12, None
        for j in sorted(free):
            gain = w[j] * (hypervolume_of(np.vstack([P, opt[j]]), ref) - base)
            if gain > best:
                best, pick = gain, j
        if pick is None:
            pick = max(sorted(free), key=lambda j: float(w[j] * np.sum(std[j])))
        chosen.append(pick)
        free.discard(pick)
        if U is not None and min_distance > 0:
            near = np.flatnonzero(np.max(np.abs(U - U[pick]), axis=1) < min_distance)
            free.difference_update(near.tolist())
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
    on_iteration: Callable[..., bool | None] | None = None,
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
        Called with the iteration (0: the initial design), the archive and a note (a
        change of strategy, else "") after each; a true return value ends the search
        there (a convergence criterion).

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
    X = latin_hypercube(n0, lower, upper, seed) if cheap is None else screened_start(
        n0, lower, upper, seed, cheap)  # fmt: skip
    if not len(X):  # no design satisfies the cheap constraints (the one case where designs
        # that violate them are evaluated): the store then says why each fails
        X = latin_hypercube(n0, lower, upper, seed)
    Z, cv = evaluate(X)
    arc = Archive(X, (X - lower) / span, Z, cv)
    if on_iteration and on_iteration(0, arc, ""):
        return arc
    models = [Kriging(d, seed + 7 * k) for k in range(n_obj)]
    cv_model = Kriging(d, seed + 997)
    prev: NDArray | None = None
    it = 0
    while len(arc.U) < budget:
        it += 1
        q = min(int(settings.batch), budget - len(arc.U))
        if not np.any(arc.cv <= 0) and len(arc.U) >= budget / 2:
            note = (f"no feasible design in {len(arc.U)} true evaluations, half the budget: "
                    "the rest goes to a genetic search on true evaluations")  # fmt: skip
            return _true_search(arc, evaluate, lower, upper, budget, population, seed, cheap,
                                it - 1, note, on_iteration)  # fmt: skip
        with one_blas_thread():
            pick, C, prev = _iteration(arc, models, cv_model, cheap, lower, span, prev,
                                       settings, population, seed + it, q, rng)  # fmt: skip
        Cn = C[pick] if pick else C[:0]
        if len(Cn) < q:  # too few eligible candidates: screened fresh designs fill the batch
            Cn = np.vstack([Cn, _fill(arc, Cn, q - len(Cn), cheap, lower, span, rng)])
        if not len(Cn):
            break  # no design satisfies the cheap constraints: nothing left to evaluate
        Xn = lower + Cn * span
        Zn, cvn = evaluate(Xn)
        arc = Archive(np.vstack([arc.X, Xn]), np.vstack([arc.U, Cn]), np.vstack([arc.Z, Zn]),
                      np.concatenate([arc.cv, cvn]))  # fmt: skip
        if on_iteration and on_iteration(it, arc, ""):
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
    fresh = _nearest(C, arc.U) > 1e-9
    if cheap is not None:  # never a true evaluation of a design that violates one
        fresh &= np.all(np.asarray(cheap(lower + C * span)) <= 0, axis=1)
    if not objectives:
        mu, sd = cv_model.predict(C, std=True)
        order = np.argsort(mu - float(settings.kappa) * sd, kind="stable")
        return [int(j) for j in order if fresh[j]][:q], C, C
    inner_pop = C
    share = float(getattr(settings, "local_share", 0.0))
    if share > 0 and np.any(done):  # candidates around the true front's designs
        L = _local_candidates(arc, done, cheap, lower, span, rng, 20 * q)
        C = np.vstack([C, L])
        fresh = np.concatenate([fresh, np.ones(len(L), dtype=bool)])
    local = np.arange(len(C)) >= len(inner_pop)
    mean = np.empty((len(C), n_obj))
    std = np.empty((len(C), n_obj))
    for k, m in enumerate(models):
        mean[:, k], std[:, k] = m.predict(C, std=True)
    eligible = fresh.copy()
    weight = None
    if use_cv:
        from scipy.stats import norm

        mu_cv, sd_cv = cv_model.predict(C, std=True)
        eligible &= mu_cv <= 0.5
        weight = norm.cdf((0.5 - mu_cv) / np.maximum(sd_cv, 1e-9))
    if not np.any(eligible):  # nothing predicted feasible: the fresh candidates
        eligible = fresh.copy()
    front = arc.Z[done][_nondominated(arc.Z[done])] if np.any(done) else arc.Z[:0]
    kappa = float(settings.kappa)
    q_local = min(int(q * share + 0.5), int(np.sum(eligible & local)))
    pick = select_infill(mean, std, eligible & local, front, q_local, kappa, weight=weight,
                         U=C, min_distance=SPREAD)  # fmt: skip
    if pick:  # the local picks join the front at their means; they and their neighbours
        # within SPREAD are not picked again
        front = np.vstack([front, mean[pick]])
        for j in pick:
            eligible &= np.max(np.abs(C - C[j]), axis=1) >= SPREAD
    pick += select_infill(mean, std, eligible & ~local, front, q - len(pick), kappa,
                          weight=weight, U=C, min_distance=SPREAD)  # fmt: skip
    return pick, C, inner_pop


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


#: exclusion radius around each infill pick of a batch (max-norm, unit cube): 8 % of every
#: variable's range.  On the ch. 8 study, seed 1, 400 true evaluations: 0.02 → archive
#: hypervolume 1.176 (front 7), 0.08 → 1.225 (13), 0.15 → 1.217 (16); docs/optimization.md
SPREAD = 0.08


def _violation(cheap: Callable[[NDArray], NDArray], X: NDArray) -> NDArray:
    """Σ max(g, 0) of the cheap constraints of designs X: 0 where every one holds."""
    if not len(X):
        return np.zeros(0)
    return np.sum(np.maximum(np.asarray(cheap(X), dtype=float), 0.0), axis=1)


def _nearest(U: NDArray, ref: NDArray) -> NDArray:
    """Max-norm distance of each row of U to the nearest row of ``ref`` (unit cube)."""
    return np.min(np.max(np.abs(U[:, None, :] - ref[None, :, :]), axis=2), axis=1)


def _maximin(U: NDArray, n: int, keep: NDArray | None = None) -> NDArray:
    """Indices of ``n`` rows of U chosen greedily, each the farthest (max-norm) from those
    already chosen and from the rows of ``keep``: a spread subset."""
    if len(U) <= n:
        return np.arange(len(U))
    ref = np.zeros((0, U.shape[1])) if keep is None else keep
    if len(ref):
        dist = _nearest(U, ref)
        first = int(np.argmax(dist))
    else:
        dist = np.full(len(U), np.inf)
        first = 0
    chosen = [first]
    dist = np.minimum(dist, np.max(np.abs(U - U[first]), axis=1))
    while len(chosen) < n:
        j = int(np.argmax(dist))
        chosen.append(j)
        dist = np.minimum(dist, np.max(np.abs(U - U[j]), axis=1))
    return np.array(chosen)


def _screened(cheap, lower, span, U0: NDArray, n: int, rng, rounds: int = 60) -> NDArray:
    """Up to ``n`` designs (unit cube) that satisfy the cheap constraints, found without a
    true evaluation: those of U0 that do, then a (μ + λ) evolution on the cheap violation
    from its least violating rows (Gaussian steps of 5 % of the box, 20 parents, 100
    children a round, at most ``rounds`` rounds)."""
    d = span.size
    V = _violation(cheap, lower + U0 * span)
    found = [U0[V <= 0]]
    count = int(np.sum(V <= 0))
    P, PV = U0, V
    for _ in range(rounds):
        if count >= n:
            break
        best = np.argsort(PV, kind="stable")[:20]
        par = P[best]
        kids = np.clip(par[rng.integers(0, len(par), 100)] + rng.normal(0, 0.05, (100, d)),
                       0.0, 1.0)  # fmt: skip
        KV = _violation(cheap, lower + kids * span)
        found.append(kids[KV <= 0])
        count += int(np.sum(KV <= 0))
        P, PV = np.vstack([par, kids]), np.concatenate([PV[best], KV])
    F = np.unique(np.vstack(found), axis=0)
    return F


def screened_start(n: int, lower: NDArray, upper: NDArray, seed: int,
                   cheap: Callable[[NDArray], NDArray]) -> NDArray:  # fmt: skip
    """The start of a search with cheap constraints: ``n`` designs that satisfy them,
    spread over the feasible part of the box.

    Latin hypercubes of 4 n designs (up to 8, their seeds drawn from ``seed``) are
    screened by the constraints until n pass; when fewer pass, a cheap evolution from the
    least violating designs finds more.  Of the passing designs a greedy max-min subset of n is
    kept.  No true evaluation is spent.

    Parameters
    ----------
    n : int
        Number of designs.
    lower, upper : ndarray
        The box, shape (d,).
    seed : int
        Seed.
    cheap : callable
        The cheap constraints of designs X, shape (m, c), ≤ 0 feasible.

    Returns
    -------
    ndarray
        Shape (k, d), k ≤ n (fewer only when the cheap search finds fewer: an empty array
        when no design it tried satisfies the constraints).
    """
    span = upper - lower
    pool = []
    seeds = np.random.default_rng(seed).integers(0, 2**31 - 1, 8)  # apart for near seeds
    for r in range(8):
        U = (latin_hypercube(4 * n, lower, upper, int(seeds[r])) - lower) / span
        V = _violation(cheap, lower + U * span)
        pool.append((U, V))
        if sum(int(np.sum(v <= 0)) for _, v in pool) >= n:
            break
    U = np.vstack([u for u, _ in pool])
    V = np.concatenate([v for _, v in pool])
    ok = U[V <= 0]
    if len(ok) < n:
        order = np.argsort(V, kind="stable")
        ok = _screened(cheap, lower, span, U[order[: 4 * n]], n, np.random.default_rng(seed))
    return lower + ok[_maximin(ok, n)] * span


def _local_candidates(arc, done, cheap, lower, span, rng, n: int) -> NDArray:
    """``n`` perturbations (unit cube) of the true front's designs, half by 2 % and half by
    5 % of the box (Gaussian), that satisfy the cheap constraints and were not evaluated:
    the exploiting share of a batch (``local_share``), where the violation model has
    data and a design is most likely feasible."""
    d = span.size
    base = arc.U[done][_nondominated(arc.Z[done])]
    sig = np.where(np.arange(n) % 2 == 0, 0.02, 0.05)[:, None]
    U = np.clip(base[rng.integers(0, len(base), n)] + sig * rng.standard_normal((n, d)),
                0.0, 1.0)  # fmt: skip
    if cheap is not None:
        U = U[_violation(cheap, lower + U * span) <= 0]
    if not len(U):
        return U.reshape(0, d)
    return np.unique(U[_nearest(U, arc.U) > 1e-9], axis=0)


def _fill(arc, chosen: NDArray, q: int, cheap, lower, span, rng) -> NDArray:
    """``q`` fresh designs (unit cube) for a batch that the infill left short: screened
    perturbations of the true front's designs (or of the least violating ones), spread
    away from those evaluated and chosen."""
    d = span.size
    feas = arc.cv <= 0
    done = np.all(np.isfinite(arc.Z), axis=1) & feas
    base = arc.U[done][_nondominated(arc.Z[done])] if np.any(done) else arc.U[
        np.argsort(arc.cv, kind="stable")[:20]]  # fmt: skip
    U0 = np.clip(base[rng.integers(0, len(base), 20 * q)]
                 + rng.normal(0, 0.05, (20 * q, d)), 0.0, 1.0)  # fmt: skip
    if cheap is None:
        C = np.unique(U0, axis=0)
    else:
        C = _screened(cheap, lower, span, U0, 4 * q, rng)
    if not len(C):
        return C.reshape(0, d)
    old = np.vstack([arc.U, chosen])
    C = C[_nearest(C, old) > 1e-9]
    return C[_maximin(C, q, old)] if len(C) else C.reshape(0, d)


class _UnitProblem(Problem):
    """The true problem on the unit cube, for ``_true_search``'s ask-and-tell loop."""

    def __init__(self, d: int, n_obj: int) -> None:
        super().__init__(n_var=d, n_obj=n_obj, n_ieq_constr=1, xl=0.0, xu=1.0)


def _true_search(arc, evaluate, lower, upper, budget, population, seed, cheap, it, note,
                 on_iteration) -> Archive:  # fmt: skip
    """The rest of the budget to NSGA-II on true evaluations (module docstring), started
    from the least violating designs of the archive; a design that violates a cheap
    constraint is scored without a true evaluation (violation = the largest staged one
    seen + 1, plus its cheap violation), so none is spent on it.  ``it`` is the last
    iteration reported; each generation that evaluates designs is reported as the next,
    the first of them with ``note``."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator as PymooEvaluator
    from pymoo.problems.static import StaticProblem

    span = upper - lower
    d, n_obj = lower.size, arc.Z.shape[1]
    problem = _UnitProblem(d, n_obj)
    init = arc.U[np.argsort(arc.cv, kind="stable")[:population]]
    top = float(np.max(arc.cv[arc.cv < 1e3], initial=1.0)) + 1.0
    algo = NSGA2(pop_size=population, sampling=init, eliminate_duplicates=True)
    algo.setup(problem, seed=seed, termination=("n_gen", 10**9), verbose=False)
    first, idle = True, 0
    while len(arc.U) < budget:
        pop = algo.ask()
        U = np.clip(pop.get("X"), 0.0, 1.0)
        F = np.full((len(U), n_obj), 2.0)
        G = np.zeros(len(U))
        seen = {tuple(u) for u in np.round(arc.U, 12)}
        fresh = np.array([tuple(u) not in seen for u in np.round(U, 12)], dtype=bool)
        if first:  # the start: the archive's own designs, scored as evaluated
            fresh[:] = False
        cheap_v = _violation(cheap, lower + U * span) if cheap is not None else np.zeros(len(U))
        run = np.flatnonzero(fresh & (cheap_v <= 0))[: budget - len(arc.U)]
        if len(run):
            Zn, cvn = evaluate(lower + U[run] * span)
            arc = Archive(np.vstack([arc.X, lower + U[run] * span]), np.vstack([arc.U, U[run]]),
                          np.vstack([arc.Z, Zn]), np.concatenate([arc.cv, cvn]))  # fmt: skip
        index = {tuple(u): k for k, u in enumerate(np.round(arc.U, 12))}
        for j, u in enumerate(np.round(U, 12)):
            k = index.get(tuple(u))
            if k is not None:
                F[j] = np.where(np.isfinite(arc.Z[k]), arc.Z[k], 2.0)
                G[j] = arc.cv[k]
            else:  # not evaluated: a cheap violation, or past the budget
                G[j] = top + (cheap_v[j] if cheap_v[j] > 0 else 1.0)
        PymooEvaluator().eval(StaticProblem(problem, F=F, G=G[:, None]), pop)
        algo.tell(infills=pop)
        idle = 0 if len(run) or first else idle + 1
        if len(run):
            it += 1
            if on_iteration and on_iteration(it, arc, note):
                break
            note = ""
        first = False
        if idle >= 50:  # 50 generations without a new design: the population has collapsed
            break
    return arc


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
