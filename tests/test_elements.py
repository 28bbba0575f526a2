"""Element and assembly invariants; element stiffness against the closed form."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st

import ambopt
from ambopt.rotor import build_rotor
from ambopt.rotor import elements as el

from conftest import uniform_shaft


def _closed_form_plane(EI, L, phi):
    """Planar Timoshenko stiffness (v1, ψ1, v2, ψ2), e.g. Przemieniecki (1968)."""
    c = EI / ((1 + phi) * L**3)
    return c * np.array(
        [
            [12, 6 * L, -12, 6 * L],
            [6 * L, (4 + phi) * L**2, -6 * L, (2 - phi) * L**2],
            [-12, -6 * L, 12, -6 * L],
            [6 * L, (2 - phi) * L**2, -6 * L, (4 + phi) * L**2],
        ]
    )


@pytest.mark.parametrize("shear", [True, False])
def test_stiffness_matches_closed_form(shear):
    rotor = build_rotor(
        uniform_shaft(1, length=0.2, diameter=0.08, inner=0.02, shear_deformation=shear)
    )
    p = rotor.props
    K = el.stiffness(p)[0]
    phi = float(p.phi[0]) if shear else 0.0
    Ky = _closed_form_plane(float(p.E[0] * p.inertia[0]), 0.2, phi)
    y = [1, 5, 7, 11]
    z = [2, 4, 8, 10]
    T = np.diag([1.0, -1.0, 1.0, -1.0])  # (z, θy) = (v, −ψ)
    np.testing.assert_allclose(K[np.ix_(y, y)], Ky, rtol=1e-12, atol=1e-6 * np.abs(Ky).max())
    np.testing.assert_allclose(
        K[np.ix_(z, z)], T @ Ky @ T, rtol=1e-12, atol=1e-6 * np.abs(Ky).max()
    )
    EA_L = p.E[0] * p.area[0] / 0.2
    GJ_L = p.G[0] * p.polar[0] / 0.2
    assert K[0, 0] == pytest.approx(EA_L, rel=1e-12) and K[0, 6] == pytest.approx(-EA_L)
    assert K[3, 3] == pytest.approx(GJ_L, rel=1e-12) and K[3, 9] == pytest.approx(-GJ_L)
    # no coupling between the planes, axial and torsion
    assert np.abs(K[np.ix_(y, z)]).max() < 1e-9 * np.abs(Ky).max()


def test_reference_sign_pattern_eq33():
    """Eq. 33's sign pattern: b1 = +6EI/(Lβz) couples (y, θz), b2 = −6EI/(Lβy) couples (z, θy)."""
    K = el.stiffness(build_rotor(uniform_shaft(1)).props)[0]
    assert K[1, 5] > 0 and K[2, 4] < 0 and K[4, 8] > 0 and K[5, 7] < 0


@pytest.mark.parametrize("mass_matrix", ["consistent", "lumped"])
def test_symmetry_and_skewness(mass_matrix):
    cfg = ambopt.load_config(
        ambopt.example_path("heavy_rotor_hemb"), overrides={"rotor.mass_matrix": mass_matrix}
    )
    r = build_rotor(cfg)
    for A in (r.M, r.K, r.C):
        assert abs(A - A.T).max() <= 1e-12 * abs(A).max()
    assert abs(r.G + r.G.T).max() <= 1e-14 * abs(r.G).max()
    assert abs(r.G).max() > 0
    # M positive definite, K positive semi-definite with six rigid-body modes
    w = sla.eigvalsh(r.M.toarray())
    assert w.min() > 0


def test_total_mass_and_inertias_exact():
    """Mass matrix totals against hand formulas of hollow cylinders plus disks."""
    D, d, L = 0.12, 0.04, 1.3
    cfg = ambopt.parse_config(
        {
            "name": "t",
            "materials": {
                "s": {"density_kg_per_m3": 7800.0, "youngs_modulus_Pa": 2e11, "poisson_ratio": 0.29}
            },
            "rotor": {
                "sections": [
                    {
                        "length_m": L,
                        "outer_diameter_m": D,
                        "inner_diameter_m": d,
                        "material": "s",
                        "n_elements": 7,
                    }
                ]
            },
            "disks": [
                {
                    "node": 3,
                    "mass_kg": 20.0,
                    "polar_inertia_kg_m2": 0.5,
                    "transverse_inertia_kg_m2": 0.3,
                }
            ],
            "point_masses": [{"node": 8, "mass_kg": 5.0}],
        }
    )
    r = build_rotor(cfg)
    m_shaft = 7800 * np.pi / 4 * (D**2 - d**2) * L
    assert r.mass == pytest.approx(m_shaft + 25.0, rel=1e-13)
    x_disk, x_pm = r.nodes[2], r.nodes[7]
    xc = (m_shaft * L / 2 + 20 * x_disk + 5 * x_pm) / (m_shaft + 25)
    assert r.centre_of_mass() == pytest.approx(xc, rel=1e-12)
    ip, it = r.inertias()
    ip_shaft = m_shaft * (D**2 + d**2) / 8
    it_shaft = m_shaft * ((D**2 + d**2) / 16 + L**2 / 12) + m_shaft * (L / 2 - xc) ** 2
    it_ref = it_shaft + 0.3 + 20 * (x_disk - xc) ** 2 + 5 * (x_pm - xc) ** 2
    assert ip == pytest.approx(ip_shaft + 0.5, rel=1e-12)
    assert it == pytest.approx(it_ref, rel=1e-12)


