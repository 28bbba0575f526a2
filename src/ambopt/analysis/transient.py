"""Time transients of the closed loop, linear and nonlinear (reference §§ 4.2.4–4.4).

Model: the transient plant (``transient_plant``): the linearized closed loop plus
correction inputs through which the nonlinear elements act: actuator forces from the
magnetic circuits with B–H saturation (at the relative rotor displacement and the
filtered coil currents), amplifier voltage clipping and current limit around the
current loop (eqs. 41–45), catcher contact with friction, gravity (−z), static loads,
unbalance at a constant or ramped speed, sensor runout and noise.  ``linear`` switches
every correction off (linearized forces, no limits, no catchers).

Two paths:

* ``reference``: the full model, scipy ``solve_ivp`` (Radau) at tight tolerances; the
  nonlinear elements are the Python actuator models (``actuator.state``), the
  ``SaturatingAmplifier`` law and ``catcher.contact_force``; the Jacobian is A(Ω) plus
  finite differences of the corrections through the few outputs they read.  The current
  limit holds |i| ≤ i_sat by zeroing an outward di/dt.
* ``fast``: the reduced plant, the compiled ETD2 kernel (``_kernels``) with fixed step;
  the current limit is a projection after each step.

The quantities the reference and the design studies use (levitation success eq. 166,
settling time, steady amplitude, D_max and its ISO 14839-2 zone) are computed by
``levitation_metrics`` and ``unbalance_metrics``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from ..catcher import contact_force
from ..config.schema import LevitationConfig, TransientConfig, UnbalanceTransientConfig
from ..standards import iso14839_2_zone
from . import _kernels as K
from .transient_plant import TransientPlant, build_plant, reduce_plant
from .waterfall import waterfall

__all__ = [
    "Flags",
    "Speed",
    "TransientResult",
    "etd_matrices",
    "levitation_metrics",
    "plant_for",
    "rigid_offset_state",
    "run_fast",
    "run_reference",
    "simulate",
    "static_equilibrium",
    "unbalance_metrics",
]

STATUS = {
    K.OK: "ok",
    K.NONFINITE: "diverged (non-finite state)",
    K.GAP_CLOSED: "the rotor closed an air gap",
    K.CIRCUIT_FAILED: "magnetic circuit did not converge",
}


@dataclass(frozen=True)
class Flags:
    """Which nonlinear elements act: circuit forces, amplifier limits, catchers."""

    forces: bool = True
    amplifier_limits: bool = True
    catchers: bool = True

    @classmethod
    def of_model(cls, model: str) -> Flags:
        """``nonlinear``: all on; ``linear``: all off."""
        on = model == "nonlinear"
        return cls(on, on, on)

    def array(self) -> NDArray:
        """As the kernel's int array."""
        return np.array([self.forces, self.amplifier_limits, self.catchers], dtype=np.int64)


@dataclass(frozen=True)
class Speed:
    """Spin speed Ω(t) = Ω₀ + α t up to t_ramp, constant after (rad/s)."""

    omega0: float
    alpha: float = 0.0
    t_ramp: float = math.inf

    @classmethod
    def rpm(cls, rpm: float) -> Speed:
        """Constant speed in rpm."""
        return cls(rpm * math.pi / 30)

    @classmethod
    def ramp(cls, rpm0: float, rpm1: float, duration: float) -> Speed:
        """Linear ramp rpm0 → rpm1 over ``duration`` s."""
        w0, w1 = rpm0 * math.pi / 30, rpm1 * math.pi / 30
        return cls(w0, (w1 - w0) / duration, duration)

    def at(self, t: float) -> tuple[float, float, float]:
        """(Ω, Ω̇, rotation angle) at t."""
        return K._speed(t, self.omega0, self.alpha, self.t_ramp)

    @property
    def ramped(self) -> bool:
        """True for a speed ramp."""
        return self.alpha != 0.0


