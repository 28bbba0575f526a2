"""Independent beam references for the tests (no ambopt code).

Timoshenko beam, harmonic motion, state s = [v, ψ, M, Q] along x:
    v' = ψ + Q/(κGA),  ψ' = M/(EI),  M' = −Q − ρIω²ψ,  Q' = −ρAω² v
(M = EIψ', Q = κGA(v' − ψ); equations ρA v̈ = Q', ρI ψ̈ = M' + Q).  The exact
transfer matrix over the length is expm(A L); natural frequencies are the roots of
the 2×2 boundary determinant, found by bracketing and Brent's method.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm
from scipy.optimize import brentq


def _A(w, E, G, kappa, rho, A, I, shear=True, rotary=True):
    c = 1.0 / (kappa * G * A) if shear else 0.0
    rI = rho * I if rotary else 0.0
    return np.array(
        [
            [0.0, 1.0, 0.0, c],
            [0.0, 0.0, 1.0 / (E * I), 0.0],
            [0.0, -rI * w**2, 0.0, -1.0],
            [-rho * A * w**2, 0.0, 0.0, 0.0],
        ]
    )


# (columns of s0 that are free, rows of s(L) that must vanish)
_BC = {
    "free-free": ([0, 1], [2, 3]),  # M = Q = 0 at both ends
    "pinned-pinned": ([1, 3], [0, 2]),  # v = M = 0 at both ends
    "clamped-free": ([2, 3], [2, 3]),  # v = ψ = 0 at 0, M = Q = 0 at L
}


def timoshenko_frequencies(n, L, E, G, kappa, rho, D, bc="free-free", shear=True, rotary=True):
    """First ``n`` bending natural frequencies (rad/s) of a uniform solid circular beam."""
    A = np.pi * D**2 / 4
    I = np.pi * D**4 / 64
    cols, rows = _BC[bc]

    def det(w):
        T = expm(_A(w, E, G, kappa, rho, A, I, shear, rotary) * L)
        sub = T[np.ix_(rows, cols)]
        d = np.linalg.det(sub)
        return d / (1.0 + np.abs(T).max() ** 2)

    # Euler–Bernoulli estimate of the spacing for the scan
    w1 = (np.pi / L) ** 2 * np.sqrt(E * I / (rho * A))
    grid = np.linspace(1e-3 * w1, (n + 2) ** 2 * 1.2 * w1, 3000 * (n + 2))
    vals = np.array([det(w) for w in grid])
    roots = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if fa == 0 or fa * fb < 0:
            roots.append(brentq(det, a, b, xtol=1e-13 * b, rtol=1e-14))
            if len(roots) == n:
                break
    return np.array(roots)


def pinned_pinned_closed_form(n, L, E, G, kappa, rho, D):
    """Simply supported Timoshenko beam: lower root of the 2×2 dispersion relation, rad/s."""
    A = np.pi * D**2 / 4
    I = np.pi * D**4 / 64
    out = []
    for k in range(1, n + 1):
        q = k * np.pi / L
        # (κGA q² − ρAω²)(EI q² + κGA − ρIω²) − (κGA q)² = 0, quadratic in x = ω²
        kGA = kappa * G * A
        a = rho * A * rho * I
        b = -(rho * A * (E * I * q**2 + kGA) + rho * I * kGA * q**2)
        c = kGA * q**2 * (E * I * q**2 + kGA) - (kGA * q) ** 2
        x = (-b - np.sqrt(b * b - 4 * a * c)) / (2 * a)
        out.append(np.sqrt(x))
    return np.array(out)


def euler_bernoulli_free_free(n, L, E, rho, D):
    """Free-free Euler–Bernoulli bending frequencies (rad/s): cos βL cosh βL = 1."""
    A = np.pi * D**2 / 4
    I = np.pi * D**4 / 64
    f = lambda b: np.cos(b) * np.cosh(b) - 1.0  # noqa: E731
    roots = [brentq(f, (k + 0.5) * np.pi - 0.3, (k + 0.5) * np.pi + 0.3) for k in range(1, n + 1)]
    return np.array([(b / L) ** 2 * np.sqrt(E * I / (rho * A)) for b in roots])
