"""Flexible support: the MIMO dynamic compliance of the AMB stators (reference § 5).

Every nonzero entry G_ij(s) of the compliance matrix is realized as its own
cascade; the stacked realization is then reduced to a minimal one by balanced
truncation (square-root method): states with Hankel singular values below
1e-10 of the largest are neither controllable nor observable in any useful sense
and are dropped.  A support is passive and stable, which this requires.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from ..config.schema import SupportConfig
from ..electronics.tf import TransferFunction, realize

__all__ = ["minimal_realization", "support_realization"]


def minimal_realization(
    A: NDArray, B: NDArray, C: NDArray, tol: float = 1e-7
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Balanced truncation of a stable (A, B, C): returns (A, B, C, Hankel singular values).

    Parameters
    ----------
    A : numpy.ndarray
        State matrix, shape ``(n, n)``, 1/s; all its eigenvalues must have a negative
        real part.
    B : numpy.ndarray
        Input matrix, shape ``(n, m)``.
    C : numpy.ndarray
        Output matrix, shape ``(p, n)``.
    tol : float, default 1e-7
        Relative threshold, -: states whose Hankel singular value is at most ``tol``
        times the largest one are dropped.  The singular values come from square roots
        of the Gramians' eigenvalues, which carry errors of eps times their largest, so
        a state that is exactly uncontrollable or unobservable shows one of about
        sqrt(eps) = 1.5e-8 times the largest (2.4e-9 for the eq. 102 support on an AMD
        EPYC, below 1e-10 where the test was first run); 1e-7 sits above that floor, and
        what it drops changes the transfer function by at most 2 Σ σ_dropped (1e-7 of
        the largest per state).

    Returns
    -------
    A : numpy.ndarray
        Balanced, truncated state matrix, shape ``(r, r)``.
    B : numpy.ndarray
        Its input matrix, shape ``(r, m)``.
    C : numpy.ndarray
        Its output matrix, shape ``(p, r)``; C (sI − A)⁻¹ B keeps the units of the input
        system.
    hsv : numpy.ndarray
        All ``n`` Hankel singular values of the input system, descending, in the unit of
        its transfer function (empty for ``n = 0``).

    Raises
    ------
    ValueError
        If A has an eigenvalue with a non-negative real part.
    """
    if A.shape[0] == 0:
        return A, B, C, np.zeros(0)
    if np.max(np.linalg.eigvals(A).real) >= 0:
        raise ValueError("the support compliance must be stable (all poles in the left half plane)")
    P = sla.solve_continuous_lyapunov(A, -B @ B.T)
    Q = sla.solve_continuous_lyapunov(A.T, -C.T @ C)
    P = 0.5 * (P + P.T)
    Q = 0.5 * (Q + Q.T)
    # square-root factors (eigen-decomposition tolerates semi-definite Gramians)
    wp, vp = np.linalg.eigh(P)
    wq, vq = np.linalg.eigh(Q)
    Lp = vp * np.sqrt(np.clip(wp, 0, None))
    Lq = vq * np.sqrt(np.clip(wq, 0, None))
    U, hsv, Vt = np.linalg.svd(Lq.T @ Lp)
    keep = hsv > tol * hsv.max()
    S = np.diag(hsv[keep] ** -0.5)
    T = Lp @ Vt[keep].T @ S  # x = T z
    Ti = S @ U[:, keep].T @ Lq.T
    return Ti @ A @ T, Ti @ B, C @ T, hsv


def support_realization(
    cfg: SupportConfig, labels: list[str]
) -> tuple[NDArray, NDArray, NDArray] | None:
    """(A_g, B_g, C_g) of the support for channels named ``labels`` ('NAME.y', ...);
    None for a rigid support.

    Parameters
    ----------
    cfg : SupportConfig
        The support: ``rigid``, or ``flexible`` with a ``diagonal`` compliance for every
        channel and/or explicit ``entries`` (an entry replaces the diagonal term at its
        place); each a transfer function in m/N, coefficients in descending powers of s
        (s in rad/s).
    labels : list of str
        Channel names in channel order, 'BEARING.y' / 'BEARING.z'; entries refer to them.

    Returns
    -------
    tuple of three numpy.ndarray or None
        Minimal realization (A_g, B_g, C_g), shapes ``(n_g, n_g)``, ``(n_g, m)`` and
        ``(m, n_g)`` for ``m = len(labels)``: input the force on each stator channel (N),
        output its displacement (m).  None for a rigid support.

    Raises
    ------
    ValueError
        If an entry has a feedthrough (is not strictly proper) or the realization is
        unstable.
    """
    if cfg.type == "rigid":
        return None
    m = len(labels)
    entries: list[tuple[int, int, TransferFunction]] = []
    if cfg.diagonal is not None:
        tf = TransferFunction.of(cfg.diagonal.num, cfg.diagonal.den)
        entries += [(k, k, tf) for k in range(m)]
    for e in cfg.entries:
        i, j = labels.index(e.row), labels.index(e.col)
        entries = [x for x in entries if (x[0], x[1]) != (i, j)]
        entries.append((i, j, TransferFunction.of(e.num, e.den)))
    blocks = [(i, j, realize(tf)) for i, j, tf in entries]
    for _, _, ss in blocks:
        if abs(ss.D[0, 0]) > 0:
            raise ValueError("support compliance entries must be strictly proper (no feedthrough)")
    n = sum(ss.n for _, _, ss in blocks)
    A = np.zeros((n, n))
    B = np.zeros((n, m))
    C = np.zeros((m, n))
    off = 0
    for i, j, ss in blocks:
        sl = slice(off, off + ss.n)
        A[sl, sl] = ss.A
        B[sl, j] = ss.B[:, 0]
        C[i, sl] = ss.C[0]
        off += ss.n
    Ar, Br, Cr, _ = minimal_realization(A, B, C)
    return Ar, Br, Cr
