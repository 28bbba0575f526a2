"""Staged evaluation of one design (reference § 8.1.3, Fig. 70).

Stages run in order — geometry (config, actuator feasibility), stability (closed-loop
modes), levitation, unbalance_transient (the operating point under gravity and static loads),
losses, thermal, sensitivity — and only as far as the problem's objectives and
constraints need.  A design that violates a constraint of a stage stops there: the later
stages are skipped and its constraint violation is

    CV = (number of stages not passed) + v / (1 + v),   v = Σ violation_i / scale_i

(counted from the stage that failed) so a design that got further is always better, and
within a stage a smaller violation is better (the search still learns from it).  A stage
that raises scores just below its own violations: (stages not passed) + 0.999.  Any
exception or non-finite number makes the design infeasible at that stage with the reason
recorded.  The function never raises.
"""

from __future__ import annotations

import copy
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

from ..config.loader import ConfigError, _set_paths, parse_config
from .expr import evaluate as eval_expr
from .problem import STAGES, ProblemConfig, lookup, stage_of

__all__ = ["Evaluation", "Evaluator"]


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
        self.stages = problem.stages_needed()
        self.fast_stability = True  # eigenvalues of the reduced transient plant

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
        data = _set_paths(copy.deepcopy(base), self._expand(base, sets), "design")
        return parse_config(data, "design")

    # ------------------------------------------------------------------ evaluation
    def __call__(self, x: list[float]) -> Evaluation:
        """Evaluate a design vector; never raises."""
        t0 = time.perf_counter()
        x = [float(v) for v in x]
        results: dict[str, Any] = {"variables": self.values(x)}
        passed = ""
        status, reason = "ok", ""
        viol: dict[str, float] = {}
        cons: dict[str, float] = {}
        extra: dict[str, Any] = {}
        ctx: dict[str, Any] = {}
        n_st = len(self.stages)
        cv = 0.0
        for k, stage in enumerate(self.stages):
            try:
                getattr(self, f"_stage_{stage}")(x, ctx, results, extra)
                v_stage = self._check(stage, results, cons, viol)
            except Exception as exc:
                status = "failed"
                msg = (exc.report() if isinstance(exc, ConfigError)
                       else f"{type(exc).__name__}: {exc}")  # fmt: skip
                reason = f"{stage}: {msg}"
                extra["traceback"] = traceback.format_exc(limit=3)[-2000:]
                cv = float(n_st - 1 - k) + 0.999  # worse than any violation of this stage
                break
            if v_stage is not None and v_stage > 0:
                status = "infeasible"
                bad = [n for n, v in viol.items() if v > 0]
                reason = f"{stage}: violates {', '.join(bad)}"
                cv = float(n_st - k - 1) + v_stage / (1.0 + v_stage) + 1e-9
                break
            passed = stage
        objs = []
        for o in self.problem.objectives:
            val = math.nan
            if status == "ok" or STAGES.index(stage_of(o.key)) <= (
                STAGES.index(passed) if passed else -1
            ):
                val = self._reduce(lookup(results, o.key), o.reduce)
            objs.append(val)
        if status == "ok" and not all(math.isfinite(v) for v in objs):
            status, reason = "failed", "non-finite objective"
            cv = 0.999
        extra["results"] = {k: v for k, v in results.items() if k != "bearings"}
        return Evaluation(x, objs, cons, viol, cv, passed, status, reason,
                          time.perf_counter() - t0, _jsonable(extra))  # fmt: skip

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
            if stage_of(c.key) != stage:
                continue
            vals = lookup(results, c.key)
            scale = c.scale or max(abs(c.limit), 1.0)
            if c.op == "true":
                ok = bool(vals) and all(v is True for v in vals)
                cons[c.name] = float(ok)
                v = 0.0 if ok else 1.0
            else:
                nums = [float(v) for v in vals if _finite(v)]
                if not vals or len(nums) < len(vals):
                    cons[c.name] = math.nan
                    v = 1e3  # missing or non-finite: a large violation of this stage
                else:
                    worst = max(nums) if c.op == "<=" else min(nums)
                    cons[c.name] = worst
                    d = worst - c.limit if c.op == "<=" else c.limit - worst
                    v = max(d, 0.0) / scale
            viol[c.name] = v
            total = v if total is None else total + v
        return total

    # ------------------------------------------------------------------ stages
    def _stage_geometry(self, x, ctx, results, extra) -> None:
        """Config and actuator models only (mass, feasibility): the rotor is built in the
        next stage, so that a design that fails here costs a few milliseconds."""
        from ..actuators.build import build_actuator
        from ..actuators.protocol import actuator_types

        cfg = self.config(x, "operation")
        ctx["config"] = cfg
        if self.problem.two_stage:
            ctx["config_lev"] = self.config(x, "levitation")
        bl = []
        for b in cfg.bearings:
            d: dict[str, Any] = {"name": b.name, "type": b.type}
            if b.type in actuator_types():
                act = build_actuator(b, cfg)
                d.update({"mass_kg": act.mass, "coil_resistance_ohm": act.coil_resistance,
                          "constraints": [c.to_dict() for c in act.constraints()]})  # fmt: skip
            bl.append(d)
        results["bearings"] = bl
        extra["actuator_violations"] = [
            f"{b['name']}.{c['name']}"
            for b in bl
            for c in b.get("constraints") or []
            if not c["satisfied"]
        ]

    def _stage_stability(self, x, ctx, results, extra) -> None:
        from ..analysis.modal import closed_loop_of, modal_analysis
        from ..results import rotor_summary
        from ..system.model import build_system

        ctx["system"] = build_system(ctx["config"])
        if "config_lev" in ctx:
            ctx["system_lev"] = build_system(ctx["config_lev"])
        results["rotor"] = rotor_summary(ctx["system"]).to_dict()
        out = {}
        for key in ("system", "system_lev"):
            if key not in ctx:
                continue
            system = ctx[key]
            cl = closed_loop_of(system)
            ctx["cl" if key == "system" else "cl_lev"] = cl
            if cl is not None and self.fast_stability:
                out[key] = reduced_stability(system, self._plant(ctx, key))
                continue
            m = modal_analysis(system, closed_loop=cl if cl is not None else False)
            d = m.to_dict()
            out[key] = {k: d[k] for k in ("max_real_part_per_s", "stable",
                                          "max_amplification_factor")}  # fmt: skip
        modal = dict(out["system"])
        if "system_lev" in out:  # both controllers must be stable: report the worst
            lev = out["system_lev"]
            modal["levitation"] = lev
            modal["max_real_part_per_s"] = max(modal["max_real_part_per_s"],
                                               lev["max_real_part_per_s"])  # fmt: skip
            modal["max_amplification_factor"] = max(modal["max_amplification_factor"],
                                                    lev["max_amplification_factor"])  # fmt: skip
            modal["stable"] = bool(modal["stable"] and lev["stable"])
        results["modal"] = modal

    def _plant(self, ctx, key: str):
        from ..analysis import transient as trn

        pk = f"plant_{key}"
        if pk not in ctx:
            system = ctx[key]
            tr = system.config.transient
            method = tr.method if tr is not None else "fast"
            cl = ctx.get("cl" if key == "system" else "cl_lev")
            ctx[pk] = trn.plant_for(system, method, closed_loop=cl)
        return ctx[pk]

    def _stage_levitation(self, x, ctx, results, extra) -> None:
        from ..analysis import transient as trn

        key = "system_lev" if "system_lev" in ctx else "system"
        study = trn.levitation(ctx[key], self._plant(ctx, key))
        results["levitation"] = _scalars(study.summary)
        _require_ok(study.summary, "levitation")

    def _stage_unbalance_transient(self, x, ctx, results, extra) -> None:
        from ..analysis import transient as trn

        study = trn.unbalance_transient(ctx["system"], self._plant(ctx, "system"))
        ctx["unbalance_study"] = study
        results["unbalance_transient"] = _scalars(study.summary)
        summ = study.summary
        if not summ.get("static_equilibrium_converged", True):  # the root cause comes first
            raise TransientFailedError(
                "unbalance transient: the static equilibrium it starts from did not converge "
                "(no equilibrium under gravity and the static loads)"
            )
        _require_ok(summ, "unbalance transient")
        if not summ.get("steady_state_reached", False):
            raise TransientFailedError(
                "unbalance transient: no steady state (the orbit still changes by more than "
                f"1 % between the last two windows of the {summ.get('duration_s', 0):.3g} s "
                "run); lengthen transient.unbalance.duration_s"
            )

    def _stage_losses(self, x, ctx, results, extra) -> None:
        from ..analysis.power import power_loss

        items, sec = power_loss(ctx["system"], ctx.get("unbalance_study"))
        ctx["loss_items"] = items
        results["power_loss_W"] = {k: v for k, v in sec.items() if k != "per_bearing"}
        if sec.get("non_finite_components"):
            raise ValueError(f"losses: non-finite {', '.join(sec['non_finite_components'])}")

    def _stage_thermal(self, x, ctx, results, extra) -> None:
        from ..analysis.power import thermal

        _, sec = thermal(ctx["system"], ctx["loss_items"])  # losses ran in the stage before
        results["thermal"] = {k: v for k, v in sec.items() if k != "per_bearing"}

    def _stage_sensitivity(self, x, ctx, results, extra) -> None:
        from ..analysis.sensitivity import sensitivity

        cl = ctx.get("cl")
        if cl is None:
            raise ValueError("the sensitivity needs a closed loop (loop controls)")
        a = ctx["system"].config.analysis
        s = sensitivity(cl, ctx["system"].config.operating.speed_rpm,
                        a.sensitivity_min_frequency_hz, a.sensitivity_max_frequency_hz,
                        a.n_sensitivity_frequencies)  # fmt: skip
        d = s.to_dict()
        results["sensitivity"] = {k: d[k] for k in ("peak", "peak_db", "zone")}


