"""Eigenvalues of an isotropic closed loop from a complex matrix of half the size.

An axisymmetric rotor on bearings that are the same in y and z, with the same
electronics in both axes of each bearing, looks the same after a quarter turn of the
frame about the spin axis.  That turn J maps the y plane onto z and z onto −y:

    J e_y = e_z,  J e_z = −e_y,  J e_θy = e_θz,  J e_θz = −e_θy

on the displacements, their rates and each channel's electronics states (y channel onto
z channel).  J² = −I, and isotropy is A J = J A.  The columns u_p = (e_{a_p} − i e_{b_p})/√2
(a_p a y-plane state, b_p its z partner) span J's +i eigenspace, which A maps into
itself, and on it A acts as

    A_c = A[a, a] + i A[b, a]        (n/2 × n/2, complex).

The −i eigenspace is the complex conjugate, so the spectrum of A is
eig(A_c) ∪ conj(eig(A_c)): the forward and backward whirls of each mode, from one
complex eigenproblem of half the order (2.7× faster than the real one at 204 states:
LAPACK's work grows with n³, a complex operation costs four real ones).

The pairing is read off the loop's coordinates and channels, and the commutation is
checked on the matrix itself, each entry to 1e-12 of the scale of its row and column
(round-off in assembling the two planes is 1e-16 of it): a loop that is not
isotropic (a support, unequal axes, a gravity-loaded linearization that differs between
y and z, a basis other than the lateral DOFs) gets None and the real eigenproblem.

The same maps serve the sparse eigen path (`analysis.modal._symmetric_copies`): J, and at
rest the reflection z → −z, as signed permutations of a pencil's states
(`SignedPermutation`, `quarter_turn`, `mirror`, the pairs of `turn_pairs` and
`loop_channels`), kept where `commutes` finds every matrix of the pencil commuting with
them.  The module has no I/O.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from ..rotor.assembly import csr_entries

__all__ = [
    "SignedPermutation",
    "commutes",
    "complex_half",
    "isotropic_eigenvalues",
    "lateral_pairs",
    "loop_channels",
    "mirror",
    "mirror_sets",
    "plane_pairs",
    "quarter_turn",
    "turn_pairs",
]

# y and θ_y of a node (within its 6 DOFs x, y, z, θx, θy, θz), each paired with the next
_Y_LIKE = (1, 4)
_RELATIVE = 1e-12


def plane_pairs(closed_loop: Any) -> tuple[NDArray, NDArray] | None:
    """The (a, b) state pairs of J for a loop on the lateral DOFs, or None.

    Parameters
    ----------
    closed_loop : ClosedLoop
        A loop whose basis selects lateral DOFs (``analysis.reduction.full_loop``).

    Returns
    -------
    tuple of ndarray or None
        State indices a (y plane: y, θ_y, their rates, y-channel electronics) and their
        partners b (z plane), each of length n_states / 2; None when the loop has a
        support, a basis that is not a selection of whole (y, z, θ_y, θ_z) node sets,
        or channels that do not come in (y, z) pairs with equal state counts.
    """
    cl = closed_loop
    Psi = cl.basis
    if Psi is None or cl.n_support:
        return None
    col = np.argmax(np.abs(Psi), axis=0)
    if not (np.all(Psi[col, np.arange(Psi.shape[1])] == 1.0)
            and np.count_nonzero(Psi) == Psi.shape[1]):  # fmt: skip
        return None  # not a selection of DOFs
    q = lateral_pairs(col)
    if q is None:
        return None
    n = cl.n_dof
    aq, bq = q
    ea, eb = _channel_pairs(cl)
    if ea is None:
        return None
    off = 2 * n
    return (np.concatenate([aq, aq + n, off + ea]), np.concatenate([bq, bq + n, off + eb]))


def lateral_pairs(dofs: NDArray) -> tuple[NDArray, NDArray] | None:
    """`turn_pairs` of a list of lateral DOFs only.

    Parameters
    ----------
    dofs : ndarray of int
        0-based system DOFs, each once (as for `turn_pairs`).

    Returns
    -------
    tuple of ndarray or None
        `turn_pairs`' positions; None also when the list holds an axial or torsional DOF.
    """
    kind = np.asarray(dofs, dtype=int) % 6
    if np.any((kind == 0) | (kind == 3)):  # axial or torsional: J leaves it, no ±i pair
        return None
    return turn_pairs(dofs)


def turn_pairs(dofs: NDArray) -> tuple[NDArray, NDArray] | None:
    """J's pairs (a, b) among a list of beam DOFs: the position of each node's y and θ_y
    (a) with that of its z and θ_z (b); axial and torsional DOFs are in neither (J
    leaves them).

    Parameters
    ----------
    dofs : ndarray of int
        0-based system DOFs (6 per node: x, y, z, θx, θy, θz), each once.

    Returns
    -------
    tuple of ndarray or None
        Positions into ``dofs``, of equal length; None when a y-like DOF has no partner
        (or a z-like one none), or the list is empty.
    """
    dofs = np.asarray(dofs, dtype=int)
    pos = np.full(int(dofs.max(initial=-1)) + 2, -1)
    pos[dofs] = np.arange(dofs.size)
    kind = dofs % 6
    y_like = np.isin(kind, _Y_LIKE)
    z_like = np.isin(kind, [k + 1 for k in _Y_LIKE])
    a = np.flatnonzero(y_like)
    b = pos[dofs[a] + 1]
    if dofs.size == 0 or np.any(b < 0) or np.count_nonzero(z_like) != a.size:
        return None
    return a, b


def mirror_sets(dofs: NDArray) -> tuple[NDArray, NDArray]:
    """The two candidate position sets among ``dofs`` that a reflection z → −z flips.

    Each node's z with its θ_y (the tilts as right-handed rotations, a pseudo-vector's
    rule) or with its θ_z (the other sign convention for the tilts); the caller keeps the
    one that commutes with its matrices.

    Parameters
    ----------
    dofs : ndarray of int
        0-based system DOFs (6 per node: x, y, z, θx, θy, θz), each once.

    Returns
    -------
    tuple of ndarray
        Positions into ``dofs``: (z and θ_y, z and θ_z).
    """
    kind = np.asarray(dofs, dtype=int) % 6
    z = kind == 2
    return np.flatnonzero(z | (kind == 4)), np.flatnonzero(z | (kind == 5))


def loop_channels(cl: Any) -> tuple[NDArray, NDArray] | None:
    """Each y channel's electronics states (first array) with its z channel's (second),
    indices into x_e, for a closed loop on all DOFs without a support.

    Parameters
    ----------
    cl : ClosedLoop
        A loop in the system's own DOFs (no reduction basis).

    Returns
    -------
    tuple of ndarray or None
        None for a loop with a basis, a support, or channels that do not come in (y, z)
        pairs of equal state counts.
    """
    if cl.basis is not None or cl.n_support:
        return None
    ea, eb = _channel_pairs(cl)
    return None if ea is None else (ea, eb)


class SignedPermutation(NamedTuple):
    """An orthogonal map S of the states that permutes them and flips signs:
    (S v)[perm[i]] = sign[i] v[i]."""

    perm: NDArray
    sign: NDArray

    def apply(self, V: NDArray) -> NDArray:
        """S V.

        Parameters
        ----------
        V : ndarray, shape (n,) or (n, m)
            A vector or vectors (columns) on the states.

        Returns
        -------
        ndarray
            S V, of V's shape.
        """
        out = np.empty_like(V)
        out[self.perm] = V * (self.sign if V.ndim == 1 else self.sign[:, None])
        return out


def quarter_turn(n: int, a: NDArray, b: NDArray) -> SignedPermutation:
    """J on n states: J e_a = e_b, J e_b = −e_a, every other state left as it is.

    Parameters
    ----------
    n : int
        Number of states.
    a, b : ndarray of int
        J's pairs (`turn_pairs`), of equal length.

    Returns
    -------
    SignedPermutation
        J.
    """
    perm, sign = np.arange(n), np.ones(n)
    perm[a], perm[b], sign[b] = b, a, -1.0
    return SignedPermutation(perm, sign)


def mirror(n: int, flipped: NDArray) -> SignedPermutation:
    """A reflection on n states: the states ``flipped`` change sign.

    Parameters
    ----------
    n : int
        Number of states.
    flipped : ndarray of int
        The states whose sign it changes (`mirror_sets`).

    Returns
    -------
    SignedPermutation
        The reflection.
    """
    sign = np.ones(n)
    sign[flipped] = -1.0
    return SignedPermutation(np.arange(n), sign)


def commutes(X: Any, S: SignedPermutation) -> bool:
    """Whether S X = X S, each entry to 1e-12 of the scale of its row and column (a test
    like `complex_half`'s, on X's own entries, for a dense or a sparse X).

    Parameters
    ----------
    X : ndarray or scipy.sparse matrix, shape (n, n)
        A real square matrix on the states.
    S : SignedPermutation
        The map.

    Returns
    -------
    bool
        True when every entry of X − S X Sᵀ is within 1e-12 of √(row max × column max)
        of |X| at its place.
    """
    C, row = csr_entries(X)  # canonical: each row's columns sorted, no repeats
    n = C.shape[0]
    data = C.data
    col = C.indices.astype(np.int64)
    key = row * n + col  # ascending
    # S X Sᵀ has sign_i sign_j X[i, j] at (perm i, perm j)
    pkey = S.perm[row] * n + S.perm[col]
    pdata = S.sign[row] * S.sign[col] * data
    pos = np.minimum(np.searchsorted(key, pkey), key.size - 1)
    found = key[pos] == pkey
    ab = np.abs(data)
    rmax = np.zeros(n)
    nonempty = np.diff(C.indptr) > 0
    rmax[nonempty] = np.maximum.reduceat(ab, C.indptr[:-1][nonempty])
    cmax = np.zeros(n)
    np.maximum.at(cmax, col, ab)

    def small(v: NDArray, i: NDArray, j: NDArray) -> bool:
        return bool(np.all(np.abs(v) <= _RELATIVE * np.sqrt(rmax[i] * cmax[j])))

    hit = np.zeros(key.size, dtype=bool)
    hit[pos[found]] = True
    return (
        small(data[pos[found]] - pdata[found], row[pos[found]], col[pos[found]])
        and small(pdata[~found], S.perm[row[~found]], S.perm[col[~found]])
        and small(data[~hit], row[~hit], col[~hit])
    )


def _channel_pairs(cl: Any) -> tuple[NDArray | None, NDArray | None]:
    """Electronics states of each bearing's y channel and of its z channel (equal
    counts), from the channels' state ranges in x_e; (None, None) when they do not pair."""
    ranges = cl.channel_states
    if ranges is None or len(ranges) != len(cl.channels):
        return None, None
    by = {}
    for c, rng in zip(cl.channels, ranges, strict=True):
        by.setdefault(c.bearing_index, {})[c.axis] = rng
    ea, eb = [], []
    for axes in by.values():
        if set(axes) != {0, 1}:
            return None, None
        (y0, y1), (z0, z1) = axes[0], axes[1]
        if y1 - y0 != z1 - z0:
            return None, None
        ea.extend(range(y0, y1))
        eb.extend(range(z0, z1))
    if len(ea) + len(eb) != cl.n_electronics:
        return None, None
    return np.array(ea, dtype=int), np.array(eb, dtype=int)


