"""Staged evaluation of one design (reference § 8.1.3, Fig. 70).

The stages are the analysis pipeline's (``ambopt.pipeline.STAGES``, the same code and the
same results keys as ``ambopt analyze``): those the problem's objectives and constraints
read, with what they need, in the declared order — geometry (config, actuator
feasibility), build, stability (the transient plant's closed loop), levitation,
unbalance_transient (the operating point under gravity and static loads), losses, thermal,
sensitivity, and the linear analyses when a key reads them.  A design that violates a
constraint of a stage stops there: the later
stages are skipped and its constraint violation is

    CV = (number of stages not passed) + v / (1 + v),   v = Σ violation_i / scale_i

(counted from the stage that failed) so a design that got further is always better, and
within a stage a smaller violation is better (the search still learns from it).  A stage
that raises scores just below its own violations: (stages not passed) + 0.999.  Any
exception or non-finite number makes the design infeasible at that stage with the reason
recorded.  The function never raises.
"""

from __future__ import annotations

import hashlib
import json
import math
import time
import tomllib
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .. import pipeline
from ..config.loader import ConfigError, _set_paths, parse_config
from .expr import evaluate as eval_expr
from .problem import ProblemConfig, lookup

__all__ = ["Evaluation", "Evaluator", "StageFailedError"]