@dataclass(frozen=True)
class TransientResult:
    """Recorded time histories (columns: time)."""

    method: str
    model: str
    status: str
    time_s: NDArray
    nodes: tuple[int, ...]  # 1-based recorded nodes
    displacement: NDArray  # (n_nodes, 2, n_t) y, z, m
    labels: tuple[str, ...]  # channels
    current: NDArray  # (m, n_t) coil (control) current, A
    voltage: NDArray  # (m, n_t) amplifier output voltage, V
    force: NDArray  # (m, n_t) actuator force on the rotor, N
    bearing_names: tuple[str, ...]
    flux_density: tuple[NDArray, ...]  # per bearing (n_gaps, n_t), T
    catcher_nodes: tuple[int, ...]
    catcher_force: NDArray  # (n_c, 3, n_t): F_y, F_z (N), torque (N·m)
    speed_rad_s: NDArray
    final_state: NDArray = field(repr=False)
    wall_time_s: float = 0.0
    n_steps: int = 0

    @property
    def ok(self) -> bool:
        """True when the integration ran to its end."""
        return self.status == "ok"

    def node(self, k: int) -> NDArray:
        """(2, n_t) displacement (y, z) of 1-based node k."""
        return self.displacement[self.nodes.index(k)]

    def max_flux_density(self) -> float:
        """Largest |B| over gaps and time, T (nan without bearings)."""
        vals = [float(np.abs(b).max()) for b in self.flux_density if b.size]
        return max(vals) if vals else math.nan


# ------------------------------------------------------------------------ initial states
def rigid_offset_state(
    plant: TransientPlant, y: float, z: float, settle_electronics: bool = False
) -> NDArray:
    """State with the rotor translated rigidly by (y, z) m, at rest; electronics zero or
    settled on the offset with the amplifiers off (``state_of_displacement``)."""
    n = plant.system.n_dof
    q = np.zeros(n)
    q[1::6] = y
    q[2::6] = z
    return plant.state_of_displacement(q, settle_electronics)


# ------------------------------------------------------------------- Python inputs (ref.)
def _runout(plant: TransientPlant, ang: float, out: NDArray) -> None:
    out[:] = 0.0
    ch, order, amp, ph = plant.runout
    for j in range(ch.size):
        out[ch[j]] += amp[j] * math.cos(order[j] * ang + ph[j])


def py_inputs(
    plant: TransientPlant,
    t: float,
    x: NDArray,
    flags: Flags,
    speed: Speed,
    dynamic: bool = True,
    diagnostics: bool = False,
) -> tuple[NDArray, dict[str, Any]]:
    """Corrections u (layout of ``TransientPlant.B``) and diagnostics at (t, x), computed
    with the Python element models.  ``dynamic=False`` leaves out unbalance and runout
    (static equilibrium); ``diagnostics`` also solves the circuits of a linear model
    (for its flux densities)."""
    m = plant.n_ch
    om, omd, ang = speed.at(t)
    r = np.zeros(m)
    if dynamic:
        _runout(plant, ang, r)
    Y = plant.CY @ x + plant.DY @ r
    u = np.zeros(plant.B.shape[1])
    force = np.zeros(m)
    volt = np.zeros(m)
    flux = []
    for b, act in enumerate(plant.actuators):
        cy, cz = 2 * b, 2 * b + 1
        lin = plant.kd[[cy, cz]] * Y[[cy, cz]] + plant.ki[[cy, cz]] * Y[[m + cy, m + cz]]
        if not (flags.forces or diagnostics):
            force[[cy, cz]] = lin
            continue
        st = act.state(Y[cy], Y[cz], Y[m + cy], Y[m + cz])
        flux.append(np.asarray(st.gap_flux_density, dtype=float))
        if flags.forces:
            u[[cy, cz]] = st.force - lin
            force[[cy, cz]] = st.force
        else:
            force[[cy, cz]] = lin
    i = Y[2 * m : 3 * m]
    vin = Y[3 * m : 4 * m]
    v = plant.kamp * (vin - plant.gamma * i)
    if flags.amplifier_limits:
        vc = np.clip(v, -plant.voltage_limit, plant.voltage_limit)
        u[m : 2 * m] = (vc - v) / plant.inductance
        volt[:] = vc
    else:
        volt[:] = v
    fc = np.zeros((plant.n_catchers, 3))
    off = 2 * m
    for c, cb in enumerate(plant.catchers):
        yy = Y[4 * m + 4 * c : 4 * m + 4 * c + 4]
        if flags.catchers:
            fc[c] = contact_force(cb, yy[0], yy[1], yy[2], yy[3], om)
        u[off + 2 * c : off + 2 * c + 2] = fc[c, :2]
    off += 2 * plant.n_catchers
    if dynamic:
        for k, (me, ph) in enumerate(plant.unbalance):
            th = ang + ph
            u[off + 2 * k] = me * (om * om * math.cos(th) + omd * math.sin(th))
            u[off + 2 * k + 1] = me * (om * om * math.sin(th) - omd * math.cos(th))
    off += 2 * plant.n_unbalances
    u[off : off + m] = r
    u[-1] = 1.0
    diag = {"Y": Y, "force": force, "volt": volt, "catcher": fc, "flux": flux}
    return u, diag


