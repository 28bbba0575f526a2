"""Steady harmonic responses of the linear (closed-loop) system: unbalance response
over a speed range (eq. 71), critical speeds, half-power amplification factors.

Convention: x(t) = Re(X e^{iΩt}).  An unbalance m·e at phase φ rotating with the
shaft (+x spin) gives F_y = meΩ² e^{iφ}, F_z = −i meΩ² e^{iφ} (forward rotating).
The response is solved directly, X = (iΩ I − A(Ω))⁻¹ B F, not by integrating, in the
second-order form of `frequency_response` (the loop as a bearing impedance).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import brentq, minimize_scalar

from ..standards import api617_required_separation_margin, separation_margin
from ..system.closed_loop import ClosedLoop, build_closed_loop, has_loops
from ..system.model import System
from .frequency_response import HarmonicSolver

__all__ = ["CriticalSpeed", "UnbalanceResponse", "orbit_semi_major", "unbalance_response"]


def orbit_semi_major(y: NDArray, z: NDArray) -> NDArray:
    """Semi-major axis of the elliptic orbit of complex amplitudes (y, z), m.

    Parameters
    ----------
    y : ndarray
        Complex amplitudes of the y motion, m (x(t) = Re(Y e^{iΩt})).
    z : ndarray
        Complex amplitudes of the z motion, m, same shape as ``y``.

    Returns
    -------
    ndarray
        Semi-major axis of each orbit, m, same shape as ``y``.
    """
    p = np.abs(y) ** 2 + np.abs(z) ** 2
    q = np.sqrt((np.abs(y) ** 2 - np.abs(z) ** 2) ** 2 + 4 * np.real(y * np.conj(z)) ** 2)
    return np.sqrt(np.clip((p + q) / 2, 0, None))


@dataclass(frozen=True)
class CriticalSpeed:
    """A response peak: speed (rpm), amplitude (m), half-power AF and API 617 margins."""

    node: int  # 1-based
    speed_rpm: float
    amplitude_m: float
    amplification_factor: float | None
    separation_margin_pct: float | None
    required_margin_pct: float | None

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class UnbalanceResponse:
    """Unbalance response at chosen nodes over speed; amplitudes are orbit semi-major axes."""

    speeds_rpm: NDArray
    nodes: tuple[int, ...]  # 1-based
    y: NDArray  # complex (n_nodes, n_speeds), m
    z: NDArray
    critical_speeds: tuple[CriticalSpeed, ...]
    operating_speed_rpm: float

    @property
    def amplitude(self) -> NDArray:
        """Orbit semi-major axis (n_nodes, n_speeds), m."""
        return orbit_semi_major(self.y, self.z)

    def to_dict(self) -> dict[str, Any]:
        """The `unbalance_response` section of results.json."""
        main = [c for c in self.critical_speeds if c.node == self._main_node()]
        amp = self.amplitude
        return {
            "critical_speeds_rpm": [c.speed_rpm for c in main],
            "amplification_factors": [c.amplification_factor for c in main],
            "peak_amplitude_m": float(amp.max()) if amp.size else None,
            "separation_margins_pct": [c.separation_margin_pct for c in main],
            "required_separation_margins_pct": [c.required_margin_pct for c in main],
            "operating_speed_rpm": self.operating_speed_rpm,
            "peaks": [c.to_dict() for c in self.critical_speeds],
            "nodes": list(self.nodes),
            "speeds_rpm": self.speeds_rpm.tolist(),
            "amplitude_m": amp.tolist(),
            "phase_y_deg": np.degrees(np.angle(self.y)).tolist(),
        }

    def _main_node(self) -> int:
        amp = self.amplitude
        return self.nodes[int(np.argmax(amp.max(axis=1)))] if amp.size else -1


def _forces(system: System, omega: float) -> NDArray:
    n = system.n_dof
    f = np.zeros(n, dtype=complex)
    for u in system.config.unbalances:
        base = 6 * (u.node - 1)
        a = u.amount_kg_m * omega**2 * np.exp(1j * np.radians(u.phase_deg))
        f[base + 1] += a
        f[base + 2] += -1j * a
    return f


def _respond(solver: HarmonicSolver, system: System, rpm: float, dofs: NDArray) -> NDArray:
    om = rpm * np.pi / 30
    return solver.solve(om, om, force=_forces(system, om))[dofs]


def unbalance_response(
    system: System,
    speeds_rpm: NDArray | None = None,
    nodes: list[int] | None = None,
    closed_loop: ClosedLoop | None = None,
) -> UnbalanceResponse:
    """Unbalance response of the system's configured unbalances.

    Parameters
    ----------
    system : System
        The assembled system with its ``[[unbalances]]`` (kg·m, phase in degrees).
    speeds_rpm : ndarray, optional
        Speed grid, rpm (default: the operating range with ``analysis.n_response_speeds``).
    nodes : list of int, optional
        1-based nodes to report (default: bearings, sensors and unbalance nodes).
    closed_loop : ClosedLoop, optional
        The system's closed loop, to reuse (default: built from ``system`` when it has
        AMB ``loop`` controls; the mechanical model otherwise).

    Returns
    -------
    UnbalanceResponse
        Complex y and z amplitudes (m) per node and speed, and the response peaks
        (critical speeds in rpm, amplification factors and separation margins).

    Raises
    ------
    ValueError
        If the config has no unbalances.
    """
    cfg = system.config
    if not cfg.unbalances:
        raise ValueError("no [[unbalances]] in the config")
    if speeds_rpm is None:
        lo, hi = cfg.operating.speed_range_rpm or (0.0, max(cfg.operating.speed_rpm, 1.0) * 1.5)
        speeds_rpm = np.linspace(max(lo, hi * 1e-3), hi, cfg.analysis.n_response_speeds)
    speeds = np.asarray(speeds_rpm, dtype=float)
    if nodes is None:
        ns = {b.node for b in cfg.bearings} | {s.node for s in cfg.sensors}
        ns |= {u.node for u in cfg.unbalances}
        nodes = sorted(ns)
    cl = closed_loop
    if cl is None and has_loops(system):
        cl = build_closed_loop(system)
    solver = HarmonicSolver(system, cl)
    dofs = np.array([6 * (k - 1) + d for k in nodes for d in (1, 2)])
    out = np.array([_respond(solver, system, r, dofs) for r in speeds]).T
    y, z = out[0::2], out[1::2]
    amp = orbit_semi_major(y, z)
    crit = []
    op = cfg.operating.speed_rpm
    for j, node in enumerate(nodes):
        dj = dofs[2 * j : 2 * j + 2]

        def a_of(r: float, dj=dj) -> float:
            v = _respond(solver, system, r, dj)
            return float(orbit_semi_major(v[:1], v[1:])[0])

        for i in range(1, speeds.size - 1):
            if amp[j, i] > amp[j, i - 1] and amp[j, i] >= amp[j, i + 1]:
                res = minimize_scalar(
                    lambda r: -a_of(r),
                    bounds=(speeds[i - 1], speeds[i + 1]),
                    method="bounded",
                    options={"xatol": 1e-6 * speeds[i]},
                )
                nc, ap = float(res.x), -float(res.fun)
                af = _half_power_af(speeds, amp[j], i, nc, ap, a_of)
                sm = separation_margin(nc, op) if op > 0 else None
                req = (
                    api617_required_separation_margin(af if af else np.inf, nc < op)
                    if op > 0
                    else None
                )
                crit.append(CriticalSpeed(node, nc, ap, af, sm, req))
    return UnbalanceResponse(speeds, tuple(nodes), y, z, tuple(crit), op)


def _half_power_af(speeds, amp, i, nc, ap, a_of) -> float | None:
    """N_c / (N₂ − N₁) with N₁, N₂ the speeds nearest the peak where the amplitude falls
    to A_peak/√2: bracketed on 9 resampled speeds of each flank between the grid points
    beyond them, then found by Brent's method to 1e-9 N_c."""
    target = ap / np.sqrt(2.0)
    lo = i
    while lo > 0 and amp[lo] > target:
        lo -= 1
    hi = i
    while hi < speeds.size - 1 and amp[hi] > target:
        hi += 1
    if amp[lo] > target or amp[hi] > target:
        return None

    def g(r: float) -> float:
        return a_of(r) - target

    tol = 1e-9 * nc
    left = np.linspace(speeds[lo], nc, 9)
    gl = np.array([g(r) for r in left[:-1]] + [ap - target])
    k = int(np.flatnonzero(gl <= 0).max())
    n1 = left[k] if gl[k] == 0 else brentq(g, left[k], left[k + 1], xtol=tol)
    right = np.linspace(nc, speeds[hi], 9)
    gr = np.array([ap - target] + [g(r) for r in right[1:]])
    k = int(np.flatnonzero(gr <= 0).min())
    n2 = right[k] if gr[k] == 0 else brentq(g, right[k - 1], right[k], xtol=tol)
    return float(nc / (n2 - n1)) if n2 > n1 else None
