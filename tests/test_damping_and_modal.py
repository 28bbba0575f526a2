"""Structural damping models and the modal solver paths."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import ambopt
from ambopt.analysis.modal import complex_modes
from ambopt.rotor import build_rotor, rayleigh_coefficients

from conftest import uniform_shaft


def _undamped_lateral(cfg):
    r = build_rotor(cfg)
    w2 = sla.eigh(r.K.toarray(), r.M.toarray(), eigvals_only=True)
    return np.sqrt(np.clip(w2, 0, None))


def test_rayleigh_coefficients_hit_both_pairs():
    a, b = rayleigh_coefficients([(0.1, 126.0), (0.1, 6283.0)])
    for w in (126.0, 6283.0):
        assert a / (2 * w) + b * w / 2 == pytest.approx(0.1, rel=1e-12)
    # the two-pair solution by hand, and the values § 4.4 prints (α = 24.70 s⁻¹,
    # β = 3.121e-5 s: half a unit of their last printed digit)
    assert a == pytest.approx(2 * 0.1 * 126 * 6283 / (126 + 6283), rel=1e-12)
    assert b == pytest.approx(2 * 0.1 / (126 + 6283), rel=1e-12)
    assert a == pytest.approx(24.70, abs=5e-3)
    assert b == pytest.approx(3.121e-5, abs=5e-9)


def test_rayleigh_damped_modes_follow_formula():
    """Proportional damping: every elastic mode has ζ = α/(2ω) + βω/2 exactly."""
    pairs = [[0.02, 2000.0], [0.05, 20000.0]]
    cfg = uniform_shaft(12, damping={"model": "rayleigh", "pairs": pairs})
    a, b = rayleigh_coefficients(pairs)
    m = ambopt.modal_analysis(ambopt.build_system(cfg), 0.0, n_modes=12)
    wn = m.natural_frequencies_hz * 2 * np.pi
    np.testing.assert_allclose(m.damping_ratios, a / (2 * wn) + b * wn / 2, rtol=1e-7)


def test_modal_damping_ratios_per_mode_group():
    ratios = [0.01, 0.02, 0.03]
    cfg = uniform_shaft(12, damping={"model": "modal", "ratios": ratios})
    m = ambopt.modal_analysis(ambopt.build_system(cfg), 0.0, n_modes=12)
    undamped = np.unique(np.round(_undamped_lateral(uniform_shaft(12)), 6))
    elastic = undamped[undamped > 1.0]
    groups = {float(f): ratios[min(i, 2)] for i, f in enumerate(elastic)}
    for wn, z in zip(m.natural_frequencies_hz * 2 * np.pi, m.damping_ratios, strict=True):
        f0 = min(groups, key=lambda f: abs(f - wn))
        assert z == pytest.approx(groups[f0], rel=1e-6)
    assert m.stability == "marginal"  # lateral rigid-body modes of a free-free shaft


def test_sparse_solver_matches_dense():
    sys_ = ambopt.build_system(ambopt.load_config(ambopt.example_path("heavy_rotor_hemb")))
    om = 3600 * np.pi / 30
    dense = complex_modes(sys_.M, sys_.C, sys_.G, sys_.K, om)
    sparse = complex_modes(sys_.M, sys_.C, sys_.G, sys_.K, om, n_modes=10, solver="sparse")
    assert dense.complete and not sparse.complete
    d = dense.eigenvalues[np.abs(dense.eigenvalues) > 1e-3][:10]
    s = sparse.eigenvalues[np.abs(sparse.eigenvalues) > 1e-3][:10]
    np.testing.assert_allclose(s, d, rtol=1e-8)  # 1e-11 measured (test_eigen_paths.py)


def test_stability_verdicts():
    cfg = ambopt.load_config(ambopt.example_path("homb_rotor"))
    m = ambopt.modal_analysis(ambopt.build_system(cfg))
    assert m.stable and m.max_real_part_per_s < 0
    assert m.max_amplification_factor == pytest.approx(1 / (2 * m.damping_ratios.min()))
    # without feedback a biased AMB has negative stiffness: the open loop is unstable
    open_loop = ambopt.apply_overrides(
        cfg, {"bearings.0.control": None, "bearings.1.control": None}
    )
    sys_ol = ambopt.build_system(open_loop)
    assert sys_ol.bearings[0].k[0, 0] < 0
    u = ambopt.modal_analysis(sys_ol)
    assert u.stability == "unstable" and not u.stable and u.max_real_part_per_s > 0
