"""The fast path: the compiled ETD2 kernel on a (reduced) plant, with a fixed step."""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from . import kernels as K
from .metrics import orbit_amplitude
from .plant import TransientPlant
from .state import STATUS, Flags, Speed, TransientResult, make_result

__all__ = ["etd_matrices", "run_fast", "run_fast_until_steady"]


def etd_matrices(A: NDArray, B: NDArray, h: float) -> tuple[NDArray, NDArray, NDArray]:
    """e^{hA}, h φ₁(hA) B and h φ₂(hA) B from one exponential of an augmented matrix.

    Parameters
    ----------
    A : ndarray
        State matrix (n × n), 1/s.
    B : ndarray
        Input matrix (n × m).
    h : float
        Time step, s.

    Returns
    -------
    Phi, G1, G2 : ndarray
        e^{hA} (n × n), h φ₁(hA) B and h φ₂(hA) B (n × m): the ETD2 step
        X⁺ = Φ X + G₁ u + G₂ (u − u⁻).
    """
    n, nu = A.shape[0], B.shape[1]
    W = np.zeros((n + 2 * nu, n + 2 * nu))
    W[:n, :n] = A * h
    W[:n, n : n + nu] = B * h
    W[n : n + nu, n + nu :] = np.eye(nu)
    E = sla.expm(W)
    return E[:n, :n].copy(), E[:n, n : n + nu].copy(), E[:n, n + nu :].copy()


def active_inputs(plant: TransientPlant, flags: Flags, gyro_n: int, noise: bool) -> NDArray:
    """The columns of the input layout (`transient.plant`) that can be nonzero in a run:
    the actuator force and voltage corrections only with the nonlinear forces and the
    amplifier limits, the catchers only with contact, the runout only with runout terms
    or noise; unbalances, the gyroscopic correction of a ramp and the constant always.

    Parameters
    ----------
    plant : TransientPlant
        The plant.
    flags : Flags
        The nonlinear elements that act.
    gyro_n : int
        Number of gyroscopic-correction inputs (0 at a constant speed).
    noise : bool
        Whether sensor noise is added.

    Returns
    -------
    ndarray of int64
        The column indices, ascending.
    """
    m, c, u = plant.n_ch, plant.n_catchers, plant.n_unbalances
    on = np.zeros(3 * m + 2 * c + 2 * u + gyro_n + 1, dtype=bool)
    on[:m] = flags.forces
    on[m : 2 * m] = flags.amplifier_limits
    on[2 * m : 2 * m + 2 * c] = flags.catchers
    o = 2 * m + 2 * c
    on[o : o + 2 * u] = True
    on[o + 2 * u : o + 2 * u + m] = noise or plant.runout[0].size > 0
    on[o + 2 * u + m :] = True
    return np.flatnonzero(on).astype(np.int64)


def _noise(plant: TransientPlant, n_steps: int, rms: float, seed: int) -> NDArray:
    if rms <= 0.0 or plant.n_ch == 0:
        return np.zeros((0, max(plant.n_ch, 1)))
    rng = np.random.default_rng(seed)
    return rng.normal(0.0, rms, (n_steps + 1, plant.n_ch))


def _empty_circuit() -> K.Circuit:
    """The circuit of a plant without magnetic bearings (no branches)."""
    i0 = np.zeros(1, dtype=np.int64)
    ie = np.zeros(0, dtype=np.int64)
    f = np.zeros(0)
    return K.Circuit(
        bbr=i0, bnodes=ie, tail=ie, head=ie, R0=f, gy=f, gz=f, m0=f, ky=f, kz=f, seg=i0,
        slen=f, sarea=f, cpar=np.zeros((0, 6)), fmax=f, htop=f, derate=f, garea=f, kd=f, ki=f,
        mmin=f, lin=np.zeros((0, 9)), lini=np.zeros((0, 2), dtype=np.int64),
    )  # fmt: skip


