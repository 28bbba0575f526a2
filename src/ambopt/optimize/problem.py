"""Optimization problems in TOML: design variables as paths into a system config,
derived quantities, objectives and constraints taken from results keys.

For example::

    name = "homb_opt_3600"
    base = "homb_rotor"                 # a shipped example or a path relative to this file
    [overrides]                          # fixed changes of the base (dotted paths)
    "transient.model" = "linear"

    [[variables]]
    name = "pole_length"
    paths = ["bearings.*.geometry.pole_length_m"]   # '*' = every list item
    lower = 0.01
    upper = 0.08

    [[derived]]                          # set from the variables after they are applied
    paths = ["bearings.*.gap_area_m2"]
    expression = "pole_width * pole_length"

    [[objectives]]
    name = "mass"
    key = "bearings.*.mass_kg"           # summed over the matches (reduce = "sum")
    reference = [5.0, 60.0]              # best and worst expected: normalization, hypervolume

    [[constraints]]
    name = "stable"
    key = "stability.max_real_part_per_s"
    op = "<="
    limit = 0.0
    scale = 10.0                         # the violation is divided by it

Results keys are dotted paths into the sections the pipeline's stages write (the keys
each stage declares: ``ambopt stages --keys``), and ``variables.NAME``; ``*`` runs over a
list, an index selects one item and a name selects the item of a list of named dicts
(``bearings.*.constraints.coil_length.violation``).
"""

from __future__ import annotations

import math
import re
import tomllib
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from ..config.examples import example_path
from ..config.loader import ConfigError, _format_validation_error
from ..config.schema import _NUMBER
from ..config.units import Name
from .expr import ExpressionError, check, evaluate, names_in

__all__ = [
    "AlgorithmConfig",
    "ConstraintSpec",
    "Derived",
    "ObjectiveSpec",
    "ProblemConfig",
    "SurrogateConfig",
    "TerminationConfig",
    "Variable",
    "load_problem",
    "lookup",
    "results_sections",
]

_NAME = r"^[A-Za-z_][A-Za-z0-9_]*$"
# numbers of a problem file: no bool or string coerced, finite, and within 1e12 in
# magnitude (bounds, references and limits are SI values of the quantities a config
# holds; the config's own ceilings bound the variables again at load time)
_CEIL = 1e12
Num = Annotated[float, _NUMBER, Field(ge=-_CEIL, le=_CEIL, allow_inf_nan=False)]
PosNum = Annotated[float, _NUMBER, Field(gt=0, le=_CEIL, allow_inf_nan=False)]