def _equilibrated_lstsq(A: NDArray):
    """Least-squares solver of A x = r after scaling A's rows and columns to unit largest
    entries.  The closed-loop A mixes 1e5 1/s electronics with mechanical rows and is
    singular along free axial/torsional motion: unscaled, the SVD cut-off drops the
    meaningful small singular values with the null ones (seen: a static sag of 0.6 mm
    instead of 84 µm)."""
    r = 1.0 / np.maximum(np.abs(A).max(axis=1), 1e-300)
    As = A * r[:, None]
    c = 1.0 / np.maximum(np.abs(As).max(axis=0), 1e-300)
    As = As * c[None, :]
    U, sv, Vt = np.linalg.svd(As)
    keep = sv > sv[0] * max(A.shape) * np.finfo(float).eps
    inv = np.where(keep, 1.0 / np.where(keep, sv, 1.0), 0.0)

    def solve(rhs: NDArray) -> NDArray:
        return c * (Vt.T @ (inv * (U.T @ (r * rhs))))

    return solve


def static_equilibrium(
    plant: TransientPlant, flags: Flags, speed_rpm: float = 0.0, max_iter: int = 200
) -> tuple[NDArray, bool]:
    """Static equilibrium under gravity and static loads: returns (state, converged).

    The fixed point x = G(x) = A⁻¹(−b − B u(x)) of the nonlinear corrections u (bearing
    forces, catcher contact), accelerated by Anderson mixing of depth 5 (Walker & Ni 2011,
    type II).  The plain iteration contracts by the ratio of the nonlinear to the linear
    bearing stiffness, which nears 1 for a strongly saturated or unipolar bearing (0.79 per
    step measured on the reference's ch. 9 design B: 110 steps to 1e-12), where the
    mixing takes about 15.  A mixed step that the model cannot evaluate (a closed gap)
    restarts the history from the last plain step.  Converged: max|G(x) − x| at most
    1e-12 of max|G(x)|."""
    sp = Speed.rpm(speed_rpm)
    A = plant.A0 + sp.omega0 * plant.A1
    b = plant.B[:, -1]
    flags_s = replace(flags, amplifier_limits=False)
    solve = _equilibrated_lstsq(A)
    x = solve(-b)
    if not (flags_s.forces or flags_s.catchers):
        return x, True

    def G(xk: NDArray) -> NDArray | None:
        try:
            u, _ = py_inputs(plant, 0.0, xk, flags_s, sp, dynamic=False)
        except (ValueError, RuntimeError):
            return None
        u[-1] = 0.0
        g = solve(-(b + plant.B @ u))
        return g if np.all(np.isfinite(g)) else None

    depth = 5
    xs: list[NDArray] = []  # iterates and their residuals f = G(x) − x (the history)
    fs: list[NDArray] = []
    last_plain = x
    for _ in range(max_iter):
        g = G(x)
        if g is None:
            if not xs:  # a plain step failed: no equilibrium reachable
                return x, False
            x, xs, fs = last_plain, [], []  # restart from the last plain iterate
            continue
        f = g - x
        if np.max(np.abs(f)) <= 1e-12 * max(np.max(np.abs(g)), 1e-30):
            return g, True
        xs.append(x)
        fs.append(f)
        if len(xs) > depth + 1:
            xs.pop(0)
            fs.pop(0)
        last_plain = g
        if len(fs) < 2:
            x = g
            continue
        dF = np.column_stack([fs[i + 1] - fs[i] for i in range(len(fs) - 1)])
        dX = np.column_stack([xs[i + 1] - xs[i] for i in range(len(xs) - 1)])
        gamma = np.linalg.lstsq(dF, f, rcond=None)[0]
        x = g - (dX + dF) @ gamma
    return x, False


