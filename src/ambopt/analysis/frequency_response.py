"""Steady harmonic response of the (closed-loop) system in second-order form.

The first-order closed loop Ẋ = A(Ω) X + B u has 2n + n_w states (n mechanical DOFs,
n_w electronics and support states).  At an excitation frequency ω its harmonic
response X = (iω I − A)⁻¹ B u is found here without that (2n + n_w)-square dense solve:
the electronics and support states obey (iω I − A_ww) w = A_wq q + B_w u, so they drop
out and leave the n × n dynamic stiffness

    Z(ω) = K − ω² M + iω (C + Ω G) − P H(ω),    H(ω) = F_q + F_w (iω I − A_ww)⁻¹ A_wq,

where H(ω) is each channel's force per rotor displacement: the AMB loop as a
frequency-dependent bearing impedance (its rows sit on the actuator DOFs, its columns
on the sensed and actuator DOFs).  Z is banded in node order (beam elements couple
neighbouring nodes; a sensor beside its actuator adds a few diagonals), so it is
factored with LAPACK's banded LU (``zgbsv``) in O(n b²) for a bandwidth b.  A damping
matrix that couples every DOF (modal damping, C = M Φ Δ Φᵀ M) makes Z full; it is then
factored densely, still n × n instead of (2n + n_w) × (2n + n_w), about 10× less work.
The full state X = [q, iω q, w] is returned, so every output map of the closed loop applies to it.
All channels (the columns of the right-hand side) are solved with one factorization.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from scipy.linalg import lu_factor, lu_solve
from scipy.linalg.lapack import zgbsv, zgesv

from ..system.closed_loop import ClosedLoop, LoopCoupling
from ..system.model import System

__all__ = ["HarmonicSolver"]

# Banded LU costs about n (l + u + 1)² against n³/3 for a dense one; past a quarter of
# the matrix the band is mostly zeros and the dense factorization is faster.
_MAX_BAND_FRACTION = 0.25


def _band(A: sp.coo_matrix, lower: int, upper: int, n: int) -> NDArray:
    """LAPACK ``gbsv`` band storage of a square sparse matrix: ab[l + u + i − j, j] = A[i, j],
    with ``lower`` (l) spare rows on top for the LU's fill-in."""
    ab = np.zeros((2 * lower + upper + 1, n), dtype=complex)
    np.add.at(ab, (lower + upper + A.row - A.col, A.col), A.data)
    return ab


