"""What the studies report of a run: levitation success (eq. 166), settling, steady
amplitude, D_max and its ISO 14839-2 zone, peaks of current, voltage, flux and force."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...standards import iso14839_2_zone
from .plant import TransientPlant
from .state import TransientResult

__all__ = ["flux_at_max_current", "levitation_metrics", "steady_amplitude", "unbalance_metrics"]


def levitation_metrics(
    res: TransientResult,
    bearing_nodes: list[int],
    catcher_clearance: float,
    initial_z: float,
    plant: TransientPlant,
) -> dict[str, Any]:
    """The ``levitation`` section: eq. 166 success, settling, peaks, saturation flags.

    Eq. 166 asks for a lift z_ss − z₀ of more than half the catcher clearance from a
    start on the catchers, z₀ = −c_cb: the rotor must come at least halfway from its
    start to the centre.  The same halfway rule, |z₀|/2, is applied to any start (ch. 8
    starts at 40 % of the air gap below the centre, where c_cb/2 could never be met).

    Parameters
    ----------
    res : TransientResult
        A run.
    bearing_nodes : list of int
        1-based nodes whose lift is judged (the catchers', or the bearings').
    catcher_clearance : float
        The smallest radial clearance, m.
    initial_z : float
        The rotor's initial vertical position, m.
    plant : TransientPlant
        The plant (full or reduced) the run integrates.

    Returns
    -------
    dict
        The section's keys (``success``, ``settled``, ``lift_margin_m``, the peaks...).
    """
    # z_ss: the mean over the last tenth of the run, which must have settled (peak to
    # peak below a tenth of the clearance) for eq. 166 to count
    tail = res.time_s >= res.time_s[-1] * 0.9 if res.time_s.size else slice(None)
    z_end = np.array([float(np.mean(res.node(k)[1, tail])) for k in bearing_nodes])
    ptp = np.array([float(np.ptp(res.node(k)[1, tail])) for k in bearing_nodes])
    lift = z_end - initial_z
    required = 0.5 * abs(initial_z)
    settled = bool(np.all(ptp < 0.1 * catcher_clearance))
    margin = float(lift.min() - required) if lift.size else -math.inf
    success = bool(res.ok and settled and margin > 0)
    settle = []
    for k in bearing_nodes:
        z = res.node(k)[1]
        band = 0.02 * max(abs(z[-1] - initial_z), 1e-12)
        out = np.nonzero(np.abs(z - z[-1]) > band)[0]
        settle.append(float(res.time_s[out[-1] + 1]) if out.size and out[-1] + 1 < z.size else 0.0)
    return {
        "success": success,
        "status": res.status,
        "method": res.method,
        "model": res.model,
        "duration_s": float(res.time_s[-1]) if res.time_s.size else 0.0,
        "initial_position_m": initial_z,
        "final_position_m": z_end.tolist(),
        "lift_m": lift.tolist(),
        "settled": settled,
        "required_lift_m": required,
        "lift_margin_m": margin if res.ok and settled else -required,
        "settling_time_s": max(settle) if settle else None,
        **_peaks(res, plant),
    }


def flux_at_max_current(res: TransientResult, plant: TransientPlant) -> float:
    """Largest flux density of eqs. 142–143: per bearing one circuit solve with
    i_cy = i_cz = i_max at the rotor displacement of the instant of its largest control
    current.

    Parameters
    ----------
    res : TransientResult
        A run.
    plant : TransientPlant
        The plant (full or reduced) the run integrates.

    Returns
    -------
    float
        The flux density, T (nan without actuators; inf where that displacement closes a
        gap).
    """
    node_of = {b.name: b.node for b in plant.system.config.bearings}
    vals = []
    for b, (name, act) in enumerate(zip(plant.bearing_names, plant.actuators, strict=True)):
        cur = res.current[2 * b : 2 * b + 2]
        if not cur.size or node_of[name] not in res.nodes:
            continue
        k = int(np.argmax(np.abs(cur).max(axis=0)))
        imax = float(np.abs(cur[:, k]).max())
        y, z = res.node(node_of[name])[:, k]
        try:
            vals.append(act.state(float(y), float(z), imax, imax).max_flux_density)
        except ValueError:  # the displacement closes an air gap
            vals.append(math.inf)
    return max(vals) if vals else math.nan


def _peaks(res: TransientResult, plant: TransientPlant) -> dict[str, Any]:
    imax = float(np.abs(res.current).max()) if res.current.size else 0.0
    vmax = float(np.abs(res.voltage).max()) if res.voltage.size else 0.0
    if plant.system.config.readings.max_flux_density == "max_current_instant":
        bmax = flux_at_max_current(res, plant)
    else:
        bmax = res.max_flux_density()
    bsat = min((a.saturation_flux_density() for a in plant.actuators), default=math.inf)
    vlim = float(plant.voltage_limit.min()) if plant.voltage_limit.size else math.inf
    per_ch = np.abs(res.current).max(axis=1) if res.current.size else np.zeros(0)
    lim = plant.current_limit[: per_ch.size]
    bias = np.repeat([float(getattr(a, "bias_current", 0.0)) for a in plant.actuators], 2)
    bias = np.concatenate([bias, np.zeros(max(0, per_ch.size - bias.size))])[: per_ch.size]
    return {
        "max_current_A": imax,
        # the largest coil current: I_b + |i_c| for a bias-plus-control coil
        "max_coil_current_A": float((per_ch + bias).max()) if per_ch.size else 0.0,
        "max_voltage_V": vmax,
        "max_flux_density_T": bmax,
        "max_force_N": float(np.abs(res.force).max()) if res.force.size else 0.0,
        "max_catcher_force_N": float(np.hypot(*res.catcher_force[:, :2]).max())
        if res.catcher_force.size
        else 0.0,
        "current_saturated": bool(np.any(per_ch >= lim * (1 - 1e-9))),
        "voltage_saturated": bool(vmax >= vlim * (1 - 1e-9)),
        "flux_saturated": bool(math.isfinite(bmax) and bmax >= bsat),
    }


def steady_amplitude(res: TransientResult, node: int, window_s: float) -> float:
    """Largest distance of the (y, z) orbit from its centre over the last ``window_s``:
    the semi-major axis of a steady elliptical orbit.

    Parameters
    ----------
    res : TransientResult
        A run.
    node : int
        1-based recorded node.
    window_s : float
        Length of the window at the end of the run, s.

    Returns
    -------
    float
        The amplitude, m.
    """
    return orbit_amplitude(res.node(node)[:, _last_window(res.time_s, window_s)])


def orbit_amplitude(yz: NDArray) -> float:
    """Largest distance of (y, z) samples from their centre (mean), m.

    Parameters
    ----------
    yz : ndarray, shape (2, n_samples)
        y and z displacements, m.

    Returns
    -------
    float
        The amplitude, m (0 without samples).
    """
    if yz.shape[1] == 0:
        return 0.0
    return float(np.max(np.hypot(*(yz - yz.mean(axis=1, keepdims=True)))))


def _last_window(t: NDArray, window_s: float, offset_s: float = 0.0) -> NDArray:
    """Samples of (t_end − offset − window, t_end − offset]: one whole window, its start
    sample left out.  Over whole revolutions that start sample repeats the end one, and
    counting it twice moves the orbit's centre by 1/N of the amplitude (8e-4 with 1250
    samples), by whether rounding lets it in; half a sample of margin decides."""
    dt = float(t[-1] - t[-2]) if t.size > 1 else 0.0
    end = t[-1] - offset_s
    return (t > end - window_s + 0.5 * dt) & (t <= end + 0.5 * dt)


def unbalance_metrics(
    res: TransientResult,
    bearing_nodes: list[int],
    speed_rpm: float,
    revolutions: int,
    min_clearance: float,
    plant: TransientPlant,
) -> dict[str, Any]:
    """The ``unbalance_transient`` section: steady amplitude, D_max and its zone, peaks.

    Parameters
    ----------
    res : TransientResult
        A run.
    bearing_nodes : list of int
        1-based bearing nodes whose orbits are judged.
    speed_rpm : float
        Spin speed, rpm (the length of a revolution).
    revolutions : int
        Revolutions per steady-state window (the last two windows are compared).
    min_clearance : float
        The smallest radial clearance, m (ISO 14839-2's C_min).
    plant : TransientPlant
        The plant (full or reduced) the run integrates.

    Returns
    -------
    dict
        The section's keys; the steady values and the zone are None when no steady state
        was reached.
    """
    period = 60.0 / speed_rpm if speed_rpm > 0 else res.time_s[-1] / 4
    win = revolutions * period
    amps = [steady_amplitude(res, k, win) for k in bearing_nodes]
    prev = []
    sel_prev = _last_window(res.time_s, win, win)
    for k in bearing_nodes:
        yz = res.node(k)[:, sel_prev]
        if yz.shape[1]:
            prev.append(orbit_amplitude(yz))
    steady = bool(prev) and all(
        abs(a - p) <= 0.01 * max(a, 1e-30) for a, p in zip(amps, prev, strict=True)
    )
    dmax = max(float(np.max(np.hypot(*res.node(k)))) for k in bearing_nodes)
    sel = _last_window(res.time_s, win)
    coils = {}
    for b, (name, act) in enumerate(zip(plant.bearing_names, plant.actuators, strict=True)):
        if hasattr(act, "coil_current") and res.current.shape[0] >= 2 * b + 2:
            iy, iz = res.current[2 * b : 2 * b + 2][:, sel].mean(axis=1)
            coils[name] = {
                loop: float(act.coil_current(v))
                for loop, v in (("+y", iy), ("+z", iz), ("-y", -iy), ("-z", -iz))
            }
    ran = res.ok  # a run that stopped early has no steady state to judge: null, not 0
    # a run whose orbit still changes by more than 1 % from one window to the next has no
    # steady amplitude either: the steady values and the zone are null, and the last
    # window's amplitude is reported as what it is
    valid = ran and steady
    return {
        "status": res.status,
        "method": res.method,
        "model": res.model,
        "speed_rpm": speed_rpm,
        "duration_s": float(res.time_s[-1]),
        "steady_amplitude_m": max(amps) if valid else None,
        "steady_amplitude_per_bearing_m": amps if valid else None,
        "steady_state_reached": valid,
        "final_window_amplitude_m": max(amps) if ran else None,
        "max_displacement_m": dmax,
        "min_clearance_m": min_clearance,
        # ISO 14839-2 judges the vibration: the steady 0-peak amplitude about the orbit's
        # centre, not the static sag under gravity and static loads (that is in
        # max_excursion_ratio, the share of the clearance the rotor ever uses)
        "clearance_ratio": max(amps) / min_clearance if valid else None,
        "zone": iso14839_2_zone(max(amps), min_clearance) if valid else None,
        "max_excursion_ratio": dmax / min_clearance,
        # heteropolar bearings: mean coil current of the +y, +z, −y, −z loops over the
        # steady window (I_b ± i_c, clipped at zero for a unipolar drive)
        "steady_coil_currents_A": coils,
        **_peaks(res, plant),
    }