# --------------------------------------------------------------------------- fast path
def etd_matrices(A: NDArray, B: NDArray, h: float) -> tuple[NDArray, NDArray, NDArray]:
    """e^{hA}, h φ₁(hA) B and h φ₂(hA) B from one exponential of an augmented matrix."""
    n, nu = A.shape[0], B.shape[1]
    W = np.zeros((n + 2 * nu, n + 2 * nu))
    W[:n, :n] = A * h
    W[:n, n : n + nu] = B * h
    W[n : n + nu, n + nu :] = np.eye(nu)
    E = sla.expm(W)
    return E[:n, :n].copy(), E[:n, n : n + nu].copy(), E[:n, n + nu :].copy()


def _noise(plant: TransientPlant, n_steps: int, rms: float, seed: int) -> NDArray:
    if rms <= 0.0 or plant.n_ch == 0:
        return np.zeros((0, max(plant.n_ch, 1)))
    rng = np.random.default_rng(seed)
    return rng.normal(0.0, rms, (n_steps + 1, plant.n_ch))


def _empty_circuit() -> tuple:
    i0 = np.zeros(1, dtype=np.int64)
    ie = np.zeros(0, dtype=np.int64)
    f = np.zeros(0)
    return (i0, ie, ie, ie, f, f, f, f, f, f, i0, f, f, np.zeros((0, 6)), f, f, f, f, f, f, f)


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
    """Integrate with the compiled ETD2 kernel (any plant; meant for a reduced one)."""
    t0 = time.perf_counter()
    n_steps = max(1, round(t_end / dt))
    h = t_end / n_steps
    stride = max(1, round(record_dt / h))
    if speed.ramped:
        om_ref = speed.omega0 + 0.5 * speed.alpha * min(t_end, speed.t_ramp)
        Bu = np.hstack([plant.B[:, :-1], plant.Bgyro, plant.B[:, -1:]])
        gyro_n = plant.Bgyro.shape[1]
    else:
        om_ref = speed.omega0
        Bu = plant.B
        gyro_n = 0
    A = plant.A0 + om_ref * plant.A1
    Phi, G1, G2 = etd_matrices(A, Bu, h)
    m = plant.n_ch
    if plant.circuit is not None:
        circ = plant.circuit.kernel_tuple(plant.kd, plant.ki)
        nnm = plant.circuit.n_nodes_max
    else:
        circ = _empty_circuit()
        nnm = 0
    amps = (plant.kamp, plant.gamma, plant.inductance, plant.voltage_limit)
    cats = np.array(
        [
            [c.clearance, c.stiffness, c.damping, c.friction, c.journal_radius,
             c.slip_regularization]
            for c in plant.catchers
        ],
        dtype=float,
    ).reshape(-1, 6)  # fmt: skip
    out = K.etd2(
        Phi, G1, G2, np.ascontiguousarray(x0, dtype=float), 0.0, h, n_steps, stride,
        np.ascontiguousarray(plant.CY), np.ascontiguousarray(plant.DY), m, plant.n_catchers,
        plant.n_unbalances, circ, amps, plant.current_limit, plant.amp_index, plant.amp_gain,
        cats, plant.unbalance, (speed.omega0, speed.alpha, speed.t_ramp), plant.runout,
        _noise(plant, n_steps, noise_rms, seed), plant.gyro_lo, gyro_n, om_ref,
        flags.array(), plant.rec_rows, nnm,
    )  # fmt: skip
    status, k, t, d, i, v, f, b, c, xf = out
    res = _result(plant, "fast", model, STATUS[int(status)], t[:k], d[:k], i[:k], v[:k], f[:k],
                  b[:k], c[:k], speed, xf)  # fmt: skip
    return replace(res, wall_time_s=time.perf_counter() - t0, n_steps=n_steps)


