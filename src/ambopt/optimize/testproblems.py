"""Analytic test problems with the evaluator interface (``base = "analytic:NAME"``).

ZDT1–3 (Zitzler, Deb & Thiele 2000; 30 variables in [0, 1]), DTLZ2 (Deb et al. 2002;
three objectives, 12 variables) and TNK (Tanaka 1995; two variables, two constraints)
return an ``Evaluation`` like the rotordynamic evaluator, so the algorithms, the runners,
the store and resuming can be tested and benchmarked without a rotor.  ``delay_s`` adds
a sleep per evaluation (to test killing a run mid-generation).
"""

from __future__ import annotations

import math
import time

import numpy as np

from .evaluate import Evaluation

__all__ = ["ANALYTIC", "AnalyticEvaluator"]


def _zdt(x: np.ndarray, kind: int) -> tuple[list[float], list[float]]:
    f1 = float(x[0])
    g = 1.0 + 9.0 * float(np.sum(x[1:])) / (x.size - 1)
    if kind == 1:
        h = 1.0 - math.sqrt(f1 / g)
    elif kind == 2:
        h = 1.0 - (f1 / g) ** 2
    else:
        h = 1.0 - math.sqrt(f1 / g) - (f1 / g) * math.sin(10 * math.pi * f1)
    return [f1, g * h], []


def _tnk(x: np.ndarray) -> tuple[list[float], list[float]]:
    x1, x2 = float(x[0]), float(x[1])
    c1 = -(x1**2 + x2**2 - 1.0 - 0.1 * math.cos(16 * math.atan2(x1, x2)))  # ≤ 0
    c2 = (x1 - 0.5) ** 2 + (x2 - 0.5) ** 2 - 0.5  # ≤ 0
    return [x1, x2], [c1, c2]


def _dtlz2(x: np.ndarray) -> tuple[list[float], list[float]]:
    g = float(np.sum((x[2:] - 0.5) ** 2))
    a, b = 0.5 * math.pi * x[0], 0.5 * math.pi * x[1]
    r = 1.0 + g
    return [r * math.cos(a) * math.cos(b), r * math.cos(a) * math.sin(b), r * math.sin(a)], []


ANALYTIC = {
    "zdt1": (30, 0.0, 1.0, lambda x: _zdt(x, 1)),
    "zdt2": (30, 0.0, 1.0, lambda x: _zdt(x, 2)),
    "zdt3": (30, 0.0, 1.0, lambda x: _zdt(x, 3)),
    "tnk": (2, 1e-12, math.pi, _tnk),
    "dtlz2": (12, 0.0, 1.0, _dtlz2),
}


class AnalyticEvaluator:
    """Evaluator of an analytic problem (picklable)."""

    def __init__(self, name: str, delay_s: float = 0.0) -> None:
        if name not in ANALYTIC:
            raise ValueError(f"unknown analytic problem {name!r} (one of {sorted(ANALYTIC)})")
        self.name = name
        self.delay_s = float(delay_s)

    @property
    def has_cheap_constraints(self) -> bool:
        """Whether the problem has constraints (TNK's: analytic, cheap to evaluate)."""
        return self.name == "tnk"

    def cheap_constraints(self, X) -> np.ndarray:
        """The constraints of designs X (rows), shape (n, c), ≤ 0 feasible: what a
        surrogate search evaluates truly inside its inner search."""
        return np.array([ANALYTIC[self.name][3](np.asarray(x, dtype=float))[1] for x in X],
                        dtype=float).reshape(len(X), -1)  # fmt: skip

    def __call__(self, x) -> Evaluation:
        t0 = time.perf_counter()
        if self.delay_s:
            time.sleep(self.delay_s)
        f, g = ANALYTIC[self.name][3](np.asarray(x, dtype=float))
        viol = {f"c{i + 1}": max(v, 0.0) for i, v in enumerate(g)}
        v = sum(viol.values())
        cv = v / (1.0 + v) + (1e-9 if v > 0 else 0.0)
        status = "infeasible" if v > 0 else "ok"
        values = {k: float(c) for k, c in zip(viol, g, strict=True)}
        return Evaluation([float(a) for a in x], f, values, viol, cv, "analytic", status, "",
                          time.perf_counter() - t0)  # fmt: skip


REFERENCES = {
    "zdt1": ((0.0, 1.0), (0.0, 1.0)),
    "zdt2": ((0.0, 1.0), (0.0, 1.0)),
    "zdt3": ((0.0, 1.0), (-0.8, 1.0)),
    "tnk": ((0.0, 1.1), (0.0, 1.1)),
    "dtlz2": ((0.0, 1.0), (0.0, 1.0), (0.0, 1.0)),
}


def analytic_problem_data(name: str) -> dict:
    """Variables and objectives of an analytic problem as problem-file data."""
    if name not in ANALYTIC:
        raise ValueError(f"unknown analytic problem {name!r} (one of {sorted(ANALYTIC)})")
    n, lo, hi, _ = ANALYTIC[name]
    return {
        "variables": [
            {"name": f"x{i + 1}", "paths": [f"x{i + 1}"], "lower": lo, "upper": hi}
            for i in range(n)
        ],
        "objectives": [
            {"name": f"f{k + 1}", "key": f"variables.x{k + 1}", "reference": list(ref)}
            for k, ref in enumerate(REFERENCES[name])
        ],
    }
