"""Response to multi-harmonic sensor runout (reference § 4.2.3, Table 2) and the
effective stiffness and damping of each bearing against frequency (eq. 99).

Runout r(t) = Σ_k a_k cos(kΩt + φ_k) adds to what a sensor measures.  Each harmonic
is solved at kΩ: X_k = (ikΩ I − A(Ω))⁻¹ B_r r_k (in second-order form,
`frequency_response`); bearing force, coil current and
amplifier-input voltage follow from the closed loop's output maps, the coil voltage
from V = (L ikΩ + R) I_k, and the time histories over one revolution from the sum.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..system.closed_loop import ClosedLoop
from .frequency_response import HarmonicSolver

__all__ = ["RunoutResponse", "effective_stiffness_damping", "runout_response"]


@dataclass(frozen=True)
class RunoutResponse:
    """Per channel and harmonic: complex amplitudes; per channel: one revolution in time."""

    speed_rpm: float
    orders: tuple[int, ...]
    labels: tuple[str, ...]
    displacement: NDArray  # (n_orders, n_channels) rotor at the actuator, m
    force: NDArray  # N
    current: NDArray  # A
    voltage: NDArray | None  # V (coil), None without L and R
    time_s: NDArray
    history: dict[str, NDArray]  # name → (n_channels, n_time)

    def to_dict(self) -> dict[str, Any]:
        """The `runout` section of results.json."""

        def amp(a):
            return None if a is None else np.abs(a).T.tolist()

        peak = {k: np.abs(v).max(axis=1).tolist() for k, v in self.history.items()}
        return {
            "speed_rpm": self.speed_rpm,
            "orders": list(self.orders),
            "channels": list(self.labels),
            "displacement_amplitude_m": amp(self.displacement),
            "force_amplitude_N": amp(self.force),
            "current_amplitude_A": amp(self.current),
            "voltage_amplitude_V": amp(self.voltage),
            "peak_displacement_m": peak["displacement"],
            "peak_force_N": peak["force"],
            "peak_current_A": peak["current"],
            "peak_voltage_V": peak.get("voltage"),
            "time_s": self.time_s.tolist(),
            "displacement_m": self.history["displacement"].tolist(),
        }


def runout_response(
    cl: ClosedLoop, runouts: list, speed_rpm: float, n_time: int = 256
) -> RunoutResponse:
    """Closed-loop response to the configured runouts at one spin speed.

    Parameters
    ----------
    cl : ClosedLoop
        The system's closed loop.
    runouts : list of Runout
        The configured runouts: a channel label ('BEARING.y' or 'BEARING.z') and
        harmonics ``[order, amplitude_m, phase_deg]`` (amplitude m, phase degrees).
        Channels without a control loop are ignored.
    speed_rpm : float
        Spin speed, rpm.
    n_time : int, default 256
        Samples over one revolution for the time histories.

    Returns
    -------
    RunoutResponse
        Complex amplitudes per harmonic and channel of the displacement at the actuator
        (m), bearing force (N), coil current (A) and coil voltage (V, when every channel
        has L and R), and their sums over one revolution in time (s).
    """
    labels = [c.label for c in cl.channels]
    om = speed_rpm * np.pi / 30
    orders = sorted({h[0] for r in runouts for h in r.harmonics})
    m = len(labels)
    h = HarmonicSolver(cl.system, cl)
    act = np.array([c.actuator_dof for c in cl.channels])
    Cf, _, Drf = cl.output("force")
    Ci, _, Dri = cl.output("i")
    disp = np.zeros((len(orders), m), dtype=complex)
    force = np.zeros_like(disp)
    cur = np.zeros_like(disp)
    for o, k in enumerate(orders):
        r = np.zeros(m, dtype=complex)
        for ro in runouts:
            if ro.channel not in labels:  # an AMB axis without a control loop: no sensor
                continue
            for order, a, ph in ro.harmonics:
                if order == k:
                    r[labels.index(ro.channel)] += a * np.exp(1j * np.radians(ph))
        x = h.solve(k * om, om, runout=r)
        disp[o] = x[act]
        force[o] = Cf @ x + Drf @ r
        cur[o] = Ci @ x + Dri @ r
    volt = None
    if all(c.inductance is not None and c.resistance is not None for c in cl.channels):
        L = np.array([c.inductance for c in cl.channels])
        R = np.array([c.resistance for c in cl.channels])
        volt = (1j * np.outer(np.array(orders) * om, L) + R) * cur
    t = np.linspace(0.0, 2 * np.pi / om, n_time, endpoint=False) if om > 0 else np.zeros(1)
    phase = np.exp(1j * np.outer(np.array(orders) * om, t))  # (orders, time)
    hist = {
        "displacement": np.real(disp.T @ phase),
        "force": np.real(force.T @ phase),
        "current": np.real(cur.T @ phase),
    }
    if volt is not None:
        hist["voltage"] = np.real(volt.T @ phase)
    return RunoutResponse(
        float(speed_rpm), tuple(orders), tuple(labels), disp, force, cur, volt, t, hist
    )


def effective_stiffness_damping(cl: ClosedLoop, frequencies_hz: NDArray) -> dict[str, Any]:
    """Effective stiffness (N/m) and damping (N·s/m) of each channel against frequency:
    k_pos + K_i G(iω) = k_eff + iω c_eff, with G the chain from sensed displacement to
    current (eq. 99 at ω = 0; sensor taken at the actuator).

    Parameters
    ----------
    cl : ClosedLoop
        The system's closed loop.
    frequencies_hz : ndarray, shape (n_freq,)
        Frequencies, Hz (non-zero: the damping divides by ω).

    Returns
    -------
    dict
        ``frequencies_hz`` (Hz) and ``channels``: per channel a dict with ``channel``
        (its label), ``stiffness_N_per_m`` (N/m) and ``damping_N_s_per_m`` (N·s/m), each
        a list over the frequencies.
    """
    w = 2 * np.pi * np.asarray(frequencies_hz, dtype=float)
    out = []
    for c in cl.channels:
        h = -c.destabilizing_stiffness + c.loop_tf_without_rotor(1j * w)
        out.append(
            {
                "channel": c.label,
                "stiffness_N_per_m": h.real.tolist(),
                "damping_N_s_per_m": (h.imag / w).tolist(),
            }
        )
    return {"frequencies_hz": np.asarray(frequencies_hz, float).tolist(), "channels": out}