def isotropic_eigenvalues(A: NDArray, pairs: tuple[NDArray, NDArray] | None) -> NDArray | None:
    """Every eigenvalue of A by the half-size complex problem, or None.

    Parameters
    ----------
    A : ndarray
        The loop's state matrix (n × n, real), 1/s.
    pairs : tuple of ndarray or None
        `plane_pairs` of its loop.

    Returns
    -------
    ndarray or None
        eig(A_c) and their conjugates (n values, complex, 1/s), LAPACK on A_c balanced by
        a diagonal similarity; None when ``pairs`` is None or A does not commute with J
        (module docstring; then the real problem must be solved).
    """
    if pairs is None:
        return None
    a, b = pairs
    if 2 * a.size != A.shape[0]:
        return None
    Ac = complex_half(A, a, b)
    if Ac is None:
        return None
    lam = np.linalg.eigvals(sla.matrix_balance(Ac, permute=False)[0])
    return np.concatenate([lam, lam.conj()])


def complex_half(X: NDArray, a: NDArray, b: NDArray) -> NDArray | None:
    """X on J's +i eigenspace, X[a, a] + i X[b, a], if X commutes with J; else None.

    Parameters
    ----------
    X : ndarray
        A real square matrix (n × n) on states where J e_a = e_b, J e_b = −e_a.
    a, b : ndarray of int
        The pairs (n / 2 each; together every state once).

    Returns
    -------
    ndarray or None
        The complex n/2 × n/2 matrix (the two copies averaged); None when an entry of
        X[a, a] − X[b, b] or X[b, a] + X[a, b] exceeds 1e-12 of the scale of its row and
        column (module docstring).
    """
    X = np.asarray(X)
    ab = np.abs(X)
    # each entry against the scale of its row and column (max |X| over them): the size
    # its round-off has, independent of how unevenly the states are scaled
    row, col = ab.max(axis=1), ab.max(axis=0)
    Xaa, Xbb, Xba, Xab = X[np.ix_(a, a)], X[np.ix_(b, b)], X[np.ix_(b, a)], X[np.ix_(a, b)]
    for d, (p1, q1), (p2, q2) in ((Xaa - Xbb, (a, a), (b, b)), (Xba + Xab, (b, a), (a, b))):
        scale = np.maximum(np.outer(row[p1], col[q1]), np.outer(row[p2], col[q2]))
        if np.any(np.abs(d) > _RELATIVE * np.sqrt(scale)):
            return None
    return 0.5 * (Xaa + Xbb) + 0.5j * (Xba - Xab)
