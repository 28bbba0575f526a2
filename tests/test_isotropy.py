"""The isotropic loop's eigenvalues from the half-order complex problem
(``analysis.isotropy``) against LAPACK's real eigenproblem of the whole loop."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.optimize import linear_sum_assignment

import ambopt
from ambopt.analysis.isotropy import isotropic_eigenvalues, plane_pairs
from ambopt.analysis.reduction import FullModel, _operating, full_loop
from ambopt.threads import one_blas_thread

EPS = np.finfo(float).eps


def _loop(name):
    system = ambopt.build_system(ambopt.load_config(ambopt.example_path(name)))
    cl = full_loop(system)
    return system, cl, cl.A(_operating(system))


@pytest.mark.parametrize("name", ["homb_opt_base", "hemb_opt_base", "homb_rotor",
                                  "heavy_rotor_hemb"])  # fmt: skip
def test_isotropic_eigenvalues_equal_the_real_problem_within_its_conditioning(name):
    """Every eigenvalue of the complex problem is matched one to one with one of the real
    problem's.  Both are backward stable, so each differs from the exact eigenvalue by at
    most about κ ε ‖A‖ (κ its condition number from the left and right eigenvectors of
    the balanced A); the pairs agree to 100 κ ε ‖A‖ (measured at most 17).  Clusters of
    nearly equal real eigenvalues, κ up to 3e6, make the relative differences up to 3e-8
    on these loops; eigenvalues with κ < 100 agree to 7e-13.  The largest real part, the
    stability verdict, agrees to 1e-9 of the largest |λ|."""
    system, cl, A = _loop(name)
    with one_blas_thread():
        lam = isotropic_eigenvalues(A, plane_pairs(cl))
        assert lam is not None  # these loops are isotropic: the fast path is taken
        assert lam.size == A.shape[0]
        Ab = sla.matrix_balance(A, permute=False)[0]
        ref, VL, VR = sla.eig(Ab, left=True, right=True)
    kappa = 1.0 / np.abs(np.sum(VL.conj() * VR, axis=0))
    d = np.abs(lam[:, None] - ref[None, :])
    rows, cols = linear_sum_assignment(d / np.maximum(np.abs(ref), 1.0)[None, :])
    bound = 100 * kappa[cols] * EPS * np.linalg.norm(Ab, 2)
    assert np.all(d[rows, cols] <= bound)
    scale = np.abs(ref).max()
    assert abs(lam.real.max() - ref.real.max()) <= 1e-9 * scale
    # the conjugate set: the forward and backward whirls of each mode
    np.testing.assert_allclose(np.sort_complex(lam), np.sort_complex(lam.conj()), rtol=0,
                               atol=1e-9 * scale)  # fmt: skip
    assert FullModel.of(system).eigenvalues.size == A.shape[0]


def test_a_loop_that_is_not_isotropic_takes_the_real_problem():
    """One plane's entry changed by 1e-9 of itself breaks the commutation with the quarter
    turn beyond its 1e-12 check: None, the caller solves the real problem.  A flexible
    support has no pairing at all."""
    _, cl, A = _loop("homb_opt_base")
    pairs = plane_pairs(cl)
    _, b = pairs
    B = A.copy()
    i, j = b[0], b[cl.n_dof // 2]  # a z-plane displacement row, a z-plane column
    B[i, j] = B[i, j] * (1 + 1e-9) if B[i, j] else 1e-9 * np.abs(B[i]).max()
    assert isotropic_eigenvalues(A, pairs) is not None
    assert isotropic_eigenvalues(B, pairs) is None
    _, cl_s, _ = _loop("flexible_support")
    assert plane_pairs(cl_s) is None


def test_commutes_against_the_dense_product():
    """`commutes` on a sparse matrix against S X − X S formed densely, for the quarter
    turn and a reflection: a matrix made symmetric commutes, one entry moved by 1e-9 of
    the matrix's scale does not (the check's 1e-12 is far below that, far above round-off)."""
    import scipy.sparse as sp

    from ambopt.analysis.isotropy import commutes, mirror, quarter_turn, turn_pairs

    rng = np.random.default_rng(3)
    n = 36
    a, b = turn_pairs(np.arange(n))
    for S in (quarter_turn(n, a, b), mirror(n, np.array([2, 4, 8, 10]))):
        P = np.zeros((n, n))
        P[S.perm, np.arange(n)] = S.sign  # S as a matrix: S e_i = sign_i e_perm(i)
        X = sp.random(n, n, density=0.2, random_state=rng).toarray()
        X = X + P @ X @ P.T + P @ P @ X @ P.T @ P.T + P.T @ X @ P  # averaged over the group
        assert np.abs(P @ X - X @ P).max() < 1e-12 * np.abs(X).max()
        assert commutes(sp.csr_matrix(X), S) and commutes(X, S)
        Y = X.copy()
        # axial DOF 0 against z DOF 2: S maps that entry onto another (J) or flips it (R)
        Y[0, 2] += 1e-9 * np.abs(X).max()
        assert np.abs(P @ Y - Y @ P).max() > 0
        assert not commutes(sp.csr_matrix(Y), S)


@pytest.mark.parametrize(("elements", "rpm"), [(6, 0.0), (6, 4000.0), (24, 4000.0)])
def test_isotropic_rotor_modes_from_the_half_size_problem(elements, rpm):
    """The lateral modes of the Friswell rotor (isotropic bearings) from the complex
    problem of half the order, against LAPACK's real problem of the same matrices:
    matched one to one, the eigenvalues agree to 1e-10 of |λ| (both backward stable on
    well-separated or exactly double roots; measured 7e-13 at 6 elements, 6e-11 at 24),
    and each vector solves (K + λD + λ²M) q = 0 with a residual at most 10× LAPACK's
    largest.  With one bearing stiffer in z the rotor is not isotropic: None."""
    from ambopt.analysis import modal as Mo
    from test_gyroscopic import friswell_refined

    s = ambopt.build_system(friswell_refined(elements))
    D = s.C + rpm * np.pi / 30 * s.G
    lat = Mo._dof_groups(s.n_dof, (s.M, D, s.K))[0]
    sub = [X.toarray()[np.ix_(lat, lat)] for X in (s.M, D, s.K)]
    g = Mo._velocity_scale(s.M, s.K)
    with one_blas_thread():
        ref, vref = Mo._dense_eig(*sub, g)
        lam, vec = Mo._isotropic_eig(Mo._standard_form(*sub, g), lat)
    assert lam.size == ref.size == 2 * lat.size
    d = np.abs(lam[:, None] - ref[None, :])
    rows, cols = linear_sum_assignment(d / np.maximum(np.abs(ref), 1.0)[None, :])
    assert np.all(d[rows, cols] <= 1e-10 * np.abs(ref[cols]))
    M, Dm, K = sub

    def residual(x, q):
        r = np.linalg.norm((K + x * Dm + x * x * M) @ q)
        return r / (np.linalg.norm(K @ q) + abs(x) ** 2 * np.linalg.norm(M @ q))

    worst = max(residual(x, q) for x, q in zip(ref, vref.T, strict=True))
    assert max(residual(x, q) for x, q in zip(lam, vec.T, strict=True)) <= 10 * worst
    K2 = K.copy()
    K2[1, 1] *= 1.5  # the first node's z stiffness
    assert Mo._isotropic_eig(Mo._standard_form(M, Dm, K2, g), lat) is None