def _result(plant, method, model, status, t, d, i, v, f, b, c, speed, xf) -> TransientResult:
    nn = len(plant.rec_nodes)
    disp = d.T.reshape(nn, 2, t.size)
    flux = []
    if plant.circuit is not None:
        for gaps in plant.circuit.gap_branches:
            flux.append(b.T[list(gaps)])
    cf = c.T.reshape(plant.n_catchers, 3, t.size)
    om = np.array([speed.at(tt)[0] for tt in t])
    return TransientResult(
        method=method,
        model=model,
        status=status,
        time_s=t,
        nodes=plant.rec_nodes,
        displacement=disp,
        labels=plant.labels,
        current=i.T.copy(),
        voltage=v.T.copy(),
        force=f.T.copy(),
        bearing_names=plant.bearing_names,
        flux_density=tuple(flux),
        catcher_nodes=plant.catcher_nodes,
        catcher_force=cf,
        speed_rad_s=om,
        final_state=xf,
    )


# ---------------------------------------------------------------------- reference path
def run_reference(
    plant: TransientPlant,
    x0: NDArray,
    t_end: float,
    speed: Speed,
    flags: Flags,
    record_dt: float,
    rtol: float = 1e-7,
    atol: float = 1e-12,
    model: str = "",
    method: str = "Radau",
) -> TransientResult:
    """Integrate the (full) plant with scipy's implicit ``solve_ivp``."""
    t0 = time.perf_counter()
    m = plant.n_ch
    amp_idx = plant.amp_index
    amp_c = plant.amp_gain
    B = plant.B
    nl_rows = np.arange(4 * m + 4 * plant.n_catchers)
    CYn = plant.CY[nl_rows]
    count = [0]

    A_const = None if speed.ramped else plant.A0 + speed.omega0 * plant.A1

    def A_of(t):
        if A_const is not None:
            return A_const
        return plant.A0 + speed.at(t)[0] * plant.A1

    def rhs(t, x):
        count[0] += 1
        u, diag = py_inputs(plant, t, x, flags, speed)
        dx = A_of(t) @ x + B @ u
        if flags.amplifier_limits:
            i = diag["Y"][2 * m : 3 * m]
            for a in range(m):
                di = amp_c[a] * dx[amp_idx[a]]
                lim = plant.current_limit[a]
                if (i[a] >= lim and di > 0) or (i[a] <= -lim and di < 0):
                    dx[amp_idx[a]] = 0.0
        return dx

    # u depends on x only through C_n x: differentiate along an orthonormal basis of
    # the row space of C_n (directions outside it do not change u)
    if nl_rows.size:
        _, sv, Vt = np.linalg.svd(CYn, full_matrices=False)
        Q = Vt[sv > 1e-12 * sv.max()] if sv.size and sv.max() > 0 else np.zeros((0, x0.size))
    else:
        Q = np.zeros((0, x0.size))
    any_nl = flags.forces or flags.amplifier_limits or flags.catchers

    def jac(t, x):
        J = A_of(t).copy()
        if not any_nl or Q.shape[0] == 0:
            return J
        u0, _ = py_inputs(plant, t, x, flags, speed)
        hstep = 1e-7
        dU = np.empty((u0.size, Q.shape[0]))
        for j in range(Q.shape[0]):
            up, _ = py_inputs(plant, t, x + hstep * Q[j], flags, speed)
            dU[:, j] = (up - u0) / hstep
        return J + B @ (dU @ Q)

    n_rec = round(t_end / record_dt) + 1
    t_eval = np.linspace(0.0, t_end, n_rec)
    status = "ok"
    try:
        sol = solve_ivp(
            rhs, (0.0, t_end), x0, method=method, t_eval=t_eval, jac=jac, rtol=rtol, atol=atol
        )
        if not sol.success:
            status = f"integration failed: {sol.message}"
        T, X = sol.t, sol.y
    except (ValueError, RuntimeError) as exc:
        status = f"integration failed: {exc}"
        T, X = np.zeros(1), x0[:, None]
    nt = T.size
    d = np.zeros((nt, plant.rec_rows.size))
    i = np.zeros((nt, m))
    v = np.zeros((nt, m))
    f = np.zeros((nt, m))
    nbr = plant.circuit.R0.size if plant.circuit is not None else 0
    b = np.zeros((nt, nbr))
    c = np.zeros((nt, 3 * plant.n_catchers))
    for k in range(nt):
        _, dg = py_inputs(plant, T[k], X[:, k], flags, speed, diagnostics=True)
        Y = dg["Y"]
        d[k] = Y[plant.rec_rows]
        i[k] = Y[2 * m : 3 * m]
        v[k] = dg["volt"]
        f[k] = dg["force"]
        if nbr:
            for bb, gaps in enumerate(plant.circuit.gap_branches):
                b[k, list(gaps)] = dg["flux"][bb]
        c[k] = dg["catcher"].ravel()
    res = _result(plant, "reference", model, status, T, d, i, v, f, b, c, speed, X[:, -1])
    return replace(res, wall_time_s=time.perf_counter() - t0, n_steps=count[0])


