"""ISO 14839-3 sensitivity functions (reference § 7.2, eqs. 115–126).

The excitation E is injected between sensor and controller of one channel with all
loops closed; V₁ = E − V₂ is the controller input.  The sensitivity is
G_s = V₁/E = 1/(1 + G_o) and the open-loop function G_o = V₂/V₁ = 1/G_s − 1.
Both come straight from the closed-loop state space: G_s(iω) = C_c (iωI − A)⁻¹ B_e + D.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import minimize_scalar

from ..standards import iso14839_3_zone
from ..system.closed_loop import ClosedLoop
from .frequency_response import HarmonicSolver

__all__ = ["SensitivityResult", "sensitivity"]


@dataclass(frozen=True)
class AxisSensitivity:
    """Sensitivity of one channel over frequency, and its peak."""

    bearing: str
    axis: str
    frequencies_hz: NDArray
    values: NDArray  # complex G_s(iω)
    peak: float
    peak_frequency_hz: float

    @property
    def peak_db(self) -> float:
        """20 log10(peak)."""
        return float(20 * np.log10(self.peak))

    @property
    def zone(self) -> str:
        """ISO 14839-3 zone of the peak."""
        return iso14839_3_zone(self.peak)

    @property
    def open_loop(self) -> NDArray:
        """G_o = 1/G_s − 1."""
        return 1.0 / self.values - 1.0


@dataclass(frozen=True)
class SensitivityResult:
    """All channels' sensitivity functions at one speed."""

    speed_rpm: float
    axes: tuple[AxisSensitivity, ...]

    @property
    def peak(self) -> float:
        """Largest peak over the channels."""
        return max(a.peak for a in self.axes)

    def to_dict(self) -> dict[str, Any]:
        """The `sensitivity` section of results.json."""
        worst = max(self.axes, key=lambda a: a.peak)
        return {
            "speed_rpm": self.speed_rpm,
            "peak": worst.peak,
            "peak_db": worst.peak_db,
            "zone": worst.zone,
            "axes": [
                {
                    "bearing": a.bearing,
                    "axis": a.axis,
                    "peak": a.peak,
                    "peak_db": a.peak_db,
                    "frequency_hz": a.peak_frequency_hz,
                    "zone": a.zone,
                    "frequencies_hz": a.frequencies_hz.tolist(),
                    "magnitude": np.abs(a.values).tolist(),
                    "open_loop_magnitude": np.abs(a.open_loop).tolist(),
                    "open_loop_phase_deg": np.degrees(np.angle(a.open_loop)).tolist(),
                }
                for a in self.axes
            ],
        }


def _value(cl: ClosedLoop, h: HarmonicSolver, om: float, a: int, w: float) -> complex:
    C, De, _ = cl.output("c")
    e = np.zeros(len(cl.channels))
    e[a] = 1.0
    x = h.solve(w, om, injection=e)
    return complex(C[a] @ x + De[a, a])


def sensitivity(
    cl: ClosedLoop,
    speed_rpm: float = 0.0,
    f_min_hz: float = 1.0,
    f_max_hz: float = 2000.0,
    n: int = 400,
) -> SensitivityResult:
    """Sensitivity functions of every channel at a spin speed, with refined peaks.

    Parameters
    ----------
    cl : ClosedLoop
        The system's closed loop.
    speed_rpm : float, default 0.0
        Spin speed, rpm.
    f_min_hz : float, default 1.0
        Lowest frequency of the grid, Hz.
    f_max_hz : float, default 2000.0
        Highest frequency of the grid, Hz.
    n : int, default 400
        Number of log-spaced frequencies.

    Returns
    -------
    SensitivityResult
        Per channel: the complex G_s(iω) (-) on the grid, its peak |G_s| (-) refined
        between grid points and the peak's frequency (Hz).
    """
    om = speed_rpm * np.pi / 30
    h = HarmonicSolver(cl.system, cl)
    f = np.geomspace(f_min_hz, f_max_hz, n)
    C, De, _ = cl.output("c")
    m = len(cl.channels)
    allv = np.empty((n, m), dtype=complex)
    for k, fk in enumerate(f):  # one factorization per frequency for all channels
        X = h.solve(2 * np.pi * fk, om, injection=np.eye(m))
        allv[k] = np.einsum("ij,ji->i", C, X) + np.diag(De)
    out = []
    for a, ch in enumerate(cl.channels):
        vals = allv[:, a]
        k = int(np.argmax(np.abs(vals)))
        lo, hi = f[max(k - 1, 0)], f[min(k + 1, n - 1)]
        res = minimize_scalar(
            lambda x, a=a: -abs(_value(cl, h, om, a, 2 * np.pi * np.exp(x))),
            bounds=(np.log(lo), np.log(hi)),
            method="bounded",
            options={"xatol": 1e-7},
        )
        peak, fp = -float(res.fun), float(np.exp(res.x))
        if abs(vals[k]) > peak:
            peak, fp = float(abs(vals[k])), float(f[k])
        out.append(AxisSensitivity(ch.bearing, "yz"[ch.axis], f, vals, peak, fp))
    return SensitivityResult(float(speed_rpm), tuple(out))
