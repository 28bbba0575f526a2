"""The operating point and what acts on the rotor: unbalances, runouts, catchers, static loads."""

from __future__ import annotations

from typing import Annotated

from pydantic import (
    Field,
    field_validator,
)

from .catchers import BallBearingConfig, CatcherSupportConfig
from .units import (
    _NUMBER,
    FiniteFloat,
    Name,
    NonNegFloat,
    PositiveFloat,
    PositiveSpeedRpm,
    SpeedRpm,
    _Strict,
)


class OperatingConfig(_Strict):
    """Operating speed and the speed range of speed-dependent analyses (rpm at the edge)."""

    speed_rpm: SpeedRpm = 0.0
    speed_range_rpm: tuple[SpeedRpm, PositiveSpeedRpm] | None = None
    n_speeds: Annotated[int, _NUMBER, Field(ge=2, le=1000)] = 31

    @field_validator("speed_range_rpm")
    @classmethod
    def _ordered(cls, v: tuple[float, float] | None) -> tuple[float, float] | None:
        if v is not None and not v[0] < v[1]:
            raise ValueError("speed_range_rpm must be [min, max] with 0 <= min < max")
        return v


class Unbalance(_Strict):
    """A mass unbalance m·e (kg·m) at a node, at a phase angle from +y towards +z."""

    name: Name = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    amount_kg_m: NonNegFloat
    phase_deg: FiniteFloat = 0.0


class Runout(_Strict):
    """Sensor runout of one channel ('BEARING.y' or 'BEARING.z') as harmonics of the spin
    frequency: ``harmonics = [[order, amplitude_m, phase_deg], ...]`` (reference Table 2)."""

    channel: str
    harmonics: list[
        tuple[
            Annotated[int, _NUMBER, Field(ge=1, le=50)],
            NonNegFloat,
            Annotated[float, _NUMBER, Field(ge=-360, le=360, allow_inf_nan=False)],
        ]
    ] = Field(min_length=1)


class Catcher(_Strict):
    """A catcher (touchdown) bearing at a node (reference § 4.3.1): radial clearance to the
    journal, contact stiffness and damping, Coulomb friction and the journal radius.

    For drop studies (``transient.drop``) a catcher may name its rolling-element bearing
    (``ball_bearing``) and the housing's mounting (``support``; rigid without it); the
    drop then uses the ball-bearing model (docs/drop.md) with ``friction`` as the
    journal–race kinetic friction, ``static_friction`` (default: ``friction``) at stick
    with the Stribeck speed ``stribeck_speed_m_per_s``, and Hunt–Crossley contact damping
    set by the ``restitution`` of an impact at ``restitution_speed_m_per_s``.  Levitation
    studies keep the spring–damper contact above."""

    name: Name = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    clearance_m: PositiveFloat
    stiffness_N_per_m: PositiveFloat = 1.0e8
    damping_N_s_per_m: NonNegFloat = 2.0e4
    friction: Annotated[float, _NUMBER, Field(ge=0, le=2, allow_inf_nan=False)] = 0.1
    journal_radius_m: PositiveFloat
    slip_regularization_m_per_s: PositiveFloat = 1.0e-3
    ball_bearing: BallBearingConfig | None = None
    support: CatcherSupportConfig | None = None
    static_friction: Annotated[float, _NUMBER, Field(ge=0, le=2, allow_inf_nan=False)] | None = None
    stribeck_speed_m_per_s: PositiveFloat = 0.01
    restitution: Annotated[float, _NUMBER, Field(gt=0, le=1, allow_inf_nan=False)] = 0.9
    restitution_speed_m_per_s: PositiveFloat = 0.1


class StaticLoad(_Strict):
    """A constant force (F_y, F_z) in N on a node (for example a process load)."""

    name: Name = ""
    node: Annotated[int, _NUMBER, Field(ge=1)]
    force_N: tuple[FiniteFloat, FiniteFloat]