# ---------------------------------------------------------------------------- dispatch
def simulate(
    plant: TransientPlant,
    x0: NDArray,
    t_end: float,
    speed: Speed,
    model: str = "nonlinear",
    method: str = "fast",
    dt: float = 1e-5,
    record_dt: float = 5e-5,
    flags: Flags | None = None,
    noise_rms: float = 0.0,
    seed: int = 0,
) -> TransientResult:
    """Run a transient with the chosen model and path (``plant`` must fit the path)."""
    fl = flags if flags is not None else Flags.of_model(model)
    if method == "fast":
        return run_fast(plant, x0, t_end, speed, fl, dt, record_dt, noise_rms, seed, model)
    if method == "reference":
        return run_reference(plant, x0, t_end, speed, fl, record_dt, model=model)
    raise ValueError(f"method must be 'fast' or 'reference', not {method!r}")


# ------------------------------------------------------------------------------ metrics
def levitation_metrics(
    res: TransientResult,
    bearing_nodes: list[int],
    catcher_clearance: float,
    initial_z: float,
    plant: TransientPlant,
) -> dict[str, Any]:
    """The `levitation` section: eq. 166 success, settling, peaks, saturation flags.

    Eq. 166 asks for a lift z_ss − z₀ of more than half the catcher clearance from a
    start on the catchers, z₀ = −c_cb: the rotor must come at least halfway from its
    start to the centre.  The same halfway rule, |z₀|/2, is applied to any start (ch. 8
    starts at 40 % of the air gap below the centre, where c_cb/2 could never be met).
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
    """Largest flux density of eqs. 142–143, T: per bearing one circuit solve with
    i_cy = i_cz = i_max at the rotor displacement of the instant of its largest control
    current (nan without actuators; inf where that displacement closes a gap)."""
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
    """Largest distance of the (y, z) orbit from its centre over the last ``window_s``,
    m: the semi-major axis of a steady elliptical orbit."""
    sel = res.time_s >= res.time_s[-1] - window_s
    yz = res.node(node)[:, sel]
    c = yz.mean(axis=1, keepdims=True)
    return float(np.max(np.hypot(*(yz - c))))


def unbalance_metrics(
    res: TransientResult,
    bearing_nodes: list[int],
    speed_rpm: float,
    revolutions: int,
    min_clearance: float,
    plant: TransientPlant,
) -> dict[str, Any]:
    """The `unbalance_transient` section: steady amplitude, D_max and its zone, peaks."""
    period = 60.0 / speed_rpm if speed_rpm > 0 else res.time_s[-1] / 4
    win = revolutions * period
    amps = [steady_amplitude(res, k, win) for k in bearing_nodes]
    prev = []
    sel_prev = (res.time_s >= res.time_s[-1] - 2 * win) & (res.time_s < res.time_s[-1] - win)
    for k in bearing_nodes:
        yz = res.node(k)[:, sel_prev]
        if yz.shape[1]:
            prev.append(float(np.max(np.hypot(*(yz - yz.mean(axis=1, keepdims=True))))))
    steady = bool(prev) and all(
        abs(a - p) <= 0.01 * max(a, 1e-30) for a, p in zip(amps, prev, strict=True)
    )
    dmax = max(float(np.max(np.hypot(*res.node(k)))) for k in bearing_nodes)
    sel = res.time_s >= res.time_s[-1] - win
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


# ------------------------------------------------------------------ configured studies
@dataclass(frozen=True)
class TransientStudy:
    """A run and its summary (one results.json section)."""

    result: TransientResult
    summary: dict[str, Any]
    linear: TransientResult | None = None  # the linear counterpart, when compared


def plant_for(system, method: str, bearings_on: bool = True, closed_loop=None) -> TransientPlant:
    """The plant a path integrates: full for ``reference``, reduced for ``fast``
    (``closed_loop``: an already built closed loop of the system, to reuse)."""
    full = build_plant(system, bearings_on=bearings_on, closed_loop=closed_loop)
    if method == "fast":
        return reduce_plant(full, _settings(system).max_mode_frequency_hz)
    return full


def _settings(system) -> TransientConfig:
    return system.config.transient or TransientConfig()


def _run(plant, x0, t_end, speed, model, tr, flags=None, dt=None) -> TransientResult:
    return simulate(
        plant, x0, t_end, speed, model=model, method=tr.method, dt=dt or tr.time_step_s,
        record_dt=tr.record_interval_s, flags=flags, noise_rms=tr.sensor_noise_m, seed=tr.seed,
    )  # fmt: skip


def min_clearance(system) -> float:
    """Smallest radial clearance: the catchers' (or the AMB air gaps without catchers), m."""
    cfg = system.config
    if cfg.catchers:
        return min(c.clearance_m for c in cfg.catchers)
    gaps = [b.air_gap_m for b in cfg.bearings if hasattr(b, "air_gap_m")]
    return min(gaps) if gaps else math.inf