class TransientFailedError(RuntimeError):
    """A transient that did not run to its end (gap closed, non-finite, circuit failed)."""


def _require_ok(summary: dict[str, Any], what: str) -> None:
    """A transient that stopped early has no valid maxima or steady amplitude: the design
    fails at this stage (a closed air gap at t = 0 once scored a zero vibration)."""
    if summary.get("status") != "ok":
        raise TransientFailedError(f"{what} stopped: {summary.get('status')}")


def reduced_stability(system, plant) -> dict[str, Any]:
    """Stability and API 617 AF from the eigenvalues of the reduced closed loop (the
    transient plant the later stages integrate anyway; its mechanical basis holds the
    lateral modes only, so no neutral axial or torsional eigenvalues).  AF = 1/(2ζ) over
    the complex eigenvalues below ``analysis.max_frequency_hz`` (default 1.25 × the top of
    the speed range): there the complex pairs are rotor modes; the electronics' poles are
    real or far above.  With ``conventions.amplification_factor = "all_eigenvalues"`` the AF
    runs over every eigenvalue of that loop, as § 8.1.3 item 9 reads.  Tested against the
    full modal analysis."""
    cfg = system.config
    om = cfg.operating.speed_rpm * np.pi / 30
    lam = np.linalg.eigvals(plant.A0 + om * plant.A1)
    top = max(cfg.operating.speed_range_rpm or (0.0, cfg.operating.speed_rpm))
    fmax = cfg.analysis.max_frequency_hz or 1.25 * top / 60
    f = np.abs(lam) / (2 * np.pi)
    if cfg.readings.amplification_factor == "all_eigenvalues":
        sel = f > 0
    else:
        sel = (lam.imag > 1e-9 * np.abs(lam)) & (f <= fmax) & (f > 0)
    zeta = -lam.real[sel] / np.abs(lam[sel])
    af = np.where(zeta > 0, 1 / (2 * np.maximum(zeta, 1e-300)), np.inf)
    max_re = float(lam.real.max())
    return {
        "max_real_part_per_s": max_re,
        "stable": bool(max_re < -1e-9 * max(float(np.abs(lam).max()), 1.0)),
        "max_amplification_factor": float(af.max()) if af.size else math.nan,
    }


def _scalars(d: dict[str, Any]) -> dict[str, Any]:
    """The scalar (and short list) entries of a summary."""
    out = {}
    for k, v in d.items():
        if isinstance(v, bool | int | float | str | np.floating | np.integer) or v is None:
            out[k] = v.item() if isinstance(v, np.generic) else v
        elif isinstance(v, dict):
            out[k] = _scalars(v)
    return out


def _jsonable(obj: Any) -> Any:
    from ..results import clean_json

    return clean_json(obj)