class HarmonicSolver:
    """Harmonic responses of a system and its closed loop at any frequency and speed.

    Parameters
    ----------
    system : System
        The system model: sparse M (kg), C (N·s/m), G (kg·m² per rad/s of spin) and
        K (N/m) with the AMBs' open-loop position stiffness in K.
    closed_loop : ClosedLoop, optional
        The system's closed loop (its ``coupling`` is used); None: the mechanical model
        only (no electronics), the state then being [q, q̇].
    method : {"auto", "banded", "dense"}, default "auto"
        Factorization of Z(ω): "auto" takes the banded LU when the band holds at most a
        quarter of the matrix, else the dense one.
    """

    def __init__(
        self, system: System, closed_loop: ClosedLoop | None = None, method: str = "auto"
    ) -> None:
        if method not in ("auto", "banded", "dense"):
            raise ValueError(f"method must be 'auto', 'banded' or 'dense', not {method!r}")
        n = system.n_dof
        cp = closed_loop.coupling if closed_loop is not None else None
        if closed_loop is not None and cp is None:  # pragma: no cover - built by build_closed_loop
            raise ValueError("the closed loop carries no second-order coupling")
        if cp is None:
            z = np.zeros((n, 0))
            cp = LoopCoupling(
                z, z.T, np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)),
                np.zeros((0, n)), np.zeros((0, 0)), np.zeros((0, 0)), np.zeros((0, 0)),
            )  # fmt: skip
        self.n_dof = n
        self.coupling = cp
        self.n_states = 2 * n + cp.n_w
        mats = [sp.coo_matrix(a) for a in (system.K, system.M, system.C, system.G)]
        # the loop block: actuator DOFs (rows of P) by the DOFs the loop reads
        self._rows = np.flatnonzero(np.any(cp.P != 0, axis=1))
        read = np.any(cp.F_q != 0, axis=0) | np.any(cp.A_wq != 0, axis=0)
        self._cols = np.flatnonzero(read)
        # its structural nonzeros: channel forces reach a read DOF directly (F_q) or
        # through the electronics and support states connected to it (the closure of
        # A_ww's pattern), so decentralized loops at two bearings do not widen the band
        # by coupling one bearing's actuator to the other's sensor
        pat_h = cp.F_q[:, self._cols] != 0
        if cp.n_w:
            reach = (cp.A_ww != 0) | np.eye(cp.n_w, dtype=bool)
            while True:
                nxt = (reach.astype(int) @ reach.astype(int)) > 0
                if np.array_equal(nxt, reach):
                    break
                reach = nxt
            via = (cp.F_w != 0).astype(int) @ reach.astype(int) @ (cp.A_wq[:, self._cols] != 0)
            pat_h |= via > 0
        block_pat = ((cp.P[self._rows] != 0).astype(int) @ pat_h.astype(int)) > 0
        bi, bj = np.nonzero(block_pat)
        self._block_at = (bi, bj)
        br, bc = self._rows[bi], self._cols[bj]
        r = np.concatenate([m.row for m in mats] + [br])
        c = np.concatenate([m.col for m in mats] + [bc])
        self.lower = int(max(np.max(r - c, initial=0), 0))
        self.upper = int(max(np.max(c - r, initial=0), 0))
        narrow = (self.lower + self.upper + 1) <= max(_MAX_BAND_FRACTION * n, 12)
        self.banded = method == "banded" or (method == "auto" and narrow)
        if self.banded:
            self._bands = [_band(m, self.lower, self.upper, n) for m in mats]
            self._block_index = (self.lower + self.upper + br - bc, bc)
        else:
            self._mats = [m.toarray() for m in mats]
            self._block_index = (br, bc)
        self._closed_loop = closed_loop
        self._P_rows = cp.P[self._rows]  # (n_rows, m)
        self._Fq_cols = cp.F_q[:, self._cols]
        self._Awq_cols = cp.A_wq[:, self._cols]

    def _state_space(self, w, speed_rad_s, f, e, r, vector) -> NDArray:
        """(iωI − A(Ω)) X = B u on the closed loop's first-order form (the fallback)."""
        cl = self._closed_loop
        rhs = cl.Bf @ f
        if e is not None:
            rhs = rhs + cl.Be @ e
        if r is not None:
            rhs = rhs + cl.Br @ r
        X = np.linalg.solve(1j * w * np.eye(cl.n_states) - cl.A(speed_rad_s), rhs)
        return X[:, 0] if vector else X

    def solve(
        self,
        frequency_rad_s: float,
        speed_rad_s: float,
        force: NDArray | None = None,
        injection: NDArray | None = None,
        runout: NDArray | None = None,
    ) -> NDArray:
        """Harmonic state amplitudes X for inputs u e^{iωt} at a spin speed.

        Parameters
        ----------
        frequency_rad_s : float
            Excitation frequency ω, rad/s.
        speed_rad_s : float
            Spin speed Ω, rad/s (enters through the gyroscopic matrix).
        force : ndarray, shape (n_dof,) or (n_dof, p), optional
            Complex external force amplitudes on the mechanical DOFs, N (N·m on
            rotations).
        injection : ndarray, shape (m,) or (m, p), optional
            Complex injection amplitudes at the controllers' inputs, V.
        runout : ndarray, shape (m,) or (m, p), optional
            Complex sensor-runout amplitudes per channel, m.

        Returns
        -------
        ndarray, shape (n_states,) or (n_states, p), complex
            X = [q, iω q, w]: displacements (m, rad), velocities and the electronics
            and support states, ordered as the closed loop's state; 1-D when every
            input given is 1-D.
        """
        cp, n, w = self.coupling, self.n_dof, frequency_rad_s
        given = [a for a in (force, injection, runout) if a is not None]
        if not given:
            raise ValueError("give at least one of force, injection, runout")
        vector = all(np.ndim(a) == 1 for a in given)
        p = 1 if vector else max(np.shape(a)[1] for a in given if np.ndim(a) == 2)
        m = cp.P.shape[1]

        def cols(a: Any, rows: int) -> NDArray | None:
            if a is None:
                return None
            a = np.asarray(a, dtype=complex)
            return np.broadcast_to(a[:, None] if a.ndim == 1 else a, (rows, p))

        f = np.zeros((n, p), dtype=complex) if force is None else np.array(cols(force, n))
        e, r = cols(injection, m), cols(runout, m)
        b_w = np.zeros((cp.n_w, p), dtype=complex)
        f_ch = np.zeros((m, p), dtype=complex)  # channel forces fed straight through
        if e is not None:
            b_w += cp.B_we @ e
            f_ch += cp.F_e @ e
        if r is not None:
            b_w += cp.B_wr @ r
            f_ch += cp.F_r @ r
        if cp.n_w:
            lu = lu_factor(1j * w * np.eye(cp.n_w) - cp.A_ww, check_finite=False)
            if not np.all(np.isfinite(lu[0])) or np.min(np.abs(np.diag(lu[0]))) == 0.0:
                # iω is a pole of the electronics or support alone (an integrator at
                # ω = 0, an undamped support mode): they cannot be eliminated there,
                # but the whole loop is regular; solve its first-order form instead
                return self._state_space(w, speed_rad_s, f, e, r, vector)
            Sinv_Awq = lu_solve(lu, self._Awq_cols, check_finite=False)
            H = self._Fq_cols + cp.F_w @ Sinv_Awq
            Sinv_bw = lu_solve(lu, b_w, check_finite=False)
            f_ch += cp.F_w @ Sinv_bw
        else:
            H = self._Fq_cols.astype(complex)
        if m:
            f += cp.P @ f_ch
        block = self._P_rows @ H  # loop force on the actuator rows per read DOF
        s2, s1 = -w * w, 1j * w
        vals = block[self._block_at]  # the structural nonzeros of the loop block
        if self.banded:
            bK, bM, bC, bG = self._bands
            ab = bK + s2 * bM + s1 * (bC + speed_rad_s * bG)
            if vals.size:
                np.subtract.at(ab, self._block_index, vals)
            _, _, q, info = zgbsv(self.lower, self.upper, ab, f, overwrite_ab=1, overwrite_b=1)
        else:
            K, M, C, G = self._mats
            Z = K + s2 * M + s1 * (C + speed_rad_s * G)
            np.subtract.at(Z, self._block_index, vals)
            _, _, q, info = zgesv(Z, f, overwrite_a=1, overwrite_b=1)
        if info > 0:
            raise np.linalg.LinAlgError(
                f"the dynamic stiffness is singular at {w:g} rad/s (resonance without damping)"
            )
        X = np.empty((self.n_states, p), dtype=complex)
        X[:n] = q
        X[n : 2 * n] = s1 * q
        if cp.n_w:
            X[2 * n :] = Sinv_Awq @ q[self._cols] + Sinv_bw
        return X[:, 0] if vector else X