def levitation(system, plant: TransientPlant | None = None) -> TransientStudy:
    """Lift-off from the catchers (``transient.levitation``), with its linear counterpart
    when ``compare_linear``."""
    tr = _settings(system)
    lv = tr.levitation or LevitationConfig()
    plant = plant if plant is not None else plant_for(system, tr.method)
    if not lv.static_loads:
        plant = plant.without_static_loads()
    clr = min_clearance(system)
    y0, z0 = lv.initial_position_m if lv.initial_position_m is not None else (0.0, -clr)
    x0 = rigid_offset_state(plant, y0, z0, lv.initial_electronics == "settled")
    sp = Speed.rpm(lv.speed_rpm)
    res = _run(plant, x0, lv.duration_s, sp, tr.model, tr)
    nodes = list(plant.catcher_nodes) or [b.node for b in system.config.bearings]
    summ = levitation_metrics(res, nodes, clr, z0, plant)
    lin = None
    if tr.compare_linear and tr.model != "linear":
        lin = _run(plant, x0, lv.duration_s, sp, "linear", tr)
        summ["linear"] = levitation_metrics(lin, nodes, clr, z0, plant)
    return TransientStudy(res, summ, lin)


def settle_time(plant: TransientPlant, speed_rpm: float) -> float:
    """Time for the slowest closed-loop mode to decay by e⁻⁸, s (0.05 … 2 s)."""
    A = plant.A0 + speed_rpm * math.pi / 30 * plant.A1
    ev = np.linalg.eigvals(A)
    decay = -ev.real[np.abs(ev) > 1e-6]
    decay = decay[decay > 0]
    if decay.size == 0:
        return 2.0
    return float(min(max(8.0 / decay.min(), 0.05), 2.0))


