"""Convergence of a search: the archive of every non-dominated feasible design found so
far, its hypervolume after each generation, and a stopping rule on it.

A genetic search's population can lose a non-dominated design (crowding drops it, a
tournament misses it), so the population's hypervolume may fall while the search goes on;
the archive keeps every feasible design that no other found dominates, and its
hypervolume can only grow.  Its growth over the last ``window`` generations, relative to
its value,

    Δ = (HV_g − HV_{g−window}) / HV_g,

measures progress: the front has converged (to the search's resolution) when Δ stays below
``tolerance``.  This is pymoo's ``RobustTermination`` idea (a criterion must hold over a
period, not once) on an indicator that cannot fall; pymoo's own multi-objective criterion
watches the population's ideal and nadir points, which a constrained search with a
growing feasible set moves long after its front has stopped improving.

Hypervolumes are of the normalized objectives (0 at a problem's "best" reference, 1 at its
"worst"), with the reference point 1.1 in every objective, as everywhere in ambopt.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "DEFAULT_TOLERANCE",
    "DEFAULT_WINDOW",
    "ParetoArchive",
    "convergence_verdict",
    "relative_change",
]

#: relative growth of the archive's hypervolume below which a front counts as converged
DEFAULT_TOLERANCE = 1e-3
#: generations (or surrogate iterations) over which that growth is measured
DEFAULT_WINDOW = 20


@dataclass
class ParetoArchive:
    """Every feasible non-dominated design found so far, by its normalized objectives.

    Parameters
    ----------
    n_obj : int
        Number of objectives.
    ref : float, default 1.1
        Hypervolume reference point in every objective.
    """

    n_obj: int
    ref: float = 1.1
    Z: NDArray = field(init=False)

    def __post_init__(self) -> None:
        self.Z = np.zeros((0, self.n_obj))

    def add(self, Z: NDArray, cv: NDArray) -> None:
        """Merge designs: the feasible ones (``cv`` ≤ 0) with finite objectives join, and
        only the non-dominated points of the union stay (one copy of each point).

        Parameters
        ----------
        Z : ndarray
            Normalized objectives to minimize, shape (n, n_obj).
        cv : ndarray
            Constraint violations, shape (n,).
        """
        from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

        Z = np.asarray(Z, dtype=float).reshape(-1, self.n_obj)
        ok = (np.asarray(cv, dtype=float).ravel() <= 0) & np.all(np.isfinite(Z), axis=1)
        if not np.any(ok):
            return
        P = np.unique(np.vstack([self.Z, Z[ok]]), axis=0)
        keep = np.atleast_1d(NonDominatedSorting().do(P, only_non_dominated_front=True))
        self.Z = P[np.sort(keep)]

    @property
    def size(self) -> int:
        """Number of points in the archive."""
        return len(self.Z)

    def hypervolume(self) -> float:
        """Hypervolume of the archive up to the reference point (0 when empty)."""
        from .surrogate import hypervolume_of

        return hypervolume_of(self.Z, self.ref)


def relative_change(hv: list[float], window: int) -> float | None:
    """Relative growth of a hypervolume history over its last ``window`` entries.

    Parameters
    ----------
    hv : list of float
        Hypervolume after each generation, oldest first.
    window : int
        Generations to look back.

    Returns
    -------
    float or None
        (hv[-1] − hv[-1 − window]) / hv[-1]; None while the history is shorter than
        ``window`` + 1 or its last value is 0 (no feasible design yet).
    """
    if window < 1 or len(hv) <= window or hv[-1] <= 0:
        return None
    return float((hv[-1] - hv[-1 - window]) / hv[-1])


def convergence_verdict(hv: list[float], tolerance: float, window: int) -> dict[str, Any]:
    """Whether a hypervolume history has converged by the criterion of the module.

    Parameters
    ----------
    hv : list of float
        The archive's hypervolume after each generation.
    tolerance : float
        Relative growth below which the front counts as converged.
    window : int
        Generations over which the growth is measured.

    Returns
    -------
    dict
        ``converged`` (bool: the last ``window`` generations grew the archive by less
        than ``tolerance``), ``change`` (that growth, None when not yet defined),
        ``first_generation`` (the first generation at which the criterion held, None if
        never), ``tolerance``, ``window`` and ``hypervolume`` (the last value).
    """
    first = None
    for g in range(window + 1, len(hv) + 1):
        c = relative_change(hv[:g], window)
        if c is not None and c < tolerance:
            first = g
            break
    change = relative_change(hv, window)
    return {
        "converged": change is not None and change < tolerance,
        "change": change,
        "first_generation": first,
        "tolerance": tolerance,
        "window": window,
        "hypervolume": hv[-1] if hv else 0.0,
    }
