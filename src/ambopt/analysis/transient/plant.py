"""The transient plant: the linear closed loop plus the inputs through which the
nonlinear elements act, in full or reduced coordinates.

Every transient integrates

    Ẋ = (A₀ + Ω_ref A₁) X + B u(X, t)

where A is the linearized closed loop of ``system.closed_loop`` (linear amplifiers,
K_i and k_d forces) and u collects, in this order (the *input layout*):

====================  =====  ==========================================================
ΔF                    m      actuator force minus its linearization, per channel (N)
ΔV/L                  m      (clipped − linear) amplifier voltage over L, per channel (A/s)
catcher               2 n_c  contact force (F_y, F_z) per catcher (N)
unbalance             2 n_u  unbalance force (F_y, F_z) per unbalance (N)
runout                m      sensor runout and noise per channel (m)
gyroscopic            n_v    (Ω(t) − Ω_ref) · velocity coordinates (speed ramps only)
constant              1      gravity and static loads (B column = their state forcing)
====================  =====  ==========================================================

With every correction zero this is exactly the linear model of the closed-loop issue,
so the linear transient, the small-signal limit and the harmonic response share one
matrix.  The measured quantities the elements need are linear outputs
Y = C_Y X + D_Y r (relative actuator displacement, filtered current, coil current,
amplifier input, catcher displacement and velocity, recorded displacements).

Reduction (the fast path): the mechanical DOFs are replaced by a Rayleigh–Ritz basis Ψ
(M-orthonormal): the lateral undamped modes of the rotor with its bearings' position
stiffness up to ``max_mode_frequency_hz``, plus static-correction (attachment) vectors
(K + σM)⁻¹ e_j at every DOF where a force acts (actuators, catchers, unbalances, static
loads), so that the quasi-static response of the truncated modes is kept.  With
T = diag(Ψ, Ψ, I, I) and P = diag(ΨᵀM, ΨᵀM, I, I) (P T = I) the reduced plant is
(P A T, P B, C_Y T).  Axial and torsional DOFs are left out of the basis: no radial
bearing, catcher or unbalance force acts on them.  ``reduction.reduced_plant`` builds the
same plant without the full one: ``build_plant(..., basis=Ψ)`` on the closed loop
assembled in the coordinates η of q = Ψ η (M⁻¹ cancels in P A T).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...actuators.bh import FroehlichBH, LinearBH, PiecewiseLinearBH
from ...actuators.circuit import iron_linear_piece
from ...catcher import CatcherBearing
from ...config.schema import ControlLoop, SupportConfig
from ...config.units import STANDARD_GRAVITY
from ...electronics.blocks import amplifier_loop_gains
from ...system.closed_loop import ClosedLoop, build_closed_loop
from ...system.model import System, build_system
from .kernels import Circuit

__all__ = ["CircuitTable", "TransientPlant", "build_plant", "circuit_table"]


# ----------------------------------------------------------------------------- circuits
@dataclass(frozen=True)
class CircuitTable:
    """Flat arrays of the bearings' magnetic circuits for the compiled kernel.

    Branch k of bearing b (k in ``bbr[b]:bbr[b+1]``): linear reluctance
    R0 + gy·y + gz·z (1/H), MMF max(m0 + ky·i_y + kz·i_z, mmin) (A), iron segments
    ``seg[k]:seg[k+1]`` (length m, area m², curve row of ``cpar``), flux cap and the drop
    that reaches it.  Coefficients are read off the actuator models' own branches.
    """

    bbr: NDArray
    bnodes: NDArray
    tail: NDArray
    head: NDArray
    R0: NDArray
    gy: NDArray
    gz: NDArray
    m0: NDArray
    ky: NDArray
    kz: NDArray
    seg: NDArray
    slen: NDArray
    sarea: NDArray
    cpar: NDArray
    fmax: NDArray
    htop: NDArray
    derate: NDArray
    garea: NDArray
    mmin: NDArray  # lowest MMF of each branch (0 for a unipolar coil, else −inf)
    rlin: NDArray  # the iron's reluctance on its curves' linear piece (1/H; NaN: curved)
    flin: NDArray  # the flux at which that piece ends (Wb)
    gap_branches: tuple[tuple[int, ...], ...]  # per bearing: branch indices with a gap
    names: tuple[tuple[str, ...], ...]

    def kernel_tuple(self, kd: NDArray, ki: NDArray) -> Circuit:
        """The kernels' ``Circuit`` of these bearings.

        Parameters
        ----------
        kd : ndarray
            Each channel's position stiffness k_d as linearized in the plant, N/m.
        ki : ndarray
            Each channel's current stiffness K_i, N/A.

        Returns
        -------
        Circuit
            The named tuple ``kernels.solve_bearing`` and ``kernels.etd2`` read.
        """
        return Circuit(
            bbr=self.bbr, bnodes=self.bnodes, tail=self.tail, head=self.head, R0=self.R0,
            gy=self.gy, gz=self.gz, m0=self.m0, ky=self.ky, kz=self.kz, seg=self.seg,
            slen=self.slen, sarea=self.sarea, cpar=self.cpar, fmax=self.fmax, htop=self.htop,
            derate=self.derate, garea=self.garea, kd=kd, ki=ki, mmin=self.mmin,
            lin=np.column_stack([self.R0, self.gy, self.gz, self.m0, self.ky, self.kz, self.mmin,
                                 self.rlin, self.flin]).reshape(-1, 9),
            lini=np.column_stack([self.tail, self.head]).reshape(-1, 2),
        )  # fmt: skip

    @property
    def n_nodes_max(self) -> int:
        """Largest number of free nodes of a bearing circuit."""
        return int(self.bnodes.max()) if self.bnodes.size else 0


def _curve_row(curve) -> list[float]:
    if isinstance(curve, LinearBH):
        return [0.0, curve.mu, 0.0, 0.0, 0.0, 0.0]
    if isinstance(curve, PiecewiseLinearBH):
        return [1.0, curve.mu1, curve.mu2, curve.b1, curve.b2, curve.saturated_slope]
    if isinstance(curve, FroehlichBH):
        return [2.0, curve.js, curve.hk, 0.0, 0.0, 0.0]
    raise TypeError(f"no compiled form of the B-H curve {type(curve).__name__}")


def circuit_table(actuators: list) -> CircuitTable:
    """Read the circuits of heteropolar/homopolar actuator models into flat arrays.

    The reluctance of every branch is linear in the displacement and the MMF linear in
    the currents, so the coefficients follow exactly from the branches at the centre,
    at a quarter-gap displacement and at unit currents.

    Parameters
    ----------
    actuators : list
        Actuator models (``Actuator`` protocol), one per magnetic bearing, in order.

    Returns
    -------
    CircuitTable
        The flat branch table of all of them.
    """
    bbr, bnodes = [0], []
    cols: dict[str, list] = {
        k: []
        for k in (
            "tail",
            "head",
            "R0",
            "gy",
            "gz",
            "m0",
            "ky",
            "kz",
            "fmax",
            "htop",
            "rlin",
            "flin",
        )
    }
    seg, slen, sarea, cpar = [0], [], [], []
    derate, garea, gaps, names = [], [], [], []
    mmin: list[float] = []
    for act in actuators:
        unipolar = bool(getattr(act, "unipolar", False))
        if unipolar:  # linear coefficients of the unclipped MMF; the clip is mmin
            act = replace(act, unipolar=False)
        d = 0.25 * act.air_gap
        base, nn = act.circuit(0.0, 0.0, 0.0, 0.0)
        py, _ = act.circuit(d, 0.0, 0.0, 0.0)
        pz, _ = act.circuit(0.0, d, 0.0, 0.0)
        cy, _ = act.circuit(0.0, 0.0, 1.0, 0.0)
        cz, _ = act.circuit(0.0, 0.0, 0.0, 1.0)
        bnodes.append(nn)
        g_idx = []
        nm = []
        for j, br in enumerate(base):
            k = len(cols["tail"])
            cols["tail"].append(br.tail)
            cols["head"].append(br.head)
            cols["R0"].append(br.reluctance)
            gy = (py[j].reluctance - br.reluctance) / d
            gz = (pz[j].reluctance - br.reluctance) / d
            cols["gy"].append(gy)
            cols["gz"].append(gz)
            cols["m0"].append(br.mmf)
            cols["ky"].append(cy[j].mmf - br.mmf)
            cols["kz"].append(cz[j].mmf - br.mmf)
            coil = cols["ky"][-1] != 0.0 or cols["kz"][-1] != 0.0
            mmin.append(0.0 if unipolar and coil else -np.inf)
            fmax = br.flux_max
            htop = np.inf
            if np.isfinite(fmax):
                with np.errstate(invalid="ignore"):
                    v = float(br.h(np.array([fmax]))[0])
                htop = v if np.isfinite(v) else np.inf
            cols["fmax"].append(fmax)
            cols["htop"].append(htop)
            r_lin, f_lin = iron_linear_piece(br.iron)
            cols["rlin"].append(r_lin)
            cols["flin"].append(f_lin)
            for s in br.iron:
                slen.append(s.length)
                sarea.append(s.area)
                cpar.append(_curve_row(s.curve))
            seg.append(len(slen))
            if gy != 0.0 or gz != 0.0:
                g_idx.append(k)
            nm.append(br.name or f"loop{j + 1}")
        bbr.append(len(cols["tail"]))
        derate.append(act.flux_derate)
        garea.append(act.gap_area)
        gaps.append(tuple(g_idx))
        names.append(tuple(nm))
    i = np.int64
    return CircuitTable(
        bbr=np.array(bbr, dtype=i),
        bnodes=np.array(bnodes, dtype=i),
        tail=np.array(cols["tail"], dtype=i),
        head=np.array(cols["head"], dtype=i),
        R0=np.array(cols["R0"], dtype=float),
        gy=np.array(cols["gy"], dtype=float),
        gz=np.array(cols["gz"], dtype=float),
        m0=np.array(cols["m0"], dtype=float),
        ky=np.array(cols["ky"], dtype=float),
        kz=np.array(cols["kz"], dtype=float),
        seg=np.array(seg, dtype=i),
        slen=np.array(slen, dtype=float),
        sarea=np.array(sarea, dtype=float),
        cpar=np.array(cpar, dtype=float).reshape(-1, 6),
        fmax=np.array(cols["fmax"], dtype=float),
        htop=np.array(cols["htop"], dtype=float),
        derate=np.array(derate, dtype=float),
        mmin=np.array(mmin, dtype=float),
        rlin=np.array(cols["rlin"], dtype=float),
        flin=np.array(cols["flin"], dtype=float),
        garea=np.array(garea, dtype=float),
        gap_branches=tuple(gaps),
        names=tuple(names),
    )


# ----------------------------------------------------------------------------- the plant
@dataclass(frozen=True)
class TransientPlant:
    """Matrices and element data of one transient model (see the module docstring)."""

    system: System
    A0: NDArray
    A1: NDArray
    B: NDArray  # columns: ΔF, ΔV/L, catcher, unbalance, runout, constant
    Bgyro: NDArray  # columns for the gyroscopic correction of ramps (A₁ on velocities)
    gyro_lo: int  # first velocity coordinate
    CY: NDArray
    DY: NDArray
    n_ch: int
    bearings_on: bool
    actuators: tuple  # per nonlinear bearing (channels 2b, 2b+1)
    bearing_names: tuple[str, ...]
    kd: NDArray
    ki: NDArray
    amp_index: NDArray
    amp_gain: NDArray
    kamp: NDArray
    gamma: NDArray
    inductance: NDArray
    resistance: NDArray
    voltage_limit: NDArray
    current_limit: NDArray
    dc_gain: NDArray
    bandwidth: NDArray
    catchers: tuple[CatcherBearing, ...]
    catcher_nodes: tuple[int, ...]  # 1-based
    unbalance: NDArray  # (n_u, 2): m·e (kg·m), phase (rad)
    runout: tuple[NDArray, NDArray, NDArray, NDArray]  # channel, order, amplitude, phase
    rec_nodes: tuple[int, ...]  # 1-based nodes whose (y, z) are recorded
    rec_rows: NDArray  # rows of Y: y then z of each recorded node
    labels: tuple[str, ...]  # channel labels
    circuit: CircuitTable | None
    # the static loads' share of the constant input B[:, -1]
    static_input: NDArray | None = field(default=None, repr=False)
    basis: NDArray | None = field(default=None, repr=False)  # Ψ (reduced plants)
    mass: NDArray | None = field(default=None, repr=False)  # M (to map initial states)
    # the error-controlled reduction's report (``analysis.reduction.ReductionReport``)
    reduction: Any = field(default=None, repr=False)

    def without_static_loads(self) -> TransientPlant:
        """The same plant with the static loads taken out of the constant input (gravity
        stays): a levitation before the process load comes on (reference § 9.1.1)."""
        if self.static_input is None or not np.any(self.static_input):
            return self
        B = self.B.copy()
        B[:, -1] -= self.static_input
        return replace(self, B=B, static_input=np.zeros_like(self.static_input))

    @property
    def n_states(self) -> int:
        """Number of states."""
        return int(self.A0.shape[0])

    @property
    def n_mech(self) -> int:
        """Mechanical coordinates (DOFs or reduced coordinates)."""
        return int(self.gyro_lo)

    @property
    def n_catchers(self) -> int:
        """Number of catcher bearings."""
        return len(self.catchers)

    @property
    def n_unbalances(self) -> int:
        """Number of unbalances."""
        return int(self.unbalance.shape[0])

    def column(self, name: str) -> slice:
        """Columns of B of one input group."""
        m, c, u = self.n_ch, self.n_catchers, self.n_unbalances
        edges = {"force": (0, m), "voltage": (m, 2 * m), "catcher": (2 * m, 2 * m + 2 * c)}
        o = 2 * m + 2 * c
        edges["unbalance"] = (o, o + 2 * u)
        edges["runout"] = (o + 2 * u, o + 2 * u + m)
        edges["constant"] = (o + 2 * u + m, o + 2 * u + m + 1)
        a, b = edges[name]
        return slice(a, b)

    def state_of_displacement(self, q: NDArray, settle_electronics: bool = False) -> NDArray:
        """State with mechanical displacement q (full DOFs), at rest.

        The electronics are zero, or with ``settle_electronics`` the sensors, controllers
        and filters are in their steady state for q while the amplifier currents are zero
        (the controller runs before the amplifiers are switched on: no derivative kick
        from a sensor signal that jumps at t = 0)."""
        x = np.zeros(self.n_states)
        if self.basis is None:
            x[: self.n_mech] = q
        else:
            x[: self.n_mech] = self.basis.T @ (self.mass @ q)
        if settle_electronics:
            nm = 2 * self.n_mech
            amp = set(int(i) for i in self.amp_index)
            idx = np.array([i for i in range(nm, self.n_states) if i not in amp], dtype=int)
            if idx.size:
                A = self.A0
                rhs = -A[np.ix_(idx, np.arange(nm))] @ x[:nm]
                x[idx] = np.linalg.lstsq(A[np.ix_(idx, idx)], rhs, rcond=None)[0]
        return x


def _mechanical_only(system: System) -> System:
    cfg = system.config.model_copy(
        update={
            "bearings": [],
            "sensors": [],
            "runouts": [],
            "support": SupportConfig(),
            "support_cases": {},
        }
    )
    return build_system(cfg)


def check_coils(channels: Any) -> None:
    """Refuse channels whose coil a transient cannot drive.

    Parameters
    ----------
    channels : sequence of Channel
        The closed loop's channels.

    Raises
    ------
    ValueError
        Naming the bearing, when a coil's inductance or resistance is unknown, or its
        incremental inductance is not positive (the bias flux saturates the iron).
    """
    for c in channels:
        if c.inductance is None or c.resistance is None:
            raise ValueError(
                f"bearings.{c.bearing}: a transient needs the coil's inductance and "
                "resistance (geometry, or coil_inductance_H and coil_resistance_ohm)"
            )
        if not c.inductance > 0:
            raise ValueError(
                f"bearings.{c.bearing}: the coil's incremental inductance is "
                f"{c.inductance:g} H: the bias flux saturates the iron, so the coil current "
                "no longer changes the flux"
            )


def build_plant(
    system: System,
    bearings_on: bool = True,
    closed_loop: ClosedLoop | None = None,
    runout: bool | None = None,
    basis: NDArray | None = None,
) -> TransientPlant:
    """Transient plant of a system, in full or Rayleigh–Ritz coordinates.

    Parameters
    ----------
    system : System
        The system model.
    bearings_on : bool
        False: the AMBs are switched off (no force, no negative stiffness, no
        electronics): the rotor alone with its catchers and loads.
    closed_loop : ClosedLoop or None
        Its closed loop, if already built (None: built here).
    runout : bool or None
        Add the configured sensor runouts (None: ``transient.include_runout``).
    basis : ndarray or None
        Ψ, shape (n_dof, r), M-orthonormal: the plant in the coordinates of q = Ψ η
        (``reduction_basis``), from the closed loop built in them (``build_closed_loop``),
        equal to the projection P A T of the full plant (module docstring) without
        forming it.  None: the full plant.  A reduced ``closed_loop`` brings its own.

    Returns
    -------
    TransientPlant
        A(Ω) = A0 + Ω A1, the input layout B, the outputs C_Y, D_Y, the circuits and the
        element data.
    """
    cfg = system.config
    mech = system if bearings_on else _mechanical_only(system)
    if closed_loop is not None and closed_loop.basis is not None:
        if not bearings_on:
            raise ValueError("build_plant: a reduced closed loop is one with its bearings on")
        if basis is not None and basis is not closed_loop.basis:
            raise ValueError("build_plant: the basis differs from the closed loop's")
        basis = closed_loop.basis
    if closed_loop is not None and bearings_on and closed_loop.basis is basis:
        cl = closed_loop
    else:
        cl = build_closed_loop(mech, basis=basis)
    n = cl.n_dof  # mechanical coordinates: the DOFs, or the reduced ones
    N = cl.n_states
    iv = slice(n, 2 * n)
    # a system DOF's displacement as a row over the coordinates: e_k, or row k of Ψ
    Qd = np.eye(mech.n_dof) if basis is None else np.asarray(basis)
    chans = list(cl.channels)
    m = len(chans)
    # nonlinear bearings: both axes of an AMB with loops, consecutive channels
    acts, bnames = [], []
    for b in range(0, m, 2):
        c0 = chans[b]
        if b + 1 >= m or chans[b + 1].bearing != c0.bearing:
            raise ValueError(f"bearings.{c0.bearing}: a transient needs loop controls on both axes")
        acts.append(mech.bearings[c0.bearing_index].actuator)
        bnames.append(c0.bearing)
    Cg = cl.support_C
    Bg = cl.support_B
    ng = cl.n_support
    ig = slice(N - ng, N)
    # ---- outputs Y
    rows, drows = [], []

    def add(Cr, Dr=None):
        rows.append(Cr)
        drows.append(np.zeros((Cr.shape[0], m)) if Dr is None else Dr)

    Crel = np.zeros((m, N))
    for a, c in enumerate(chans):
        Crel[a, :n] = Qd[c.actuator_dof]
        if ng:
            Crel[a, ig] = -Cg[a]
    add(Crel)
    for name in ("i_f", "i", "v_c"):
        if m:
            C, _, Dr = cl.output(name)
            add(C, Dr)
    cat_cfg = list(cfg.catchers)
    for cb in cat_cfg:
        Cc = np.zeros((4, N))
        base = 6 * (cb.node - 1)
        Cc[0, :n], Cc[1, :n] = Qd[base + 1], Qd[base + 2]
        Cc[2, iv], Cc[3, iv] = Qd[base + 1], Qd[base + 2]
        add(Cc)
    nodes = {b.node for b in cfg.bearings} | {s.node for s in cfg.sensors}
    nodes |= {c.node for c in cat_cfg} | {u.node for u in cfg.unbalances}
    tr = cfg.transient
    if tr is not None and tr.run_up is not None and tr.run_up.node is not None:
        nodes.add(tr.run_up.node)
    rec_nodes = tuple(sorted(nodes)) or (1,)
    Cr = np.zeros((2 * len(rec_nodes), N))
    for j, k in enumerate(rec_nodes):
        Cr[2 * j, :n] = Qd[6 * (k - 1) + 1]
        Cr[2 * j + 1, :n] = Qd[6 * (k - 1) + 2]
    y0 = sum(r.shape[0] for r in rows)
    add(Cr)
    CY = np.vstack(rows)
    DY = np.vstack(drows)
    rec_rows = np.arange(y0, y0 + Cr.shape[0], dtype=np.int64)
    # ---- inputs B
    Bf = cl.Bf
    cols = []
    BF = np.zeros((N, m))
    for a, c in enumerate(chans):
        BF[:, a] = Bf[:, c.actuator_dof]
        if ng:
            BF[ig, a] -= Bg[:, a]
    cols.append(BF)
    BV = np.zeros((N, m))
    for a in range(m):
        BV[cl.amplifier_states[a], a] = 1.0 / cl.amplifier_gains[a]
    cols.append(BV)
    for cb in cat_cfg:
        base = 6 * (cb.node - 1)
        cols.append(Bf[:, [base + 1, base + 2]])
    for u in cfg.unbalances:
        base = 6 * (u.node - 1)
        cols.append(Bf[:, [base + 1, base + 2]])
    cols.append(cl.Br)
    g = tr.gravity_m_per_s2 if tr is not None else STANDARD_GRAVITY
    ez = np.zeros(mech.n_dof)
    ez[2::6] = 1.0
    fs = np.zeros(mech.n_dof)
    for sl in cfg.static_loads:
        base = 6 * (sl.node - 1)
        fs[base + 1] += sl.force_N[0]
        fs[base + 2] += sl.force_N[1]
    static_input = Bf @ fs
    cols.append((Bf @ (fs - g * (mech.M @ ez)))[:, None])
    B = np.hstack(cols)
    # ---- amplifiers
    kamp, gam, L, R, vs, isat, gdc, wbd = ([] for _ in range(8))
    check_coils(chans)
    for c in chans:
        ctl = cfg.bearings[c.bearing_index].axis_control(c.axis)
        assert isinstance(ctl, ControlLoop)
        k_, g_ = amplifier_loop_gains(
            ctl.amplifier_gain_A_per_V, ctl.amplifier_bandwidth_rad_per_s, c.inductance,
            c.resistance,
        )  # fmt: skip
        kamp.append(k_)
        gam.append(g_)
        L.append(c.inductance)
        R.append(c.resistance)
        vs.append(ctl.amplifier_voltage_limit_V or np.inf)
        # the limit is each coil's: a heteropolar coil carries I_b ± i_c
        bias = getattr(cfg.bearings[c.bearing_index], "bias_current_A", 0.0)
        isat.append((ctl.amplifier_current_limit_A or np.inf) - bias)
        gdc.append(ctl.amplifier_gain_A_per_V)
        wbd.append(ctl.amplifier_bandwidth_rad_per_s)
    # ---- catchers, unbalance, runout
    cats = tuple(
        CatcherBearing(
            c.clearance_m, c.stiffness_N_per_m, c.damping_N_s_per_m, c.friction,
            c.journal_radius_m, c.slip_regularization_m_per_s,
        )
        for c in cat_cfg
    )  # fmt: skip
    unb = np.array(
        [[u.amount_kg_m, np.radians(u.phase_deg)] for u in cfg.unbalances], dtype=float
    ).reshape(-1, 2)
    labels = tuple(c.label for c in chans)
    ro: tuple[list, list, list, list] = ([], [], [], [])
    if runout is None:
        runout = tr is not None and tr.include_runout
    for r in cfg.runouts if runout else []:
        if r.channel not in labels or not bearings_on:
            continue
        for order, amp, ph in r.harmonics:
            ro[0].append(labels.index(r.channel))
            ro[1].append(float(order))
            ro[2].append(amp)
            ro[3].append(np.radians(ph))
    ro_arrays = (
        np.array(ro[0], dtype=np.int64),
        np.array(ro[1], dtype=float),
        np.array(ro[2], dtype=float),
        np.array(ro[3], dtype=float),
    )
    A1 = cl.A1
    return TransientPlant(
        system=mech,
        A0=cl.A0,
        A1=A1,
        B=B,
        Bgyro=A1[:, iv].copy(),
        gyro_lo=n,
        CY=CY,
        DY=DY,
        n_ch=m,
        bearings_on=bearings_on,
        actuators=tuple(acts),
        bearing_names=tuple(bnames),
        kd=np.array([c.destabilizing_stiffness for c in chans]),
        ki=np.array([c.current_stiffness for c in chans]),
        amp_index=np.asarray(cl.amplifier_states, dtype=np.int64),
        amp_gain=np.asarray(cl.amplifier_gains, dtype=float),
        kamp=np.array(kamp),
        gamma=np.array(gam),
        inductance=np.array(L),
        resistance=np.array(R),
        voltage_limit=np.array(vs, dtype=float),
        current_limit=np.array(isat, dtype=float),
        dc_gain=np.array(gdc),
        bandwidth=np.array(wbd),
        catchers=cats,
        catcher_nodes=tuple(c.node for c in cat_cfg),
        unbalance=unb,
        runout=ro_arrays,
        rec_nodes=rec_nodes,
        rec_rows=rec_rows,
        labels=labels,
        circuit=circuit_table(acts) if acts else None,
        static_input=static_input,
        basis=basis,
        mass=None if basis is None else mech.M,
    )