def unbalance_transient(system, plant: TransientPlant | None = None) -> TransientStudy:
    """Unbalance transient from the static equilibrium (``transient.unbalance``)."""
    tr = _settings(system)
    ut = tr.unbalance or UnbalanceTransientConfig()
    rpm = ut.speed_rpm if ut.speed_rpm is not None else system.config.operating.speed_rpm
    if rpm <= 0:
        raise ValueError("transient.unbalance.speed_rpm: need a speed > 0 (or operating.speed_rpm)")
    plant = plant if plant is not None else plant_for(system, tr.method)
    flags = Flags.of_model(tr.model)
    x0, converged = static_equilibrium(plant, flags, rpm)
    window = ut.steady_revolutions * 60.0 / rpm
    t_end = ut.duration_s if ut.duration_s is not None else settle_time(plant, rpm) + 2 * window
    sp = Speed.rpm(rpm)
    res = _run(plant, x0, t_end, sp, tr.model, tr, dt=ut.time_step_s)
    nodes = [b.node for b in system.config.bearings]
    clr = min_clearance(system)
    summ = unbalance_metrics(res, nodes, rpm, ut.steady_revolutions, clr, plant)
    summ["static_equilibrium_converged"] = converged
    summ["static_loads_N"] = [list(s.force_N) for s in system.config.static_loads]
    lin = None
    if tr.compare_linear and tr.model != "linear":
        xl, _ = static_equilibrium(plant, Flags.of_model("linear"), rpm)
        lin = _run(plant, xl, t_end, sp, "linear", tr, dt=ut.time_step_s)
        summ["linear"] = unbalance_metrics(lin, nodes, rpm, ut.steady_revolutions, clr, plant)
    return TransientStudy(res, summ, lin)


def run_up(system, plant: TransientPlant | None = None):
    """Speed ramp of ``transient.run_up`` and its waterfall (FFT spectra against speed)."""
    tr = _settings(system)
    ru = tr.run_up
    if ru is None:
        raise ValueError("transient.run_up is not configured")
    plant = plant if plant is not None else plant_for(system, tr.method)
    flags = Flags.of_model(tr.model)
    x0, _ = static_equilibrium(plant, flags, ru.start_rpm)
    sp = Speed.ramp(ru.start_rpm, ru.end_rpm, ru.duration_s)
    res = _run(plant, x0, ru.duration_s, sp, tr.model, tr)
    node = ru.node or (system.config.unbalances[0].node if system.config.unbalances else 1)
    wf = waterfall(res.time_s, res.node(node)[0], res.speed_rad_s, ru.n_spectra)
    return res, wf, node
