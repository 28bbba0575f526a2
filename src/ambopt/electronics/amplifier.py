"""Saturating power amplifier around its current loop (reference eqs. 39–45).

The coil (L, R) is driven by V = clip(K_amp (v_in − γ i), ±V_sat) and
L di/dt = V − R i, with K_amp, γ from ``amplifier_loop_gains`` so that the
unsaturated amplifier is exactly G_dc/(s/ω_bd + 1) (eq. 43).  The current limit
i_sat holds |i| at i_sat: the current may not grow beyond it (di/dt set to zero
when it would), it may always come back.
"""

from __future__ import annotations

from dataclasses import dataclass

from .blocks import amplifier_loop_gains

__all__ = ["SaturatingAmplifier"]


@dataclass(frozen=True)
class SaturatingAmplifier:
    """Amplifier with its coil: DC gain (A/V), bandwidth (rad/s), L (H), R (Ω), limits."""

    dc_gain: float
    bandwidth: float
    inductance: float
    resistance: float
    voltage_limit: float = float("inf")
    current_limit: float = float("inf")

    @property
    def gains(self) -> tuple[float, float]:
        """(K_amp, γ) of the current loop (eqs. 44–45)."""
        return amplifier_loop_gains(self.dc_gain, self.bandwidth, self.inductance, self.resistance)

    def voltage(self, v_in: float, i: float) -> float:
        """Coil voltage, V (clipped at the voltage limit)."""
        k, g = self.gains
        v = k * (v_in - g * i)
        return max(-self.voltage_limit, min(self.voltage_limit, v))

    def di_dt(self, v_in: float, i: float) -> float:
        """Rate of the coil current, A/s."""
        d = (self.voltage(v_in, i) - self.resistance * i) / self.inductance
        if (i >= self.current_limit and d > 0) or (i <= -self.current_limit and d < 0):
            return 0.0
        return d