def run_fast(
    plant: TransientPlant,
    x0: NDArray,
    t_end: float,
    speed: Speed,
    flags: Flags,
    dt: float,
    record_dt: float,
    noise_rms: float = 0.0,
    seed: int = 0,
    model: str = "",
) -> TransientResult:
    """Integrate with the compiled ETD2 kernel (any plant; meant for a reduced one).

    Parameters
    ----------
    plant : TransientPlant
        The plant (full or reduced) the run integrates.
    x0 : ndarray
        Initial state, shape (n_states,).
    t_end : float
        Duration, s.
    speed : Speed
        The spin speed law.
    flags : Flags
        The nonlinear elements that act.
    dt : float
        Time step, s (rounded so that a whole number of steps fills ``t_end``).
    record_dt : float
        Recording interval, s (a whole number of steps).
    noise_rms : float
        RMS of the white sensor noise added per step, m (0: none).
    seed : int
        Seed of the noise generator.
    model : str
        The model's name, recorded in the result.

    Returns
    -------
    TransientResult
        The recorded histories, the status, the wall time and the number of steps.
    """
    t0 = time.perf_counter()
    n_steps = max(1, round(t_end / dt))
    h = t_end / n_steps
    stride = max(1, round(record_dt / h))
    Phi, G1, G2, kmodel, limit, nnm = _prepare(plant, speed, flags, h, t_end,
                                               _noise(plant, n_steps, noise_rms, seed))  # fmt: skip
    x0 = np.ascontiguousarray(x0, dtype=float)
    rec = _recording(plant, kmodel, n_steps // stride + 1)
    out = K.etd2(Phi, G1, G2, x0, 0.0, h, n_steps, stride, kmodel, limit, plant.rec_rows, nnm,
                 np.zeros(0), rec, 0)  # fmt: skip
    status, k, t, d, i, v, f, b, c, xf, _ = out
    res = make_result(plant, "fast", model, STATUS[int(status)], t[:k], d[:k], i[:k], v[:k], f[:k],
                  b[:k], c[:k], speed, xf)  # fmt: skip
    return replace(res, wall_time_s=time.perf_counter() - t0, n_steps=n_steps)


def _recording(plant: TransientPlant, kmodel: K.Model, n_rows: int) -> tuple:
    """`kernels.recording` for this plant and its kernel model, ``n_rows`` samples."""
    nbr = kmodel.circuit.tail.shape[0]
    return K.recording(n_rows, plant.rec_rows.size, plant.n_ch, nbr, plant.n_catchers)


def _prepare(plant: TransientPlant, speed: Speed, flags: Flags, h: float, t_end: float,
             noise: NDArray) -> tuple:  # fmt: skip
    """ETD2 matrices at step h, the kernel's model tuple, the current limit and the
    circuit's node count, for a run of length t_end (a ramp's reference speed)."""
    if speed.ramped:
        om_ref = speed.omega0 + 0.5 * speed.alpha * min(t_end, speed.t_ramp)
        Bu = np.hstack([plant.B[:, :-1], plant.Bgyro, plant.B[:, -1:]])
        gyro_n = plant.Bgyro.shape[1]
    else:
        om_ref = speed.omega0
        Bu = plant.B
        gyro_n = 0
    A = plant.A0 + om_ref * plant.A1
    active = active_inputs(plant, flags, gyro_n, noise.size > 0)
    Phi, G1, G2 = etd_matrices(A, Bu[:, active], h)
    m = plant.n_ch
    if plant.circuit is not None:
        circ = plant.circuit.kernel_tuple(plant.kd, plant.ki)
        nnm = plant.circuit.n_nodes_max
    else:
        circ = _empty_circuit()
        nnm = 0
    cats = np.array(
        [
            [c.clearance, c.stiffness, c.damping, c.friction, c.journal_radius,
             c.slip_regularization]
            for c in plant.catchers
        ],
        dtype=float,
    ).reshape(-1, 6)  # fmt: skip
    kmodel = K.Model(
        CY=np.ascontiguousarray(plant.CY),
        DY=np.ascontiguousarray(plant.DY),
        n_channels=m,
        n_catchers=plant.n_catchers,
        n_unbalances=plant.n_unbalances,
        circuit=circ,
        amplifiers=K.Amplifiers(plant.kamp, plant.gamma, plant.inductance, plant.voltage_limit),
        catchers=cats,
        unbalance=plant.unbalance,
        speed=K.SpeedLaw(speed.omega0, speed.alpha, speed.t_ramp),
        runout=K.Runout(*plant.runout),
        noise=noise,
        gyro_lo=plant.gyro_lo,
        gyro_n=gyro_n,
        omega_ref=om_ref,
        switches=flags.switches(),
        active=active,
    )
    limit = K.CurrentLimit(plant.current_limit, plant.amp_index, plant.amp_gain)
    return Phi, G1, G2, kmodel, limit, nnm


def run_fast_until_steady(
    plant: TransientPlant,
    x0: NDArray,
    t_max: float,
    speed: Speed,
    flags: Flags,
    dt: float,
    record_dt: float,
    window_s: float,
    judged_nodes: list[int],
    decay_rate: float,
    tolerance: float,
    noise_rms: float = 0.0,
    seed: int = 0,
    model: str = "",
) -> TransientResult:
    """`run_fast` at a constant speed, stopped once the orbit has settled.

    The run is integrated window by window (each ``window_s`` long, a whole number of
    revolutions, so the unbalance and runout phases carry over; the sensor noise is the
    same sequence as one long run's).  After each window the orbit amplitude a_k of
    every judged node (the largest distance from the window's centre, as
    `metrics.steady_amplitude`) is compared with its previous window's.  What is left
    of the transient decays at least as fast as the slowest closed-loop mode, by
    ρ = exp(−σ_min T_w) per window, so the amplitude can still move by at most
    |a_k − a_{k−1}| ρ / (1 − ρ) (a geometric tail).  The run stops when that bound is
    below ``tolerance`` × a_k at every judged node for two windows in a row, or at
    ``t_max``.  Each window
    continues the last one's ETD2 history (its previous inputs), so the windows make
    the same trajectory as one long run.

    Parameters
    ----------
    plant : TransientPlant
        The plant (full or reduced).
    x0 : ndarray
        Initial state, shape (n_states,).
    t_max : float
        Longest duration, s (the run's length when it never settles).
    speed : Speed
        A constant spin speed.
    flags : Flags
        The nonlinear elements that act.
    dt : float
        Time step, s (rounded so that a whole number of recording strides fills a window).
    record_dt : float
        Recording interval, s.
    window_s : float
        Length of a window, s: a whole number of revolutions.
    judged_nodes : list of int
        1-based recorded nodes whose orbits decide (the bearings).
    decay_rate : float
        σ_min, the slowest closed-loop decay rate, 1/s (> 0).
    tolerance : float
        Bound on the relative change of the amplitude still to come, -.
    noise_rms : float, default 0.0
        RMS sensor noise, m.
    seed : int, default 0
        Seed of the noise.
    model : str, default ""
        The model's name, recorded in the result.

    Returns
    -------
    TransientResult
        The recorded histories up to the stop, the status, the wall time and the steps.
    """
    if speed.ramped:
        raise ValueError("run_fast_until_steady needs a constant speed")
    t0 = time.perf_counter()
    stride = max(1, round(record_dt / dt))
    n_w = stride * max(1, round(window_s / (dt * stride)))
    h = window_s / n_w
    n_windows = max(2, math.ceil(t_max / window_s - 1e-9))
    noise = _noise(plant, n_windows * n_w, noise_rms, seed)
    Phi, G1, G2, kmodel, limit, nnm = _prepare(plant, speed, flags, h, t_max, noise)
    rho = math.exp(-max(decay_rate, 0.0) * window_s)
    tail = rho / (1.0 - rho) if rho < 1.0 else math.inf
    cols = [2 * plant.rec_nodes.index(k) for k in judged_nodes]
    x = np.ascontiguousarray(x0, dtype=float)
    u_last = np.zeros(0)  # the first window starts with an ETD1 step, as any run
    per = n_w // stride  # samples a window adds (its first one is the last window's end)
    rec = _recording(plant, kmodel, n_windows * per + 1)
    prev, calm, status, k, k0, n_run = None, 0, 0, 0, 0, 0
    for w in range(n_windows):
        km = kmodel._replace(noise=noise[w * n_w : (w + 1) * n_w + 1]) if noise.size else kmodel
        k0 = w * per
        out = K.etd2(Phi, G1, G2, x, w * window_s, h, n_w, stride, km, limit, plant.rec_rows,
                     nnm, u_last, rec, k0)  # fmt: skip
        status, k, _, d, _, _, _, _, _, x, u_last = out
        n_run = w + 1
        if int(status) != K.OK:
            break
        amp = np.array([orbit_amplitude(d[k0 + 1 : k, j : j + 2].T) for j in cols])
        if prev is not None:  # every judged node against its own last window
            still = np.abs(amp - prev) * tail > tolerance * amp
            calm = 0 if np.any(still) else calm + 1
            if calm >= 2:
                break
        prev = amp
    t, d, i, v, f, b, c = (a[:k] for a in rec)
    res = make_result(plant, "fast", model, STATUS[int(status)], t, d, i, v, f, b, c, speed, x)
    steps = (n_run - 1) * n_w + max(k - k0 - 1, 0) * stride
    return replace(res, wall_time_s=time.perf_counter() - t0, n_steps=steps)
