"""Number types, unit ceilings and the strict base model of every config table."""

from __future__ import annotations

from functools import cache
from typing import Annotated

from pydantic import (
    AfterValidator,
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Field,
    field_validator,
)


def _number(v: object) -> object:
    """Refuse booleans and strings where a number belongs (TOML's ``true`` or ``"5"`` would
    otherwise be coerced to 1 or 5); numbers, NumPy's included, pass on to the field."""
    if isinstance(v, bool | str) or type(v).__name__ == "bool_":
        raise ValueError(f"must be a number, not a {type(v).__name__}")
    return v


_NUMBER = BeforeValidator(_number)
PositiveFloat = Annotated[float, _NUMBER, Field(gt=0, allow_inf_nan=False)]
NonNegFloat = Annotated[float, _NUMBER, Field(ge=0, allow_inf_nan=False)]
FiniteFloat = Annotated[float, _NUMBER, Field(allow_inf_nan=False)]
# speeds, rpm: at most 1e6 rpm (above the fastest AMB machines, micro turbines and
# spindles at a few 1e5 rpm); a larger number is an input slip (1e300 diverged silently)
MAX_RPM = 1.0e6
SpeedRpm = Annotated[float, _NUMBER, Field(ge=0, le=MAX_RPM, allow_inf_nan=False)]
PositiveSpeedRpm = Annotated[float, _NUMBER, Field(gt=0, le=MAX_RPM, allow_inf_nan=False)]


#: the longest name a config part may have (it becomes part of file names and plot titles)
MAX_NAME = 100


def _name(v: str) -> str:
    """Refuse a name with a control character (a NUL was found only after the analyses,
    when a file named by it was written) or longer than ``MAX_NAME`` characters."""
    bad = next((i for i, c in enumerate(v) if ord(c) < 32 or ord(c) == 127), None)
    if bad is not None:
        raise ValueError(f"a name may not hold a control character (U+{ord(v[bad]):04X} at "
                         f"position {bad + 1})")  # fmt: skip
    if len(v) > MAX_NAME:
        raise ValueError(f"a name has at most {MAX_NAME} characters (got {len(v)})")
    return v


Name = Annotated[str, AfterValidator(_name)]


# The largest magnitude each quantity may take, by the unit its field name ends with
# (longest suffix first), as (suffix, ceiling, what it is and why).  Generous: one to
# three orders of magnitude above the largest value of the quantity in any machine or
# material; what they catch is a slip (a value in mm where m belong, an exponent typed
# twice, 1e300), which overflowed the circuit and the integrators or ran and reported
# nonsense.  Fields without a unit suffix are counts, ratios and gains (at most 1e12);
# transfer-function coefficients (``num``, ``den``) only need polynomial values that stay
# finite up to 1e9 rad/s (1e100).
UNIT_CEILINGS: tuple[tuple[str, float, str], ...] = (
    ("_W_per_kg", 1e6, "W/kg (core-loss coefficients; electrical steels below 1e2)"),
    ("_W_per_m2K", 1e7, "W/(m² K) (boiling water near 1e5)"),
    ("_W_per_mK", 1e4, "W/(m K) (diamond 2.2e3)"),
    ("_m2_per_s", 1.0, "m²/s (kinematic viscosity; glycerol 1e-3)"),
    ("_m_per_s2", 1e4, "m/s² (accelerations; 1000 g)"),
    ("_m_per_s", 1e4, "m/s (speeds; surface speeds below 1e3)"),
    ("_kg_per_m3", 1e5, "kg/m³ (the densest element, osmium, 2.26e4)"),
    ("_kg_m2", 1e8, "kg m² (inertias)"),
    ("_kg_m", 1e6, "kg m (unbalance: 1000 t at 1 m)"),
    ("_kg", 1e7, "kg (masses)"),
    ("_Pa", 1e13, "Pa (moduli; diamond 1.2e12)"),
    ("_A_s_per_m", 1e8, "A s/m (derivative gains)"),
    ("_A_per_m", 1e8, "A/m (coercivities, NdFeB 1e6; proportional gains)"),
    ("_A_per_V", 1e6, "A/V (amplifier gains)"),
    ("_V_per_m", 1e9, "V/m (sensor gains; 8 V/mm is 8e3)"),
    ("_H_per_m", 10.0, "H/m (permeabilities; μ0 × 1e6 is 1.26)"),
    ("_N_s_per_m", 1e12, "N s/m (damping)"),
    ("_N_per_m", 1e15, "N/m (stiffnesses; a rigid support near 1e12)"),
    ("_N", 1e9, "N (forces)"),
    ("_rad_per_s", 1e10, "rad/s (frequencies)"),
    ("_hz", 1e9, "Hz (frequencies)"),
    ("_deg", 360.0, "degrees (angles within one turn either way)"),
    ("_ohm_m", 1.0, "Ω m (resistivities; copper 1.7e-8, silicon steel 5e-7)"),
    ("_ohm", 1e9, "Ω (resistances)"),
    ("_C", 1e4, "°C (temperatures)"),
    ("_T", 100.0, "T (flux densities; iron saturates near 2)"),
    ("_H", 1e4, "H (inductances)"),
    ("_V", 1e6, "V (voltages)"),
    ("_A", 1e5, "A (currents)"),
    ("_m2", 1e4, "m² (areas)"),
    ("_m", 100.0, "m (lengths: two orders above the longest AMB rotor)"),
    ("_s", 1e6, "s (times)"),
)
#: standard gravity, m/s² (ISO 80000-3), the default of ``transient.gravity_m_per_s2``
STANDARD_GRAVITY = 9.80665
_COEFFICIENT_CEILING = 1e100
_DIMENSIONLESS_CEILING = 1e12
_ABSOLUTE_ZERO_C = -273.15


@cache  # every field of every parse asks: one suffix scan per name
def _ceiling(name: str) -> tuple[float, str]:
    """The ceiling of a field by its name's unit suffix (see ``UNIT_CEILINGS``)."""
    if name in ("num", "den"):
        return _COEFFICIENT_CEILING, "(transfer-function coefficients)"
    for suffix, top, what in UNIT_CEILINGS:
        if name.endswith(suffix):
            return top, what
    return _DIMENSIONLESS_CEILING, "(counts, ratios and gains)"


def _numbers(v: object):
    if isinstance(v, bool):
        return
    if isinstance(v, int | float):
        yield v
    elif isinstance(v, list | tuple):
        for x in v:
            yield from _numbers(x)


class _Strict(BaseModel):
    """Base: unknown keys forbidden, values immutable, NaN/inf refused, and every number
    within the ceiling of its unit (``UNIT_CEILINGS``); temperatures above absolute zero."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="after")
    @classmethod
    def _within_ceiling(cls, v: object, info) -> object:
        why = beyond_ceiling(info.field_name or "", v)
        if why:
            raise ValueError(why)
        return v


def beyond_ceiling(name: str, value: object) -> str:
    """Why ``value`` (a number or a nested list of them) is out of the range that the unit
    of the field ``name`` allows (``UNIT_CEILINGS``; °C above absolute zero), or ''."""
    top, what = _ceiling(name)
    for x in _numbers(value):
        if abs(x) > top:
            return f"{x:g} is beyond the ceiling: |value| <= {top:g} {what}"
        if name.endswith("_C") and x < _ABSOLUTE_ZERO_C:
            return f"{x:g} °C is below absolute zero (-273.15 °C)"
    return ""
