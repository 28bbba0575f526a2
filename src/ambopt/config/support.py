"""The bearing support: rigid, or a MIMO dynamic compliance."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import (
    Field,
    model_validator,
)

from .units import FiniteFloat, _Strict


class TransferFunctionConfig(_Strict):
    """A rational transfer function: coefficients in descending powers of s."""

    num: list[FiniteFloat] = Field(min_length=1)
    den: list[FiniteFloat] = Field(min_length=1)

    @model_validator(mode="after")
    def _proper(self) -> TransferFunctionConfig:
        n = len(self.num) - next((i for i, c in enumerate(self.num) if c != 0), len(self.num))
        d = len(self.den) - next((i for i, c in enumerate(self.den) if c != 0), len(self.den))
        if d == 0:
            raise ValueError("den must not be zero")
        if n > d:
            raise ValueError("the transfer function must be proper: degree(num) <= degree(den)")
        return self


class ComplianceEntry(TransferFunctionConfig):
    """One entry G_ij (m/N) of the support compliance matrix: displacement of channel
    ``row`` per force on channel ``col``; channels are named 'BEARING.y' / 'BEARING.z'."""

    row: str
    col: str


class SupportConfig(_Strict):
    """Bearing support.  ``rigid`` (default) or ``flexible``: a MIMO dynamic compliance
    (reference § 5) between the AMB stators and ground, given as a ``diagonal``
    transfer function for every controlled channel and/or explicit ``entries``
    (cross-coupled terms allowed).  Input: the force on the stator; output: its
    displacement.  It must be stable (every support is)."""

    type: Literal["rigid", "flexible"] = "rigid"
    diagonal: TransferFunctionConfig | None = None
    entries: list[ComplianceEntry] = Field(default_factory=list)

    @model_validator(mode="after")
    def _given(self) -> SupportConfig:
        if self.type == "flexible" and self.diagonal is None and not self.entries:
            raise ValueError("a flexible support needs a diagonal transfer function or entries")
        if self.type == "rigid" and (self.diagonal is not None or self.entries):
            raise ValueError("a rigid support takes no compliance; set type = 'flexible'")
        tfs = [("diagonal", self.diagonal)] if self.diagonal is not None else []
        tfs += [(f"entries.{i}", e) for i, e in enumerate(self.entries)]
        for where, tf in tfs:  # the realization's poles are the entries' poles
            den = np.trim_zeros(np.asarray(tf.den, dtype=float), "f")
            poles = np.roots(den) if den.size > 1 else np.zeros(0)
            if poles.size and poles.real.max() >= 0:
                raise ValueError(
                    f"{where}.den: the support compliance must be stable (a pole at "
                    f"{poles[np.argmax(poles.real)]:.4g} rad/s is not in the left half plane)"
                )
        return self