@dataclass
class Evaluation:
    """Outcome of one design."""

    x: list[float]
    objectives: list[float]  # in the problem's sense (not negated)
    constraints: dict[str, float]  # value of each constraint key (worst match)
    violations: dict[str, float]  # ≥ 0, in units of the constraint's scale
    cv: float  # aggregated constraint violation (0: feasible)
    stage: str  # last stage passed ("" if none)
    status: str  # "ok", "infeasible", "failed"
    reason: str = ""
    seconds: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def feasible(self) -> bool:
        """No violation at any stage."""
        return self.cv <= 0.0

    def to_dict(self) -> dict[str, Any]:
        """JSON form."""
        return {
            "x": self.x,
            "objectives": self.objectives,
            "constraints": self.constraints,
            "violations": self.violations,
            "cv": self.cv,
            "stage": self.stage,
            "status": self.status,
            "reason": self.reason,
            "seconds": self.seconds,
            "extra": self.extra,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> Evaluation:
        """Inverse of ``to_dict``."""
        return cls(**d)


def _finite(v: Any) -> bool:
    return isinstance(v, int | float | bool | np.floating | np.integer) and math.isfinite(float(v))


class Evaluator:
    """Callable evaluator of a problem (picklable: it holds data, not models).

    Parameters
    ----------
    problem
        The validated problem.
    base_path
        Its base config file.
    """

    def __init__(self, problem: ProblemConfig, base_path: str | Path) -> None:
        self.problem = problem
        self.base_path = str(base_path)
        self._base: dict[str, Any] | None = None
        self.stages = pipeline.plan(problem.stages_read(), parse_config(self.base_data(), "base"))
        # the results keys this problem reads: a stage may skip work no verdict needs
        self._wanted = frozenset(
            [c.key for c in problem.constraints] + [o.key for o in problem.objectives]
        )

    # ------------------------------------------------------------------ configs
    def base_data(self) -> dict[str, Any]:
        """The base config as TOML data with the problem's fixed overrides."""
        if self._base is None:
            data = tomllib.loads(Path(self.base_path).read_text(encoding="utf-8"))
            if self.problem.overrides:
                data = _set_paths(data, self._expand(data, self.problem.overrides), "overrides")
            self._base = data
        return self._base

    def fingerprint(self) -> dict[str, str]:
        """The SHA-256 of the base config's content with the problem's overrides (its
        parsed TOML as canonical JSON: an edited value changes it, a comment does not);
        part of a run's settings, so that a resume after an edit is refused."""
        text = json.dumps(self.base_data(), sort_keys=True, separators=(",", ":"))
        return {"base_config_sha256": hashlib.sha256(text.encode()).hexdigest()}

    @staticmethod
    def _expand(data: dict[str, Any], paths: dict[str, Any]) -> dict[str, Any]:
        """Expand '*' in dotted paths against the data's lists."""
        out: dict[str, Any] = {}
        for path, value in paths.items():
            todo = [([], path.split("."))]
            while todo:
                done, rest = todo.pop()
                if not rest:
                    out[".".join(done)] = value
                    continue
                head, tail = rest[0], rest[1:]
                if head == "*":
                    node: Any = data
                    for k in done:
                        node = node[int(k)] if isinstance(node, list) else node.get(k, {})
                    n = len(node) if isinstance(node, list) else 0
                    todo.extend(([*done, str(i)], tail) for i in range(n))
                else:
                    todo.append(([*done, head], tail))
        return out

    def values(self, x: list[float]) -> dict[str, float]:
        """Named variable values (integers rounded)."""
        vals = {}
        for v, xi in zip(self.problem.variables, x, strict=True):
            vals[v.name] = float(round(xi)) if v.type == "int" else float(xi)
        return vals

    def config(self, x: list[float], phase: str = "operation"):
        """The validated system config of a design (``phase``: levitation or operation)."""
        vals = self.values(x)
        sets: dict[str, Any] = {}
        for v in self.problem.variables:
            if v.applies_to in ("all", phase):
                val = vals[v.name] * v.scale
                for p in v.paths:
                    sets[p] = int(val) if v.type == "int" and v.scale == 1.0 else val
        for d in self.problem.derived:
            if d.applies_to in ("all", phase):
                val = eval_expr(d.expression, vals)
                for p in d.paths:
                    sets[p] = val
        base = self.base_data()
        data = _set_paths(base, self._expand(base, sets), "design")  # base left as it is
        return parse_config(data, "design")

    # ------------------------------------------------------------------ evaluation
    def __call__(self, x: list[float]) -> Evaluation:
        """Evaluate a design vector; never raises."""
        return self.evaluate(x)[0]

    def evaluate(self, x: list[float]) -> tuple[Evaluation, dict[str, Any]]:
        """Evaluate a design vector; never raises.  Returns the evaluation (which keeps the
        declared keys of its results, the bearings apart) and every results section the
        stages wrote (histories and the bearings included)."""
        t0 = time.perf_counter()
        x = [float(v) for v in x]
        results: dict[str, Any] = {"variables": self.values(x)}
        passed = ""
        status, reason = "ok", ""
        viol: dict[str, float] = {}
        cons: dict[str, float] = {}
        extra: dict[str, Any] = {}
        run: pipeline.Run | None = None
        n_st = len(self.stages)
        cv = 0.0
        seconds: dict[str, float] = {}
        extra["stage_seconds"] = seconds  # per stage, stored with the evaluation
        for k, name in enumerate(self.stages):
            stage = pipeline.stage_named(name)
            t_stage = time.perf_counter()
            try:
                if run is None:  # the design's config(s): part of the first stage
                    run = pipeline.Run(
                        self.config(x, "operation"),
                        self.config(x, "levitation") if self.problem.two_stage else None,
                        self._wanted,
                    )
                    run.results = results
                stage.run(run)
                why = stage.verdict(run) if stage.verdict is not None else None
                if why:
                    raise StageFailedError(why)
                if name == "geometry":
                    extra["actuator_violations"] = [
                        f"{b['name']}.{c['name']}" for b in results["bearings"]
                        for c in b.get("constraints") or [] if not c["satisfied"]
                    ]  # fmt: skip
                v_stage = self._check(name, results, cons, viol)
                seconds[name] = time.perf_counter() - t_stage
            except Exception as exc:
                seconds[name] = time.perf_counter() - t_stage
                status = "failed"
                msg = (exc.report() if isinstance(exc, ConfigError) else str(exc)
                       if isinstance(exc, StageFailedError)
                       else f"{type(exc).__name__}: {exc}")  # fmt: skip
                reason = f"{name}: {msg}"
                extra["traceback"] = traceback.format_exc(limit=3)[-2000:]
                cv = float(n_st - 1 - k) + 0.999  # worse than any violation of this stage
                break
            if v_stage is not None and v_stage > 0:
                status = "infeasible"
                bad = [n for n, v in viol.items() if v > 0]
                reason = f"{name}: violates {', '.join(bad)}"
                cv = float(n_st - k - 1) + v_stage / (1.0 + v_stage) + 1e-9
                break
            passed = name
        reached = self.stages.index(passed) if passed else -1
        objs = []
        for o in self.problem.objectives:
            val = math.nan
            if status == "ok" or self.stages.index(pipeline.stage_of(o.key)) <= reached:
                val = self._reduce(lookup(results, o.key), o.reduce)
            objs.append(val)
        if status == "ok" and not all(math.isfinite(v) for v in objs):
            status, reason = "failed", "non-finite objective"
            cv = 0.999
        kept = pipeline.prune({k: v for k, v in results.items() if k != "bearings"},
                              pipeline.declared_keys())  # fmt: skip
        extra["results"] = {"variables": results["variables"], **kept}
        e = Evaluation(x, objs, cons, viol, cv, passed, status, reason,
                       time.perf_counter() - t0, _jsonable(extra))  # fmt: skip
        return e, results

    # ------------------------------------------------------------------ cheap constraints
    def cheap_specs(self) -> list:
        """The problem's closed-form constraints: those of the geometry stage that read
        the actuators' geometric feasibility (``bearings.*.constraints.…``) or the
        variables; what a surrogate search evaluates exactly (``cheap_constraints``)."""
        if not self.stages or self.stages[0] != "geometry":
            return []
        return [c for c in self.problem.constraints
                if pipeline.stage_of(c.key) == "geometry"
                and (c.key.startswith("variables.") or ".constraints." in c.key)]  # fmt: skip

    @property
    def has_cheap_constraints(self) -> bool:
        """Whether the problem has closed-form constraints (``cheap_specs``)."""
        return bool(self.cheap_specs())

    def cheap_constraints(self, X) -> np.ndarray:
        """The closed-form constraints of designs X (rows), ≤ 0 where satisfied: per
        ``cheap_specs`` item (value − limit, or limit − value for ``>=``, over its scale;
        0 or 1 for ``op = "true"``), and a last column, 0 when the design's config and
        actuators can be built and 1 when they cannot (then every column is 1).  The
        geometry stage's verdict on these constraints, without its circuit solutions
        (a design whose circuit the geometry stage cannot solve passes here and fails
        there, in milliseconds): about half a millisecond a design, mostly the config's
        validation.

        Parameters
        ----------
        X : array_like
            Designs, shape (n, n_var), in the variables' units.

        Returns
        -------
        ndarray
            Shape (n, len(cheap_specs()) + 1).
        """
        specs = self.cheap_specs()
        out = np.ones((len(X), len(specs) + 1))
        for i, x in enumerate(X):
            x = [float(v) for v in x]
            try:
                run = pipeline.Run(self.config(x, "operation"), None, self._wanted)
                if self.problem.two_stage:  # the levitation config must be valid too
                    self.config(x, "levitation")
                acts = run.actuators()
                results: dict[str, Any] = {"variables": self.values(x), "bearings": [
                    {"name": b.name,
                     "constraints": [c.to_dict() for c in acts[b.name].constraints()]
                     if b.name in acts else []} for b in run.config.bearings]}  # fmt: skip
            except Exception:  # an impossible design: every column violated
                continue
            for j, c in enumerate(specs):
                _value, signed = _measure(c, lookup(results, c.key))
                if signed is not None:  # missing or non-finite: violated (1)
                    out[i, j] = signed
            out[i, -1] = 0.0
        return out

    @staticmethod
    def _reduce(vals: list[Any], how: str) -> float:
        nums = [float(v) for v in vals if _finite(v)]
        if not nums or len(nums) < len(vals):
            return math.nan
        return {"sum": sum, "max": max, "min": min, "mean": lambda a: sum(a) / len(a)}[how](nums)

    def _check(self, stage: str, results, cons, viol) -> float | None:
        """Evaluate the constraints of a stage; returns Σ violation/scale (None: none)."""
        total = None
        for c in self.problem.constraints:
            if pipeline.stage_of(c.key) != stage:
                continue
            cons[c.name], signed = _measure(c, lookup(results, c.key))
            # missing or non-finite: a large violation of this stage
            v = 1e3 if signed is None else max(signed, 0.0)
            viol[c.name] = v
            total = v if total is None else total + v
        return total


def _measure(c, vals: list[Any]) -> tuple[float, float | None]:
    """A constraint's recorded value and its signed violation in units of its scale (≤ 0
    where it holds; 0 or 1 for ``op = "true"``) from the values at its key; the value NaN
    and the violation None when a value is missing or not finite."""
    if c.op == "true":
        ok = bool(vals) and all(v is True for v in vals)
        return float(ok), 0.0 if ok else 1.0
    nums = [float(v) for v in vals if _finite(v)]
    if not vals or len(nums) < len(vals):
        return math.nan, None
    worst = max(nums) if c.op == "<=" else min(nums)
    scale = c.scale or max(abs(c.limit), 1.0)
    return worst, (worst - c.limit if c.op == "<=" else c.limit - worst) / scale


class StageFailedError(RuntimeError):
    """A stage whose results cannot score a design (``Stage.verdict``): a transient that
    did not run to its end, an equilibrium that did not converge, a non-finite loss."""


def _jsonable(obj: Any) -> Any:
    from ..results import clean_json

    return clean_json(obj)
