"""Shaft FE frequencies against analytic beam and bar theory; mesh convergence order.

References (tests/beam_reference.py, no ambopt code): exact Timoshenko transfer
matrix for free-free and pinned-pinned beams, the pinned-pinned closed form,
cos βL cosh βL = 1 for Euler–Bernoulli, and the bar formulas for axial and torsion.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

from ambopt.analysis.modal import classify_kind
from ambopt.rotor import build_rotor

from beam_reference import (
    euler_bernoulli_free_free,
    pinned_pinned_closed_form,
    timoshenko_frequencies,
)
from conftest import uniform_shaft

E, NU, RHO = 2.1e11, 0.3, 7850.0
G = E / (2 * (1 + NU))
KAPPA = 6 * (1 + NU) / (7 + 6 * NU)  # Cowper, solid circle


def _modes(rotor, constrained=()):
    keep = np.setdiff1d(np.arange(rotor.n_dof), constrained)
    K = rotor.K.toarray()[np.ix_(keep, keep)]
    M = rotor.M.toarray()[np.ix_(keep, keep)]
    w2, vec = sla.eigh(K, M)
    full = np.zeros((rotor.n_dof, vec.shape[1]))
    full[keep] = vec
    kinds, _ = classify_kind(full, rotor.M.diagonal())
    w = np.sqrt(np.clip(w2, 0, None))
    return w, np.array(kinds)


def fe_bending(n_el, L, D, bc, n=4, **opts):
    rotor = build_rotor(uniform_shaft(n_el, length=L, diameter=D, **opts))
    last = rotor.n_nodes - 1
    if bc == "free-free":
        cons = []
    else:  # pinned: y, z at both ends; axial and torsion fixed at node 0
        cons = [1, 2, 6 * last + 1, 6 * last + 2, 0, 3]
    w, kinds = _modes(rotor, cons)
    lat = w[(kinds == "lateral") & (w > 1e-3 * w.max() ** 0.5)]
    lat = lat[lat > 1.0]
    pairs = lat[0::2][:n]
    assert np.allclose(lat[1::2][:n], pairs, rtol=1e-8)  # y and z planes degenerate
    return pairs


@pytest.mark.parametrize("bc", ["free-free", "pinned-pinned"])
@pytest.mark.parametrize("L,D,n_el", [(1.0, 0.1, 20), (2.0, 0.1, 20), (0.5, 0.1, 40)])
def test_first_four_bending_within_half_percent(bc, L, D, n_el):
    """L/D = 10 and 20 with 20 elements; the stubby L/D = 5 shaft needs 40."""
    ref = timoshenko_frequencies(4, L, E, G, KAPPA, RHO, D, bc)
    fe = fe_bending(n_el, L, D, bc)
    err = fe / ref - 1
    assert np.all(err > 0)  # consistent mass: upper bounds
    assert err.max() < 5e-3, err


def test_transfer_matrix_reference_against_closed_form():
    a = timoshenko_frequencies(4, 1.0, E, G, KAPPA, RHO, 0.1, "pinned-pinned")
    b = pinned_pinned_closed_form(4, 1.0, E, G, KAPPA, RHO, 0.1)
    np.testing.assert_allclose(a, b, rtol=1e-10)


def _order(L, D, bc, ns, mode=3, **opts):
    shear = opts.get("shear_deformation", True)
    rot = opts.get("rotary_inertia", True)
    ref = timoshenko_frequencies(4, L, E, G, KAPPA, RHO, D, bc, shear=shear, rotary=rot)[mode]
    err = np.array([abs(fe_bending(n, L, D, bc, **opts)[mode] / ref - 1) for n in ns])
    return -np.polyfit(np.log(ns), np.log(err), 1)[0], err


@pytest.mark.parametrize("bc", ["free-free", "pinned-pinned"])
def test_convergence_order_euler_bernoulli_and_rayleigh(bc):
    """Without shear deformation the cubic Hermite element converges as h⁴."""
    for rot in (False, True):
        p, err = _order(
            1.0, 0.1, bc, np.array([8, 12, 16, 24]), shear_deformation=False, rotary_inertia=rot
        )
        assert 3.8 < p < 4.2, (rot, p, err)


def test_convergence_order_timoshenko():
    """With shear the order is 4 while elements are slender (Φ = 12EI/(κGAL²) ≪ 1) and
    falls to 2 once Φ ≫ 1: the interdependent shape functions then tend to linear ones
    and the shear strain is constant per element."""
    p_slender, err = _order(2.0, 0.02, "pinned-pinned", np.array([5, 7, 10]))
    assert p_slender > 3.4, (p_slender, err)
    p_thick, err = _order(1.0, 0.1, "pinned-pinned", np.array([20, 40, 80]))
    assert 1.9 < p_thick < 2.1, (p_thick, err)


def test_lumped_mass_converges_second_order():
    L, D = 1.0, 0.1
    ref = timoshenko_frequencies(2, L, E, G, KAPPA, RHO, D, "pinned-pinned")[1]
    ns = np.array([10, 20, 40])
    err = [abs(fe_bending(n, L, D, "pinned-pinned", mass_matrix="lumped")[1] / ref - 1) for n in ns]
    p = -np.polyfit(np.log(ns), np.log(err), 1)[0]
    assert 1.8 < p < 2.2, (p, err)
    assert err[-1] < 5e-3


def test_slender_shaft_approaches_euler_bernoulli():
    L, D = 2.0, 0.02  # L/D = 100
    eb = euler_bernoulli_free_free(4, L, E, RHO, D)
    timo = fe_bending(20, L, D, "free-free")
    gap = timo / eb - 1
    assert np.all(gap < 0) and np.abs(gap).max() < 3e-3  # shear and rotary inertia lower f
    assert np.all(np.diff(np.abs(gap)) > 0)  # more so for shorter wavelengths
    stubby = fe_bending(20, 0.5, 0.1, "free-free") / euler_bernoulli_free_free(4, 0.5, E, RHO, 0.1)
    assert stubby[3] < 0.8  # ... and matter for a thick shaft
    eb_fe = fe_bending(20, L, D, "free-free", shear_deformation=False, rotary_inertia=False)
    np.testing.assert_allclose(eb_fe, eb, rtol=3e-4)  # 20 cubic elements: 1.7e-4 on mode 4


def _bar_frequencies(kind, n_el, L=1.0, D=0.1):
    rotor = build_rotor(uniform_shaft(n_el, length=L, diameter=D))
    w, kinds = _modes(rotor)
    sel = w[(kinds == kind)]
    return sel[sel > 1.0]


@pytest.mark.parametrize("kind,modulus", [("axial", E), ("torsional", G)])
def test_axial_and_torsional_bar(kind, modulus):
    """Free-free bar: the discrete model equals the exact dispersion relation of linear
    elements with consistent mass, ω² = (6c²/h²)(1 − cos kh)/(2 + cos kh), and tends to
    the continuum ω = nπc/L with second-order error."""
    L, n_el = 1.0, 20
    c = np.sqrt(modulus / RHO)
    h = L / n_el
    fe = _bar_frequencies(kind, n_el, L)[:4]
    k = np.arange(1, 5) * np.pi / L
    discrete = np.sqrt(6 * c**2 / h**2 * (1 - np.cos(k * h)) / (2 + np.cos(k * h)))
    np.testing.assert_allclose(fe, discrete, rtol=1e-11)
    continuum = k * c
    err = fe / continuum - 1
    np.testing.assert_allclose(err, (k * h) ** 2 / 24, rtol=0.05)  # leading error term
    fine = _bar_frequencies(kind, 200, L)[:4]
    np.testing.assert_allclose(fine, continuum, rtol=5e-4)
