"""Compiled kernels of the fast transient path (numba ``njit``).

Two pieces, both written in the subset of Python that numba compiles:

* a magnetic-circuit solver over a flat table of branches (``CircuitTable`` in
  ``transient.plant``): per branch a linear reluctance that varies linearly with the
  rotor displacement, an MMF that varies linearly with the two control currents, and
  iron segments in series with a B–H curve (linear, eq. 16 piecewise, Froehlich).
  Node potentials by a damped Newton iteration warm-started from the previous time
  step; branch fluxes by a safeguarded scalar Newton.  The force on the rotor follows
  from virtual work at constant flux: F = −½ d_B² Σ_b φ_b² ∇_u R_b.
* the fixed-step exponential integrator (ETD2, Cox & Matthews 2002) of
  Ẋ = A X + B u(X, t): X_{n+1} = e^{hA} X_n + h φ₁(hA) B u_n + h φ₂(hA) B (u_n − u_{n−1}).
  The stiff linear closed loop is integrated exactly; the nonlinear corrections u
  (actuator force minus its linearization, voltage clipping, catcher contact, unbalance,
  runout, gyroscopic change of a speed ramp) are treated as second-order extrapolated
  inputs.

The plain-NumPy twin is the same source run by the interpreter: with the environment
variable ``NUMBA_DISABLE_JIT=1`` numba leaves every function uncompiled; the tests run
a transient both ways and compare.  The module has no I/O.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numpy as np

from ...actuators.bh import MU0
from ...actuators.circuit import GAP_CLOSED_FRACTION
from ...catcher import contact_law
from ...jit import jit as _jit
from ...jit import jit_reassoc as _jit_reassoc
from ...unbalance import unbalance_force

# status codes of the integrator
OK, NONFINITE, GAP_CLOSED, CIRCUIT_FAILED = 0, 1, 2, 3
NOT_LINEAR = -1  # `_solve_linear`: the circuit is not a linear network at this point

# The kernels' inputs, as named tuples (numba passes them by field; a field read by name
# cannot drift from its producer as an index into a long positional tuple could).
#: the bearings' circuits (``CircuitTable.kernel_tuple``): per branch its nodes, linear
#: reluctance R0 + gy y + gz z (1/H), MMF m0 + ky i_y + kz i_z clipped below at mmin (A),
#: iron segments seg[k]:seg[k+1] (length m, area m², B-H row of cpar), flux cap fmax (Wb)
#: and the drop htop (A) that reaches it; per bearing the branch range bbr[b]:bbr[b+1],
#: free nodes, flux derate and gap area (m²); per channel k_d (N/m) and K_i (N/A); per
#: branch, packed for `_solve_linear`: lin = [R0, gy, gz, m0, ky, kz, mmin, the iron's
#: reluctance on the linear piece of its curves (1/H; NaN when a segment is curved
#: everywhere), the flux at which that piece ends (Wb)] and lini = [tail, head]
Circuit = namedtuple(
    "Circuit",
    "bbr bnodes tail head R0 gy gz m0 ky kz seg slen sarea cpar fmax htop derate garea kd ki mmin "
    "lin lini",
)
#: scratch of ``solve_bearing`` (``circuit_workspace``)
Workspace = namedtuple("Workspace", "R mmf phi_t dphi_t r rn Ut step bs J As L")
#: per channel: amplifier gain (V/V), current feedback (V/A), coil inductance (H) and
#: voltage limit (V)
Amplifiers = namedtuple("Amplifiers", "gain feedback inductance voltage_limit")
#: per channel: coil-current limit (A), the state index of the coil current and its gain
CurrentLimit = namedtuple("CurrentLimit", "limit index gain")
#: spin speed Ω(t) = omega0 + alpha t up to t_ramp, constant after (rad/s, rad/s², s)
SpeedLaw = namedtuple("SpeedLaw", "omega0 alpha t_ramp")
#: sensor runout terms: channel, harmonic order, amplitude (m), phase (rad)
Runout = namedtuple("Runout", "channel order amplitude phase")
#: which nonlinear elements act
Switches = namedtuple("Switches", "forces amplifier_limits catchers")
#: everything the step's inputs read: output matrices C_Y, D_Y, counts, the circuits, the
#: amplifiers, the catchers (clearance m, stiffness N/m, damping N·s/m, friction -,
#: journal radius m, slip regularization m/s), unbalances (m·e kg·m, phase rad), the
#: speed law, runout, noise samples (step × channel, m), the velocity coordinates the
#: speed ramp's gyroscopic correction reads, the reference speed (rad/s), the switches
#: and the input columns that can be nonzero (``active``: G₁ and G₂ hold only these)
Model = namedtuple(
    "Model",
    "CY DY n_channels n_catchers n_unbalances circuit amplifiers catchers unbalance speed "
    "runout noise gyro_lo gyro_n omega_ref switches active",
)


@_jit
def h_of_b(cpar, s, b):
    """Field H (A/m) and dH/dB of curve row ``s`` at flux density b ≥ 0 (T)."""
    t = int(cpar[s, 0])
    if t == 0:
        mu = cpar[s, 1]
        return b / mu, 1.0 / mu
    if t == 1:
        mu1, mu2, b1, b2, sl = cpar[s, 1], cpar[s, 2], cpar[s, 3], cpar[s, 4], cpar[s, 5]
        if b <= b1:
            return b / mu1, 1.0 / mu1
        h1 = b1 / mu1
        if b <= b2:
            return h1 + (b - b1) / mu2, 1.0 / mu2
        if sl > 0.0:
            return h1 + (b2 - b1) / mu2 + (b - b2) / sl, 1.0 / sl
        return np.inf, np.inf
    js, hk = cpar[s, 1], cpar[s, 2]
    p = MU0 * hk + js - b
    h = (-p + math.sqrt(p * p + 4.0 * MU0 * b * hk)) / (2.0 * MU0)
    return h, 1.0 / (MU0 + js * hk / (hk + h) ** 2)


@_jit
def branch_h(R, s0, s1, slen, sarea, cpar, phi):
    """Branch characteristic h(φ) = Rφ + Σ l_s H_s(φ/A_s) and its slope, φ ≥ 0."""
    h = R * phi
    d = R
    for s in range(s0, s1):
        hh, dd = h_of_b(cpar, s, phi / sarea[s])
        h += slen[s] * hh
        d += slen[s] / sarea[s] * dd
    return h, d


@_jit
def branch_flux(R, s0, s1, slen, sarea, cpar, fmax, htop, u, guess):
    """Flux φ (Wb) and dφ/du (H) of a branch driven by the drop u (A), odd in u."""
    if s1 == s0 and R > 0.0:  # no iron: linear reluctance
        return u / R, 1.0 / R
    a = abs(u)
    sg = 1.0 if u >= 0.0 else -1.0
    if a == 0.0:
        _, d0 = branch_h(R, s0, s1, slen, sarea, cpar, 0.0)
        return 0.0, 1.0 / d0
    if a >= htop:
        return sg * fmax, 0.0
    hi = fmax
    if R > 0.0:
        hi = min(hi, a / R)
    if not math.isfinite(hi):  # no finite bracket: grow one from the warm start
        g = max(abs(guess), a * 1e-6)
        for _ in range(200):
            hg, _ = branch_h(R, s0, s1, slen, sarea, cpar, g)
            if hg >= a:
                break
            g *= 4.0
        hi = g
    lo = 0.0
    phi = abs(guess)
    if not (lo < phi < hi):
        _, d0 = branch_h(R, s0, s1, slen, sarea, cpar, 0.0)
        phi = a / d0 if a / d0 < hi else 0.5 * (lo + hi)
    d = 0.0
    for _ in range(100):
        hv, d = branch_h(R, s0, s1, slen, sarea, cpar, phi)
        f = hv - a
        if abs(f) <= 1e-12 * a:
            break  # d is the slope at the returned φ
        if f > 0.0:
            hi = phi
        else:
            lo = phi
        new = phi - f / d if (math.isfinite(d) and d > 0.0) else -1.0
        if not (lo < new < hi):
            new = 0.5 * (lo + hi)
        if abs(new - phi) <= 1e-15 * new:
            phi = new
            _, d = branch_h(R, s0, s1, slen, sarea, cpar, phi)
            break
        phi = new
    dphi = 1.0 / d if (math.isfinite(d) and d > 0.0) else 0.0
    return sg * phi, dphi


@_jit
def _solve_small(J, r, n, A, b, x):
    """Solve J x = r (n ≤ 4) by Gaussian elimination with partial pivoting; A and b are
    scratch arrays (at least n × n and n), x receives the solution."""
    for i in range(n):
        b[i] = r[i]
        for j in range(n):
            A[i, j] = J[i, j]
    for k in range(n):
        p = k
        for i in range(k + 1, n):
            if abs(A[i, k]) > abs(A[p, k]):
                p = i
        if p != k:
            for j in range(n):
                A[k, j], A[p, j] = A[p, j], A[k, j]
            b[k], b[p] = b[p], b[k]
        piv = A[k, k]
        if piv == 0.0:
            piv = 1e-300
        for i in range(k + 1, n):
            f = A[i, k] / piv
            for j in range(k, n):
                A[i, j] -= f * A[k, j]
            b[i] -= f * b[k]
    for k in range(n - 1, -1, -1):
        acc = b[k]
        for j in range(k + 1, n):
            acc -= A[k, j] * x[j]
        x[k] = acc / (A[k, k] if A[k, k] != 0.0 else 1e-300)


@_jit
def _fluxes(b0, b1, tail, head, R, mmf, U, seg, slen, sarea, cpar, fmax, htop, phi, dphi):
    for k in range(b0, b1):
        du = mmf[k - b0]
        if tail[k] >= 0:
            du += U[tail[k]]
        if head[k] >= 0:
            du -= U[head[k]]
        phi[k], dphi[k] = branch_flux(
            R[k - b0], seg[k], seg[k + 1], slen, sarea, cpar, fmax[k], htop[k], du, phi[k]
        )


@_jit
def circuit_workspace(nbr, nn):
    """Scratch arrays of ``solve_bearing`` for nbr branches and nn nodes at most."""
    m = max(nn, 1)
    nb = max(nbr, 1)
    return Workspace(
        np.zeros(nb),
        np.zeros(nb),
        np.zeros(nb),
        np.zeros(nb),
        np.zeros(m),
        np.zeros(m),
        np.zeros(m),
        np.zeros(m),
        np.zeros(m),
        np.zeros((m, m)),
        np.zeros((m, m)),
        np.zeros((2 * m + 5, max(m, nb))),  # `_solve_linear`'s rows
    )


@_jit
def _solve_linear(b, y, z, iy, iz, bbr, bnodes, lin, lini, U, phi, dphi, L):
    """Bearing b's circuit solved as a linear network, if that is its solution; returns
    OK (solved), GAP_CLOSED, or NOT_LINEAR (nothing written: Newton's iteration must
    solve it).

    While every iron segment stays on the first, linear piece of its B–H curve (a linear
    curve, or eq. 16's below B₁), branch k is a conductance g_k = 1/(R_k + r_k), r_k the
    iron's reluctance on that piece, and the node potentials solve (D G Dᵀ) U = −D G m
    directly.  If every branch's flux then stays below the flux at which its first
    segment leaves that piece, it is the circuit's solution (the solution is unique: the
    co-energy is strictly convex) and U, phi and dphi are written.  A branch with a
    Froehlich segment (curved everywhere, r_k NaN) is never linear.

    The branch data come packed (``Circuit.lin``: per branch R0, gy, gz, m0, ky, kz,
    mmin, r_k, the flux limit; ``Circuit.lini``: tail, head) and the scratch is one array
    ``L`` (``Workspace.L``): the call passes a dozen arguments, not the forty arrays of
    the full tables, which made this solve three times slower in a ch. 8 transient step
    (1.8 against 0.6 µs for two bearings).
    """
    b0, b1 = bbr[b], bbr[b + 1]
    nn = bnodes[b]
    J, rhs, x = L[0:nn, 0:nn], L[nn], L[nn + 1]
    As, bs, g, f = L[nn + 2 : 2 * nn + 2, 0:nn], L[2 * nn + 2], L[2 * nn + 3], L[2 * nn + 4]
    linear = True
    for k in range(b0, b1):
        gyk, gzk = lin[k, 1], lin[k, 2]
        R = lin[k, 0] + gyk * y + gzk * z
        if (gyk != 0.0 or gzk != 0.0) and R <= GAP_CLOSED_FRACTION * lin[k, 0]:
            return GAP_CLOSED
        rt = R + lin[k, 7]
        if not rt > 0.0:  # NaN (a curved segment) included
            linear = False
        else:
            g[k - b0] = 1.0 / rt
    if not linear:
        return NOT_LINEAR
    for i in range(nn):
        rhs[i] = 0.0
        x[i] = 0.0
        for j in range(nn):
            J[i, j] = 0.0
    for k in range(b0, b1):
        m = max(lin[k, 3] + lin[k, 4] * iy + lin[k, 5] * iz, lin[k, 6])
        f[k - b0] = m
        t, h, gk = lini[k, 0], lini[k, 1], g[k - b0]
        if t >= 0:
            J[t, t] += gk
            rhs[t] -= gk * m
        if h >= 0:
            J[h, h] += gk
            rhs[h] += gk * m
        if t >= 0 and h >= 0:
            J[t, h] -= gk
            J[h, t] -= gk
    if nn > 0:
        dmax = 1e-300
        for i in range(nn):
            dmax = max(dmax, abs(J[i, i]))
        for i in range(nn):
            J[i, i] += 1e-12 * dmax
        _solve_small(J, rhs, nn, As, bs, x)
    for k in range(b0, b1):
        du = f[k - b0]
        if lini[k, 0] >= 0:
            du += x[lini[k, 0]]
        if lini[k, 1] >= 0:
            du -= x[lini[k, 1]]
        f[k - b0] = g[k - b0] * du
        if not abs(f[k - b0]) <= lin[k, 8]:
            return NOT_LINEAR
    for k in range(b0, b1):
        phi[k] = f[k - b0]
        dphi[k] = g[k - b0]
    for i in range(nn):
        U[i] = x[i]
    return OK


@_jit
def solve_bearing(b, y, z, iy, iz, circ, U, phi, dphi, work):
    """Solve bearing b's circuit in place (circ: a ``Circuit``; U: its node potentials,
    warm start; phi, dphi: branch fluxes; work: a ``Workspace`` from
    ``circuit_workspace``).  Returns the status (OK, GAP_CLOSED, CIRCUIT_FAILED).

    The linear network first (`_solve_linear`), Newton's iteration where the iron has
    left its linear piece (`_solve_newton`)."""
    st = _solve_linear(b, y, z, iy, iz, circ.bbr, circ.bnodes, circ.lin, circ.lini, U, phi,
                       dphi, work.L)  # fmt: skip
    if st != NOT_LINEAR:
        return st
    return _solve_newton(b, y, z, iy, iz, circ, U, phi, dphi, work)


@_jit
def _solve_newton(b, y, z, iy, iz, circ, U, phi, dphi, work):
    """`solve_bearing` by the damped Newton iteration on the node potentials, warm-started
    from U and phi."""
    bbr, bnodes, tail, head = circ.bbr, circ.bnodes, circ.tail, circ.head
    R0, gy, gz, m0, ky, kz = circ.R0, circ.gy, circ.gz, circ.m0, circ.ky, circ.kz
    seg, slen, sarea, cpar = circ.seg, circ.slen, circ.sarea, circ.cpar
    fmax, htop, mmin = circ.fmax, circ.htop, circ.mmin
    b0, b1 = bbr[b], bbr[b + 1]
    R, mmf, phi_t, dphi_t, r, rn = work.R, work.mmf, work.phi_t, work.dphi_t, work.r, work.rn
    Ut, step, bs, J, As = work.Ut, work.step, work.bs, work.J, work.As
    for k in range(b0, b1):
        R[k - b0] = R0[k] + gy[k] * y + gz[k] * z
        if (gy[k] != 0.0 or gz[k] != 0.0) and R[k - b0] <= GAP_CLOSED_FRACTION * R0[k]:
            return GAP_CLOSED
        mmf[k - b0] = max(m0[k] + ky[k] * iy + kz[k] * iz, mmin[k])
    nn = bnodes[b]
    _fluxes(b0, b1, tail, head, R, mmf, U, seg, slen, sarea, cpar, fmax, htop, phi, dphi)
    if nn == 0:
        return OK
    for _ in range(100):
        for i in range(nn):
            r[i] = 0.0
            for j in range(nn):
                J[i, j] = 0.0
        scale = 1e-300
        for k in range(b0, b1):
            scale = max(scale, abs(phi[k]))
            t, h = tail[k], head[k]
            if t >= 0:
                r[t] += phi[k]
                J[t, t] += dphi[k]
            if h >= 0:
                r[h] -= phi[k]
                J[h, h] += dphi[k]
            if t >= 0 and h >= 0:
                J[t, h] -= dphi[k]
                J[h, t] -= dphi[k]
        rmax = 0.0
        for i in range(nn):
            rmax = max(rmax, abs(r[i]))
        if rmax <= 1e-10 * scale:
            return OK
        dmax = 1e-300
        for i in range(nn):
            dmax = max(dmax, abs(J[i, i]))
        for i in range(nn):
            J[i, i] += 1e-12 * dmax
        _solve_small(J, r, nn, As, bs, step)
        norm0 = 0.0
        for i in range(nn):
            norm0 += r[i] * r[i]
        tstep = 1.0
        improved = False
        for _ls in range(40):
            for i in range(nn):
                Ut[i] = U[i] - tstep * step[i]
            for k in range(b0, b1):
                phi_t[k] = phi[k]
            _fluxes(
                b0, b1, tail, head, R, mmf, Ut, seg, slen, sarea, cpar, fmax, htop, phi_t, dphi_t
            )
            for i in range(nn):
                rn[i] = 0.0
            for k in range(b0, b1):
                if tail[k] >= 0:
                    rn[tail[k]] += phi_t[k]
                if head[k] >= 0:
                    rn[head[k]] -= phi_t[k]
            norm1 = 0.0
            for i in range(nn):
                norm1 += rn[i] * rn[i]
            if norm1 < norm0:
                improved = True
                break
            tstep *= 0.5
        if not improved:
            return OK if rmax <= 1e-8 * scale else CIRCUIT_FAILED
        for i in range(nn):
            U[i] = Ut[i]
        for k in range(b0, b1):
            phi[k] = phi_t[k]
            dphi[k] = dphi_t[k]
    return CIRCUIT_FAILED


@_jit
def _speed(t, om0, alpha, t_ramp):
    """Spin speed Ω (rad/s), its rate and the rotation angle at time t."""
    if t <= t_ramp:
        return om0 + alpha * t, alpha, om0 * t + 0.5 * alpha * t * t
    om1 = om0 + alpha * t_ramp
    return om1, 0.0, om0 * t_ramp + 0.5 * alpha * t_ramp * t_ramp + om1 * (t - t_ramp)


@_jit_reassoc
def _gemv(A, x, out, accumulate):
    """out (+)= A x for a C-contiguous A (vectorizable reduction)."""
    m, n = A.shape
    for i in range(m):
        acc = 0.0
        for j in range(n):
            acc += A[i, j] * x[j]
        if accumulate:
            out[i] += acc
        else:
            out[i] = acc


@_jit
def n_inputs(model):
    """Length of the input layout: ΔF, ΔV/L (m each), catchers (2 n_c), unbalances
    (2 n_u), runout (m), the gyroscopic correction (n_v, ramps), constant (1)."""
    m = model.n_channels
    return 3 * m + 2 * model.n_catchers + 2 * model.n_unbalances + model.gyro_n + 1


def recording(n_rows: int, n_disp: int, n_channels: int, n_branches: int, n_catchers: int):
    """The recording arrays of `etd2` for ``n_rows`` samples: t (s), displacement rows
    (m), currents (A), voltages (V), forces (N), gap flux densities (T), catcher forces
    (N) and torques (N·m).

    Parameters
    ----------
    n_rows : int
        Samples.
    n_disp : int
        Recorded displacement rows of Y.
    n_channels : int
        Channels.
    n_branches : int
        Circuit branches.
    n_catchers : int
        Catchers.

    Returns
    -------
    tuple of ndarray
        (t, d, i, v, f, b, c), zero-filled.
    """
    return (np.zeros(n_rows), np.zeros((n_rows, n_disp)), np.zeros((n_rows, n_channels)),
            np.zeros((n_rows, n_channels)), np.zeros((n_rows, n_channels)),
            np.zeros((n_rows, n_branches)), np.zeros((n_rows, 3 * n_catchers)))  # fmt: skip


@_jit
def etd2(
    Phi, G1, G2, x0, t0, h, n_steps, stride, model, limit, rec_rows, n_nodes_max, u_start, rec, k0
):
    """Integrate n_steps of ETD2 from x0 at t0; record every ``stride`` steps.

    At each step the correction inputs u_n are evaluated at (t_n, x_n) in the order of
    the input layout (`n_inputs`): the bearings' force corrections (their circuits
    solved when the forces are nonlinear or the step is recorded, for the flux
    densities), the amplifiers' voltage clipping, the catchers, the unbalances, the
    sensor runout and noise, the gyroscopic correction of a speed ramp, the constant.
    The step is written out here rather than in helpers: a named tuple's field read
    inside the loop, or an array passed to an inlined helper, costs an atomic
    reference-count pair at every step (on a 56-state linear plant 0.5 us of 1.2 us per
    step, on a ch. 8 design 15 ms of 92), so every field is read once before the loop.

    ``G1`` and ``G2`` hold the columns ``model.active`` of the input layout only: the
    inputs that can be nonzero in this run (an input the run switches off contributes
    an exact zero, so leaving it out changes nothing but the work).

    ``model``: a ``Model``; ``limit``: the channels' ``CurrentLimit`` (applied after
    each step when the amplifier limits are on); ``rec_rows``: the rows of Y recorded as
    displacements; ``n_nodes_max``: the largest free-node count of a bearing circuit;
    ``u_start``: the inputs of the step before t0, to continue a run (the last element
    returned by a previous call), or an empty array to start with one first-order
    (ETD1) step.

    ``rec``: the recording arrays (t, displacements, currents, voltages, forces, gap flux
    densities, catcher forces/torques; `recording` makes them), written from row ``k0``
    on: a run in windows records into one set of arrays (a window's first sample
    rewrites the last one's end with the same values) instead of concatenating copies.

    Returns (status, the row after the last recorded, t, displacements, currents,
    voltages, forces, gap flux densities, catcher forces/torques, final state, inputs of
    the step before the end).
    """
    n = x0.shape[0]
    nu = n_inputs(model)
    act = model.active
    nch, ncat, nunb = model.n_channels, model.n_catchers, model.n_unbalances
    CY, DY, noise, unb, cats = model.CY, model.DY, model.noise, model.unbalance, model.catchers
    gyro_lo, gyro_n, om_ref = model.gyro_lo, model.gyro_n, model.omega_ref
    circ = model.circuit
    bbr, bnodes, gy, gz, lin, lini = circ.bbr, circ.bnodes, circ.gy, circ.gz, circ.lin, circ.lini
    derate, garea, kd, ki = circ.derate, circ.garea, circ.kd, circ.ki
    amps = model.amplifiers
    kamp, gam, Lc, vsat = amps.gain, amps.feedback, amps.inductance, amps.voltage_limit
    ro = model.runout
    ro_ch, ro_order, ro_amp, ro_phase = ro.channel, ro.order, ro.amplitude, ro.phase
    nl_force, nl_amp, use_cat = model.switches
    om0, alpha, t_ramp = model.speed
    isat, amp_idx, amp_c = limit.limit, limit.index, limit.gain
    nbear = bnodes.shape[0]
    nbr = circ.tail.shape[0]
    t_rec, d_rec, i_rec, v_rec, f_rec, b_rec, c_rec = rec
    k_end = min(k0 + n_steps // stride + 1, t_rec.shape[0])
    u = np.zeros(nu)
    u_prev = np.zeros(nu)
    ua = np.zeros(act.shape[0])  # the active inputs u_n and their change u_n − u_{n−1}
    dua = np.zeros(act.shape[0])
    Y = np.zeros(CY.shape[0])
    r = np.zeros(nch)
    U = np.zeros((max(nbear, 1), max(n_nodes_max, 1)))
    phi = np.zeros(nbr)
    dphi = np.zeros(nbr)
    force = np.zeros(nch)
    volt = np.zeros(nch)
    bgap = np.zeros(nbr)
    fcat = np.zeros(3 * ncat)
    work = circuit_workspace(nbr, n_nodes_max)
    work_L = work.L
    x = x0.copy()
    xn = np.zeros(n)
    k_rec = k0
    status = OK
    for step in range(n_steps + 1):
        # ---- u_n at (t_n, x_n); u_prev holds u_{n−1} (u_0 on the first step: ETD1 start)
        st = OK
        recorded = step % stride == 0
        om, omd, ang = _speed(t0 + step * h, om0, alpha, t_ramp)
        # sensor runout and noise (per channel), the outputs Y = C_Y x + D_Y r
        for a in range(nch):
            r[a] = 0.0
        for j in range(ro_ch.shape[0]):
            r[ro_ch[j]] += ro_amp[j] * math.cos(ro_order[j] * ang + ro_phase[j])
        if noise.shape[0] > 0:
            for a in range(nch):
                r[a] += noise[min(step, noise.shape[0] - 1), a]
        _gemv(CY, x, Y, False)
        _gemv(DY, r, Y, True)
        # bearings: the circuits when nonlinear or recorded (flux densities), else linear
        for b in range(nbear):
            cy, cz = 2 * b, 2 * b + 1
            ry, rz = Y[cy], Y[cz]
            fy_, fz_ = Y[nch + cy], Y[nch + cz]
            if not (nl_force or recorded):
                force[cy] = kd[cy] * ry + ki[cy] * fy_
                force[cz] = kd[cz] * rz + ki[cz] * fz_
                u[cy] = 0.0
                u[cz] = 0.0
                continue
            # `solve_bearing`'s two steps written out: through it (even inlined) the
            # step took 36 ms of a ch. 8 unbalance transient against 28 ms
            sb = _solve_linear(b, ry, rz, fy_, fz_, bbr, bnodes, lin, lini, U[b], phi, dphi,
                               work_L)  # fmt: skip
            if sb == NOT_LINEAR:
                sb = _solve_newton(b, ry, rz, fy_, fz_, circ, U[b], phi, dphi, work)
            if sb != OK:
                st = sb
            Fy = 0.0
            Fz = 0.0
            for k in range(bbr[b], bbr[b + 1]):
                e = derate[b] * phi[k]
                Fy -= 0.5 * e * e * gy[k]
                Fz -= 0.5 * e * e * gz[k]
                bgap[k] = e / garea[b]
            Fly = kd[cy] * ry + ki[cy] * fy_
            Flz = kd[cz] * rz + ki[cz] * fz_
            if nl_force:
                u[cy] = Fy - Fly
                u[cz] = Fz - Flz
                force[cy] = Fy
                force[cz] = Fz
            else:
                u[cy] = 0.0
                u[cz] = 0.0
                force[cy] = Fly
                force[cz] = Flz
        # amplifiers: the voltage clipped at its limit, the correction (clipped − linear)/L
        for a in range(nch):
            vin = Y[3 * nch + a]
            v = kamp[a] * (vin - gam[a] * Y[2 * nch + a])
            if nl_amp:
                vc = min(max(v, -vsat[a]), vsat[a])
                u[nch + a] = (vc - v) / Lc[a]
                volt[a] = vc
            else:
                u[nch + a] = 0.0
                volt[a] = v
        # catchers: contact force and friction torque from the journal's motion
        off = 2 * nch
        yoff = 4 * nch
        for c in range(ncat):
            cy = Y[yoff + 4 * c]
            cz = Y[yoff + 4 * c + 1]
            vy = Y[yoff + 4 * c + 2]
            vz = Y[yoff + 4 * c + 3]
            fyc = 0.0
            fzc = 0.0
            tq = 0.0
            if use_cat:
                clr, kc, cc, mu = cats[c, 0], cats[c, 1], cats[c, 2], cats[c, 3]
                fyc, fzc, tq = contact_law(cy, cz, vy, vz, om, clr, kc, cc, mu, cats[c, 4],
                                           cats[c, 5])  # fmt: skip
            u[off + 2 * c] = fyc
            u[off + 2 * c + 1] = fzc
            fcat[3 * c] = fyc
            fcat[3 * c + 1] = fzc
            fcat[3 * c + 2] = tq
        off += 2 * ncat
        # unbalances, runout, the gyroscopic correction of a speed ramp, the constant
        for k in range(nunb):
            u[off + 2 * k], u[off + 2 * k + 1] = unbalance_force(unb[k, 0], om, omd,
                                                                 ang + unb[k, 1])  # fmt: skip
        off += 2 * nunb
        for a in range(nch):
            u[off + a] = r[a]
        off += nch
        for j in range(gyro_n):
            u[off + j] = (om - om_ref) * x[gyro_lo + j]
        off += gyro_n
        u[off] = 1.0
        # ---- the step
        if step == 0:
            for j in range(nu):
                u_prev[j] = u_start[j] if u_start.shape[0] == nu else u[j]
        if st != OK:
            status = st
        if recorded and k_rec < k_end:
            t_rec[k_rec] = t0 + step * h
            for j in range(rec_rows.shape[0]):
                d_rec[k_rec, j] = Y[rec_rows[j]]
            for a in range(nch):
                i_rec[k_rec, a] = Y[2 * nch + a]
                v_rec[k_rec, a] = volt[a]
                f_rec[k_rec, a] = force[a]
            for k in range(nbr):
                b_rec[k_rec, k] = bgap[k]
            for k in range(3 * ncat):
                c_rec[k_rec, k] = fcat[k]
            k_rec += 1
        if status != OK or step == n_steps:
            break
        for j in range(act.shape[0]):
            ua[j] = u[act[j]]
            dua[j] = ua[j] - u_prev[act[j]]
        _gemv(Phi, x, xn, False)
        _gemv(G1, ua, xn, True)
        _gemv(G2, dua, xn, True)
        if nl_amp:
            for a in range(nch):
                ia = amp_c[a] * xn[amp_idx[a]]
                if ia > isat[a]:
                    xn[amp_idx[a]] = isat[a] / amp_c[a]
                elif ia < -isat[a]:
                    xn[amp_idx[a]] = -isat[a] / amp_c[a]
        finite = True
        for i in range(n):
            x[i] = xn[i]
            if not math.isfinite(xn[i]):
                finite = False
        if not finite:
            status = NONFINITE
            break
        for j in range(nu):
            u_prev[j] = u[j]
    return status, k_rec, t_rec, d_rec, i_rec, v_rec, f_rec, b_rec, c_rec, x, u_prev