def test_lumped_mass_total():
    r = build_rotor(uniform_shaft(9, mass_matrix="lumped"))
    assert r.mass == pytest.approx(7850 * np.pi / 4 * 0.01, rel=1e-13)
    M = r.M.toarray()
    assert np.count_nonzero(M - np.diag(np.diag(M))) == 0  # diagonal (eq. 35)


@pytest.mark.parametrize("mass_matrix", ["consistent", "lumped"])
def test_six_rigid_body_modes_free_free(mass_matrix):
    r = build_rotor(uniform_shaft(10, mass_matrix=mass_matrix))
    w2 = sla.eigh(r.K.toarray(), r.M.toarray(), eigvals_only=True)
    scale = w2.max()
    assert np.sum(np.abs(w2) < 1e-10 * scale) == 6
    assert w2[6] > 1e-6 * scale
    # rigid motions produce no elastic force
    for v in r.rigid_body_vectors().values():
        assert np.abs(r.K @ v).max() <= 1e-8 * abs(r.K).max()


def test_mass_diameter_adds_mass_not_stiffness():
    base = build_rotor(uniform_shaft(4))
    cfg = uniform_shaft(4).model_dump()
    cfg["rotor"]["sections"][0]["mass_outer_diameter_m"] = 0.15
    sleeve = build_rotor(ambopt.parse_config(cfg))
    assert abs(sleeve.K - base.K).max() == 0
    assert sleeve.mass == pytest.approx(7850 * np.pi / 4 * 0.15**2, rel=1e-13)


@settings(max_examples=25, deadline=None)
@given(
    L=st.floats(0.01, 2.0),
    D=st.floats(0.005, 0.5),
    ratio=st.floats(0.0, 0.95),
    n=st.integers(1, 6),
    shear=st.booleans(),
)
def test_invariants_property(L, D, ratio, n, shear):
    """Any valid uniform shaft: symmetric M, K; skew G; exact mass; K annihilates rigid motion."""
    r = build_rotor(
        uniform_shaft(n, length=L, diameter=D, inner=ratio * D, shear_deformation=shear)
    )
    M, K, G = r.M.toarray(), r.K.toarray(), r.G.toarray()
    assert np.allclose(M, M.T, rtol=0, atol=1e-13 * np.abs(M).max())
    assert np.allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())
    assert np.allclose(G, -G.T, rtol=0, atol=1e-14 * np.abs(G).max())
    assert r.mass == pytest.approx(7850 * np.pi / 4 * D**2 * (1 - ratio**2) * L, rel=1e-11)
    for v in r.rigid_body_vectors().values():
        assert np.abs(K @ v).max() <= 1e-7 * np.abs(K).max() * max(L, 1.0)


def test_rotor_model_is_memoized_on_its_own_inputs():
    """Designs that differ in bearings only share one rotor model; any change of the
    rotor's inputs (a section, a disk, a material) builds a new one, equal to a fresh
    build."""
    from ambopt.rotor.assembly import _build_rotor

    path = ambopt.example_path("homb_opt_base")
    a = build_rotor(ambopt.load_config(path))
    b = build_rotor(ambopt.load_config(path, {"bearings.0.turns": 60}))
    assert a is b
    cfg = ambopt.load_config(path, {"rotor.sections.1.outer_diameter_m": 0.11})
    c = build_rotor(cfg)
    assert c is not a
    fresh = _build_rotor(cfg)
    for name in ("M", "K", "C", "G"):
        np.testing.assert_array_equal(getattr(c, name).toarray(), getattr(fresh, name).toarray())
    d = build_rotor(ambopt.load_config(path, {"materials.steel.density_kg_per_m3": 7800.0}))
    assert d is not a and d.M.sum() < a.M.sum()