Frac = Annotated[float, _NUMBER, Field(ge=0, le=1, allow_inf_nan=False)]
Eta = Annotated[float, _NUMBER, Field(gt=0, le=1000, allow_inf_nan=False)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Variable(_Strict):
    """A design variable: its value (times ``scale``) is written to every path."""

    name: Annotated[str, Field(pattern=_NAME)]
    paths: list[str] = Field(min_length=1)
    lower: Num
    upper: Num
    type: Literal["float", "int"] = "float"
    scale: Num = 1.0
    applies_to: Literal["all", "levitation", "operation"] = Field(
        default="all",
        description="two-stage control (§ 8.3.2): a gain used only while levitating, or "
        "only in operation",
    )

    @model_validator(mode="after")
    def _bounds(self) -> Variable:
        if not (math.isfinite(self.lower) and math.isfinite(self.upper)):
            raise ValueError("lower and upper must be finite")
        if self.scale == 0:
            raise ValueError("scale: must not be 0 (every design would write 0)")
        if not self.lower < self.upper:
            raise ValueError(f"need lower < upper (got {self.lower} and {self.upper})")
        if self.type == "int":
            bad = [f"{k} = {v}" for k, v in (("lower", self.lower), ("upper", self.upper))
                   if v != round(v)]  # fmt: skip
            if bad:
                raise ValueError(
                    "an integer variable needs whole-number bounds (got "
                    f"{', '.join(bad)}; its values are the integers between)"
                )
        return self


class Derived(_Strict):
    """A quantity computed from the variables and written to config paths."""

    paths: list[str] = Field(min_length=1)
    expression: str
    applies_to: Literal["all", "levitation", "operation"] = "all"


class ObjectiveSpec(_Strict):
    """An objective from a results key (or ``variables.NAME``)."""

    name: Annotated[str, Field(pattern=_NAME)]
    key: str
    sense: Literal["min", "max"] = "min"
    reduce: Literal["sum", "max", "min", "mean"] = "sum"
    reference: tuple[Num, Num]

    @model_validator(mode="after")
    def _ref(self) -> ObjectiveSpec:
        if self.reference[0] == self.reference[1]:
            raise ValueError("reference: best and worst must differ")
        return self


class ConstraintSpec(_Strict):
    """value (op) limit for a results key; with '*', every match must satisfy it.

    ``op = "true"`` asks a boolean key to be true.  The violation (in units of ``scale``,
    default max(|limit|, 1)) orders infeasible designs within their stage.
    """

    name: Annotated[str, Field(pattern=_NAME)]
    key: str
    op: Literal["<=", ">=", "true"] = "<="
    limit: Num = 0.0  # NaN would silently disable the constraint
    scale: PosNum | None = None


class SurrogateConfig(_Strict):
    """Settings of the surrogate-assisted search (``[algorithm.surrogate]``; module
    ``optimize.surrogate``).  ``evaluations`` is the budget of true evaluations (default a
    tenth of population × generations); ``initial`` the Latin-hypercube design (default
    11 d − 1 for d variables, Jones et al.'s rule, at most half the budget); ``batch``
    the infill designs per iteration; ``inner_generations`` the NSGA-II generations on
    the models per iteration; ``kappa`` the weight of the predicted standard deviation in
    the optimistic infill prediction μ − κσ; ``max_train`` the designs the likelihood fit
    uses (the best ranks); ``local_share`` the share of each batch taken among
    perturbations of the true front's designs (the rest from the inner search)."""

    evaluations: Annotated[int, _NUMBER, Field(ge=4, le=10**6)] | None = None
    initial: Annotated[int, _NUMBER, Field(ge=2, le=10**5)] | None = None
    batch: Annotated[int, _NUMBER, Field(ge=1, le=1000)] = 10
    inner_generations: Annotated[int, _NUMBER, Field(ge=1, le=10000)] = 60
    kappa: Annotated[float, _NUMBER, Field(ge=0, le=10, allow_inf_nan=False)] = 1.0
    max_train: Annotated[int, _NUMBER, Field(ge=10, le=5000)] = 200
    local_share: Frac = 0.5


class AlgorithmConfig(_Strict):
    """Search settings (the CLI may override population, generations, seed, name)."""

    name: Literal["nsga2", "ncga", "surrogate"] = "nsga2"
    population: Annotated[int, _NUMBER, Field(ge=4, le=10000)] = 60
    generations: Annotated[int, _NUMBER, Field(ge=1, le=100000)] = 150
    seed: Annotated[int, _NUMBER, Field(ge=0, le=2**32 - 1)] = 1
    crossover_probability: Frac = 0.9
    crossover_eta: Eta = 15.0
    mutation_eta: Eta = 20.0
    ncga_sort_noise: Frac = 0.1
    # significant digits of the objectives and violations the search ranks by (the store
    # keeps every digit; 17: no rounding): optimize.ranking
    rank_digits: Annotated[int, _NUMBER, Field(ge=3, le=17)] = 6
    surrogate: SurrogateConfig = SurrogateConfig()


class TerminationConfig(_Strict):
    """``[termination]``: stop when the archive of non-dominated feasible designs has
    grown its hypervolume by less than ``tolerance`` (relative) over the last ``window``
    generations (surrogate iterations); ``algorithm.generations`` (the surrogate's budget)
    stays the cap.  ``optimize.convergence``."""

    tolerance: Annotated[float, _NUMBER, Field(gt=0, le=1, allow_inf_nan=False)] = 1e-3
    window: Annotated[int, _NUMBER, Field(ge=1, le=10000)] = 20


class ProblemConfig(_Strict):
    """One optimization problem (see the module docstring)."""

    name: Annotated[Name, Field(min_length=1)]
    description: str = ""
    base: str
    overrides: dict[str, Any] = Field(default_factory=dict)
    variables: list[Variable] = Field(min_length=1)
    derived: list[Derived] = Field(default_factory=list)
    objectives: list[ObjectiveSpec] = Field(min_length=1, max_length=6)
    constraints: list[ConstraintSpec] = Field(default_factory=list)
    algorithm: AlgorithmConfig = AlgorithmConfig()
    termination: TerminationConfig | None = None

    @model_validator(mode="after")
    def _names(self) -> ProblemConfig:
        names = [v.name for v in self.variables]
        dup = {n for n in names if names.count(n) > 1}
        if dup:
            raise ValueError(f"duplicate variable names: {sorted(dup)}")
        for group, items in (("objectives", self.objectives), ("constraints", self.constraints)):
            seen = [o.name for o in items]
            dup = sorted({n for n in seen if seen.count(n) > 1})
            if dup:
                raise ValueError(f"{group}: each name once (repeated: {', '.join(dup)})")
        # every config path written by at most one variable or derived quantity of a stage
        writers: dict[tuple[str, str], str] = {}
        items = [(f"variables.{i} ({v.name})", v.paths, v.applies_to)
                 for i, v in enumerate(self.variables)]  # fmt: skip
        items += [(f"derived.{i}", d.paths, d.applies_to) for i, d in enumerate(self.derived)]
        for who, paths, applies in items:
            for path in paths:
                for stage in ("levitation", "operation") if applies == "all" else (applies,):
                    other = writers.setdefault((path, stage), who)
                    if other != who:
                        raise ValueError(f"{who}.paths: {path!r} is also written by {other} "
                                         "(a config path takes one value)")  # fmt: skip
        for i, d in enumerate(self.derived):
            try:
                check(d.expression)
                unknown = names_in(d.expression) - set(names)
            except ExpressionError as exc:
                raise ValueError(f"derived.{i}.expression: {exc}") from None
            if unknown:
                raise ValueError(f"derived.{i}.expression: unknown names {sorted(unknown)}")
            bad = _fails_in_the_box(d.expression, self.variables)
            if bad:
                raise ValueError(f"derived.{i}.expression: {bad}")
        for group, items in (("objectives", self.objectives), ("constraints", self.constraints)):
            for i, o in enumerate(items):
                head = o.key.split(".")[0]
                if head not in results_sections():
                    raise ValueError(
                        f"{group}.{i}.key: {o.key!r} does not start with a results section "
                        f"({', '.join(sorted(results_sections()))})"
                    )
                if head == "variables" and o.key.split(".")[1:2] not in ([n] for n in names):
                    raise ValueError(f"{group}.{i}.key: no variable {o.key!r}")
        return self

    @property
    def two_stage(self) -> bool:
        """True when some variable or derived quantity is stage-specific."""
        return any(v.applies_to != "all" for v in self.variables) or any(
            d.applies_to != "all" for d in self.derived
        )

    @property
    def n_var(self) -> int:
        """Number of design variables."""
        return len(self.variables)

    def stages_read(self) -> tuple[str, ...]:
        """The pipeline stages that produce the keys the objectives and constraints read."""
        from ..pipeline import stage_of

        keys = [o.key for o in [*self.objectives, *self.constraints]]
        return tuple(dict.fromkeys(stage_of(k) for k in keys))


def _fails_in_the_box(text: str, variables: list[Variable]) -> str:
    """Why an expression fails at the midpoint or a corner of the box of the variables it
    uses (an overflow, a division by zero, a math domain error, a non-finite value), or
    "" where it gives a finite number at every one of them (at most 2⁸ corners; beyond
    eight variables, the corners of the first eight with the rest at their midpoints)."""
    import itertools

    used = [v for v in variables if v.name in names_in(text)]
    mid = {v.name: (v.lower + v.upper) / 2 for v in variables}
    points = [mid]
    for corner in itertools.product(*[(v.lower, v.upper) for v in used[:8]]):
        points.append({**mid, **{v.name: c for v, c in zip(used, corner, strict=False)}})
    for vals in points:
        try:
            val = evaluate(text, vals)
        except (OverflowError, ZeroDivisionError, ValueError, TypeError) as exc:
            at = ", ".join(f"{v.name} = {vals[v.name]:g}" for v in used) or "the midpoint"
            why = "overflows" if isinstance(exc, OverflowError) else str(exc)
            return f"{why} at {at}"
        if not math.isfinite(val):
            at = ", ".join(f"{v.name} = {vals[v.name]:g}" for v in used)
            return f"gives {val} at {at}"
    return ""


def results_sections() -> set[str]:
    """The results sections a problem's keys may start with (those with declared keys)."""
    from ..pipeline import declared_keys

    return {"variables", *(k.split(".")[0] for k in declared_keys())}


def lookup(results: dict[str, Any], key: str) -> list[Any]:
    """Values at a dotted results key ('*' over lists; names select named list items)."""
    nodes: list[Any] = [results]
    for part in key.split("."):
        nxt: list[Any] = []
        for node in nodes:
            if isinstance(node, list):
                if part == "*":
                    nxt.extend(node)
                elif re.fullmatch(r"\d+", part):
                    if int(part) < len(node):
                        nxt.append(node[int(part)])
                else:
                    nxt.extend(x for x in node if isinstance(x, dict) and x.get("name") == part)
            elif isinstance(node, dict) and part in node:
                nxt.append(node[part])
        nodes = nxt
    return nodes


def load_problem(path: str | Path) -> tuple[ProblemConfig, Path]:
    """Read and validate a problem file; returns it and the resolved base config path.

    Raises ConfigError (exit code 2 in the CLI) naming each bad field.
    """
    p = Path(path)
    src = str(p)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(src, ["file not found"]) from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(src, [f"malformed TOML: {exc}"]) from None
    if str(data.get("base", "")).startswith("analytic:"):
        from .testproblems import analytic_problem_data

        try:
            data = {**analytic_problem_data(str(data["base"])[9:]), **data}
        except ValueError as exc:
            raise ConfigError(src, [f"base: {exc}"]) from None
    try:
        prob = ProblemConfig.model_validate(data)
    except ValidationError as err:
        raise ConfigError(src, _format_validation_error(err)) from None
    if prob.base.startswith("analytic:"):
        return prob, Path(prob.base)
    base = (p.parent / prob.base) if not Path(prob.base).is_absolute() else Path(prob.base)
    if not base.suffix:
        base = base.with_suffix(".toml")
    if not base.exists():
        try:
            base = Path(example_path(prob.base))
        except (KeyError, ValueError, FileNotFoundError):
            msg = f"base: no config {prob.base!r} (a file or an example)"
            raise ConfigError(src, [msg]) from None
    problems = check_against_base(prob, base)
    if problems:
        raise ConfigError(src, problems)
    return prob, base


def check_against_base(prob: ProblemConfig, base: Path) -> list[str]:
    """What of a problem its base config and the stages cannot take, one line each: a
    variable, derived or override path that no config field has; a bound outside the
    field's own range (the value times ``scale``); a float variable on an integer field, an
    integer one on a float field (without a ``scale``: the grid step), or a number on a
    switch or name; an objective or constraint key that no stage produces (with the
    nearest keys), or of the wrong kind (objectives and ``<=``/``>=`` need numbers,
    ``op = "true"`` a boolean).  The base with the overrides must be a valid config."""
    from ..config.fields import field_at
    from ..config.loader import _set_paths, parse_config
    from .evaluate import Evaluator
    from .keys import check_key

    try:
        data = tomllib.loads(base.read_text(encoding="utf-8"))
    except (OSError, tomllib.TOMLDecodeError) as exc:
        return [f"base: {base}: {exc}"]
    if any(k in data for k in ("variables", "objectives", "base")):
        return [f"base: {base} is a problem file (it has variables, objectives or a base of "
                "its own); base must name a config, a file or a shipped example"]  # fmt: skip
    out: list[str] = []
    for path in prob.overrides:
        f = field_at(path, data)
        if isinstance(f, str):
            out.append(f"overrides: {f}")
    if out:
        return out
    try:
        data = _set_paths(data, Evaluator._expand(data, prob.overrides), "overrides")
        parse_config(data, str(base))
    except ConfigError as exc:
        return [f"base {base.name} with the overrides: {p}" for p in exc.problems]
    for i, v in enumerate(prob.variables):
        for path in v.paths:
            f = field_at(path, data)
            if isinstance(f, str):
                out.append(f"variables.{i}.paths: {f}")
                continue
            if f.kind not in (int, float):
                out.append(f"variables.{i}.paths: {path} is not a number field")
                continue
            if f.kind is int and (v.type == "float" or v.scale != 1.0):
                out.append(f"variables.{i}.type: {path} takes an integer: use type = \"int\" "
                           "and no scale")  # fmt: skip
                continue
            if f.kind is float and v.type == "int" and v.scale == 1.0:
                out.append(f"variables.{i}.type: {path} takes a float: use type = \"float\", "
                           "or give a scale (the step of an integer grid)")  # fmt: skip
                continue
            for end in ("lower", "upper"):
                b = getattr(v, end)
                val = (round(b) if v.type == "int" else b) * v.scale
                val = int(val) if f.kind is int else float(val)
                why = f.check(val)
                if why:
                    shown = f"{b:g}" + (f" × scale {v.scale:g}" if v.scale != 1.0 else "")
                    out.append(f"variables.{i}.{end}: {shown} is outside the range of "
                               f"{path}: {why}")  # fmt: skip
    for i, d in enumerate(prob.derived):
        for path in d.paths:
            f = field_at(path, data)
            if isinstance(f, str):
                out.append(f"derived.{i}.paths: {f}")
            elif f.kind not in (float, int):
                out.append(f"derived.{i}.paths: {path} is not a number field")
    bearings = [b for b in data.get("bearings", []) if isinstance(b, dict)]
    for group, items in (("objectives", prob.objectives), ("constraints", prob.constraints)):
        for i, o in enumerate(items):
            if o.key.startswith("variables."):
                continue  # checked against the variables by the model
            kind, why = check_key(o.key, bearings)
            if kind is None:
                out.append(f"{group}.{i}.key: {why}")
                continue
            need = "bool" if getattr(o, "op", "") == "true" else "num"
            if kind != need:
                what = {"num": "a number", "bool": "true or false", "str": "a text"}
                needs = ('op = "true" needs true or false' if need == "bool"
                         else "an objective or a <=/>= constraint needs a number")  # fmt: skip
                out.append(f"{group}.{i}.key: {o.key!r} is {what[kind]}; {needs}")
    return out
