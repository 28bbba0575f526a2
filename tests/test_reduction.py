"""Reduced closed-loop models with error control (``analysis.reduction``).

The full model's quantities are checked against independent solves of the loop on every
DOF (the banded second-order harmonic solver, LAPACK's dense eigensolver); the reduced
models' errors are then recomputed by dense solves of their first-order loops (not the
Hessenberg path the module uses), and the balanced truncation is compared with python-control's
``balred`` (SLICOT AB09AD) and with its own Hankel-singular-value bound.
"""

from __future__ import annotations

import numpy as np
import pytest

import ambopt
from ambopt.analysis import reduction as R
from ambopt.analysis.frequency_response import HarmonicSolver
from ambopt.analysis.harmonic import _forces
from ambopt.analysis.transient.reduction import ModalParts, force_dofs
from ambopt.system.closed_loop import build_closed_loop
from ambopt.threads import one_blas_thread

ROTORS = ["homb_rotor", "heavy_rotor_hemb"]


@pytest.fixture(scope="module", params=ROTORS)
def case(request):
    cfg = ambopt.load_config(ambopt.example_path(request.param))
    system = ambopt.build_system(cfg)
    with one_blas_thread():
        red = R.modal_reduction(system)
    return system, R.check_set(system), red


def _dense_quantities(cl, pts, system):
    """Response and sensitivity of a loop by dense LU solves of iω − A (independent of the
    module's Hessenberg path)."""
    n = cl.n_dof
    rows = np.eye(system.n_dof)[pts.dofs] if cl.basis is None else cl.basis[pts.dofs]
    I = np.eye(cl.n_states)
    resp = np.array([rows @ np.linalg.solve(1j * w * I - cl.A(w),
                                            cl.Bf @ _forces(system, w))[:n]
                     for w in pts.speeds_rad_s])  # fmt: skip
    C, De, _ = cl.output("c")
    A = cl.A(pts.speed_rad_s)
    sens = np.array([np.diag(C @ np.linalg.solve(1j * w * I - A, cl.Be) + De)
                     for w in pts.frequencies_rad_s])  # fmt: skip
    return resp, sens


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


def test_full_reference_is_the_loop_on_every_dof(case):
    """The lateral loop the reductions are measured against equals the loop on all DOFs
    (axial and torsional DOFs are decoupled): the unbalance response and the sensitivity
    functions against the banded second-order harmonic solver of the complete system, to
    1e-6 of their largest value (a 204- to 236-state loop whose entries span 15 orders: its
    balanced Schur solves hold 7 to 10 digits, 2.5e-7 measured on heavy_rotor_hemb's
    sensitivity, which is why ``analysis.reduction.tolerance`` starts at 1e-5); every
    in-band eigenvalue of the lateral loop appears among the complete loop's to 1e-6 (the
    y and z planes' nearly double eigenvalues move by about √ε under round-off: 2.4e-8
    measured)."""
    system, pts, _ = case
    full_cl = build_closed_loop(system)
    h = HarmonicSolver(system, full_cl)
    q = R.loop_quantities(R.full_loop(system), pts)
    ref = np.array([h.solve(w, w, force=_forces(system, w))[pts.dofs] for w in pts.speeds_rad_s])
    assert _rel(q.response, ref) < 1e-6
    C, De, _ = full_cl.output("c")
    m = len(full_cl.channels)
    sref = np.array([np.diag(C @ h.solve(w, pts.speed_rad_s, injection=np.eye(m)) + De)
                     for w in pts.frequencies_rad_s])  # fmt: skip
    assert _rel(q.sensitivity, sref) < 1e-6
    lam_all = np.linalg.eigvals(full_cl.A(pts.speed_rad_s))
    inb = q.eigenvalues[np.abs(q.eigenvalues) <= pts.band_rad_s]
    d = np.min(np.abs(inb[:, None] - lam_all[None, :]), axis=1) / np.abs(inb)
    assert inb.size > 10 and d.max() < 1e-6


def _harmonic_reference(system, pts):
    """Unbalance response and sensitivity functions of the complete loop by the banded
    second-order harmonic solver (independent of the reduction module)."""
    cl = build_closed_loop(system)
    h = HarmonicSolver(system, cl)
    ref = np.array([h.solve(w, w, force=_forces(system, w))[pts.dofs] for w in pts.speeds_rad_s])
    C, De, _ = cl.output("c")
    m = len(cl.channels)
    sref = np.array([np.diag(C @ h.solve(w, pts.speed_rad_s, injection=np.eye(m)) + De)
                     for w in pts.frequencies_rad_s])  # fmt: skip
    return ref, sref


@pytest.mark.parametrize(
    "name",
    ["homb_opt_base", "homb_rotor", "heavy_rotor_hemb", "hemb_opt_base", "flexible_support",
     "hemb_opt_base:undamped"],
)  # fmt: skip
def test_receptance_coupling_equals_the_loop_on_every_dof(name):
    """The full model's responses by receptance coupling of the rotor (what the check
    uses, ``analysis.receptance``) against the banded second-order harmonic solver of the
    complete loop: unbalance response and sensitivity functions to 1e-9 of their largest
    value on the five shipped loops and on one without rotor damping, whose rotor on a real
    reference spring would have undamped resonances in the band (measured 7e-14 to 3e-11:
    both are direct solves of well-scaled n × n systems; the Hessenberg path of the
    first-order loop holds 1e-10 to 2e-7 on the same cases).  A second controller on the
    same rotor reuses the receptance, and its responses match the solver too (a stale
    entry would not)."""
    from ambopt.analysis import receptance as RC

    example, _, variant = name.partition(":")
    cfg = ambopt.load_config(example_path := ambopt.example_path(example))
    if variant == "undamped":
        cfg = ambopt.load_config(example_path, {"rotor.damping": {"model": "none"}})
    system = ambopt.build_system(cfg)
    pts = R.check_set(system)
    if variant == "undamped":  # check exactly at the resonances of the rotor on a real
        # spring of the reference's size, where a lossless reference would be singular
        import dataclasses

        import scipy.linalg as sla

        from ambopt.rotor.assembly import lateral_dofs

        lat = lateral_dofs(system.n_dof)
        K = system.rotor.K[lat][:, lat].toarray()
        M = system.rotor.M[lat][:, lat].toarray()
        anchors = np.flatnonzero(np.isin(lat, [6 * (b.node - 1) + d for b in cfg.bearings
                                               for d in (1, 2)]))  # fmt: skip
        k = (2 * np.pi * 100.0) ** 2 * float(system.rotor.M.diagonal()[1::6].sum()) / 2
        K[anchors, anchors] += k
        G = pts.speed_rad_s * system.rotor.G[lat][:, lat].toarray()
        n = lat.size  # undamped and gyroscopic: the roots are λ = ±iω at the speed
        A = np.block([[np.zeros((n, n)), np.eye(n)],
                      [-sla.solve(M, K), -sla.solve(M, G)]])  # fmt: skip
        w = np.sort(sla.eigvals(A).imag)
        w = w[(w > 1.0) & (w < pts.band_rad_s)][:6]
        assert w.size >= 2
        pts = dataclasses.replace(pts, frequencies_rad_s=w, speeds_rad_s=pts.speeds_rad_s[:2])
    RC._CACHE.clear()
    with one_blas_thread():
        full = R.FullModel.of(system)
        got = R.full_quantities(system, full.closed_loop, pts, full.eigenvalues)
        ref, sref = _harmonic_reference(system, pts)
    assert ref.size and len(RC._CACHE) == 1
    assert _rel(got.response, ref) < 1e-9
    assert _rel(got.sensitivity, sref) < 1e-9
    # another controller on the same rotor: the rotor's receptance is reused
    d = system.config.model_dump()
    for b in d["bearings"]:
        b["control"]["proportional"] = b["control"]["proportional"] * 1.1
    other = ambopt.build_system(type(system.config).model_validate(d))
    with one_blas_thread():
        got2 = R.full_quantities(other, R.full_loop(other), pts)
        ref2, sref2 = _harmonic_reference(other, pts)
    assert len(RC._CACHE) == 1
    assert _rel(got2.response, ref2) < 1e-9 and _rel(got2.sensitivity, sref2) < 1e-9
    assert _rel(got2.sensitivity, got.sensitivity) > 1e-3  # a different loop indeed
    # a reduced loop's coordinates are not physical DOFs: refused, not misread
    red = R.modal_reduction(system).closed_loop
    with pytest.raises(ValueError, match="physical DOFs"):
        RC.coupled_responses(system, red, lambda w: _forces(system, w), pts.dofs,
                             pts.speeds_rad_s, pts.frequencies_rad_s, pts.speed_rad_s)  # fmt: skip


def test_modal_reduction_meets_its_tolerance_and_is_the_smallest(case):
    """The chosen modal truncation meets ``analysis.reduction.tolerance`` (1e-3) on all three
    quantities, recomputed here by dense solves against the complete system's harmonic
    solver; the next smaller mode count (a degenerate pair whole) fails on at least one.
    Both rotors keep fewer states than the fixed 10 kHz basis of before."""
    system, pts, red = case
    rep = red.report
    tol = system.config.analysis.reduction.tolerance
    assert rep.passed and rep.max_error <= tol and rep.tolerance == tol
    h = HarmonicSolver(system, build_closed_loop(system))
    ref = np.array([h.solve(w, w, force=_forces(system, w))[pts.dofs] for w in pts.speeds_rad_s])
    full = R.loop_quantities(R.full_loop(system), pts)

    def measured(cl):
        resp, sens = _dense_quantities(cl, pts, system)
        lam = np.linalg.eigvals(cl.A(pts.speed_rad_s))
        e_resp = max(_rel(r, f) for r, f in zip(resp, ref, strict=True))
        e_sens = _rel(sens, full.sensitivity)
        return max(R._eigen_error(lam, full.eigenvalues, pts), e_resp, e_sens)

    assert measured(red.closed_loop) <= tol
    parts = ModalParts.of(system, system.config.transient.max_mode_frequency_hz,
                          force_dofs(system))  # fmt: skip
    counts = R._mode_counts(parts.eigenvalues)
    i = counts.index(rep.n_modes)
    assert i > 0, "the static corrections alone already meet the tolerance"
    smaller = build_closed_loop(system, basis=parts.basis(counts[i - 1]))
    assert measured(smaller) > tol
    fixed = ModalParts.of(system, 1e4, force_dofs(system))
    assert rep.order < build_closed_loop(system, basis=fixed.basis(fixed.n_modes)).n_states


def test_a_tighter_tolerance_keeps_more_modes():
    """1e-2, 1e-3, 1e-4 on heavy_rotor_hemb: the order does not fall as the tolerance
    tightens, and each report meets its own tolerance."""
    system = ambopt.build_system(ambopt.load_config(ambopt.example_path("heavy_rotor_hemb")))
    orders = []
    with one_blas_thread():
        for tol in (1e-2, 1e-3, 1e-4):
            rep = R.modal_reduction(system, tolerance=tol).report
            assert rep.passed and rep.max_error <= tol
            orders.append(rep.order)
    assert orders == sorted(orders) and orders[-1] > orders[0]


@pytest.mark.parametrize("name", ROTORS)
def test_balanced_truncation_obeys_its_hankel_bound(name):
    """Balanced truncation of the closed loop at the operating speed: at every order whose
    Hankel tail 2 Σ σ_i exceeds the round-off floor of the balanced realization (1e-8 of
    σ₁), the largest singular value of G − G_r on 400 log-spaced frequencies and the in-band
    eigenfrequencies stays below the bound; at one order the reduced model's frequency
    response equals python-control's ``balred`` (SLICOT AB09AD, square-root method) to 1e-6
    of ‖G‖ (both truncate the same balanced realization; their Gramian solvers differ)."""
    control = pytest.importorskip("control")
    pytest.importorskip("slycot")
    import scipy.linalg as sla

    system = ambopt.build_system(ambopt.load_config(ambopt.example_path(name)))
    pts = R.check_set(system)
    cl = R.full_loop(system)
    A, (d, _) = sla.matrix_balance(cl.A(pts.speed_rad_s), permute=False, separate=True)
    B = cl.Be / d[:, None]
    C = cl.output("c")[0] * d[None, :]
    with one_blas_thread():
        Ab, Bb, Cb, hsv = R.balanced_realization(A, B, C)
    lam = np.linalg.eigvals(A)
    w = np.unique(np.concatenate([np.geomspace(2 * np.pi, pts.band_rad_s * 2, 400),
                                  np.abs(lam.imag[np.abs(lam) < 2 * pts.band_rad_s])]))  # fmt: skip

    def G(A_, B_, C_, x):
        return C_ @ np.linalg.solve(1j * x * np.eye(A_.shape[0]) - A_, B_)

    Gf = [G(A, B, C, x) for x in w]
    checked = 0
    for r in (4, 8, 12, 16, 24, 32, 48):
        bound = 2 * hsv[r:].sum()
        if bound < 1e-8 * hsv[0]:
            continue
        err = max(np.linalg.norm(G(Ab[:r, :r], Bb[:r], Cb[:, :r], x) - g, 2)
                  for x, g in zip(w, Gf, strict=True))  # fmt: skip
        assert err <= bound, (r, err, bound)
        checked += 1
    assert checked >= 5
    r = 16
    ref = control.balred(control.ss(A, B, C, 0), r, method="truncate")
    diff = max(np.linalg.norm(G(Ab[:r, :r], Bb[:r], Cb[:, :r], x) - G(ref.A, ref.B, ref.C, x), 2)
               for x in w)  # fmt: skip
    assert diff < 1e-6 * hsv[0]


def test_balanced_reduction_report():
    """The tolerance-driven balanced truncation of heavy_rotor_hemb at 1e-2: its errors meet
    the tolerance, its measured H∞ error stays below its Hankel bound, and one order less
    fails."""
    pytest.importorskip("slycot")
    system = ambopt.build_system(ambopt.load_config(ambopt.example_path("heavy_rotor_hemb")))
    with one_blas_thread():
        rep = R.balanced_reduction(system, tolerance=1e-2).report
    assert rep.passed and rep.max_error <= 1e-2
    assert rep.hinf_error <= rep.hankel_bound
    assert len(rep.tried) >= 2 and rep.tried[-1]["order"] == rep.order
    assert rep.tried[-2]["order"] == rep.order - 1 and rep.tried[-2]["max_error"] > 1e-2


def test_results_json_reports_the_reduction():
    """``analyze`` of a config with a transient writes the ``reduction`` section: the order
    the fast path uses and its errors (all within tolerance); the stability stage's
    eigenvalues are the full model's the check solved."""
    cfg = ambopt.load_config(ambopt.example_path("homb_rotor"))
    d = cfg.model_dump()
    d["analysis"]["reduction"]["balanced"] = True
    d["transient"]["levitation"] = None
    d["transient"]["unbalance"] = None
    d["transient"]["run_up"] = None
    cfg = type(cfg).model_validate(d)
    run = ambopt.pipeline.Run(cfg)
    with one_blas_thread():
        for name in ("geometry", "build", "stability"):
            ambopt.pipeline.stage_named(name).run(run)
    sec = run.results["reduction"]
    assert sec["method"] == "modal" and sec["passed"]
    assert sec["full_order"] == run.results["stability"]["n_states"] > sec["order"]
    assert max(sec["errors"].values()) <= sec["tolerance"]
    assert sec["balanced"]["hinf_error"] <= sec["balanced"]["hankel_bound"]


def test_balanced_truncation_without_slycot(monkeypatch):
    """The scipy fallback (Bartels–Stewart Gramians, square roots of their eigen-
    decompositions) gives the same Hankel singular values as SLICOT's Hammarling factors to
    5e-5 of σ₁ (1.4e-5 measured: its factors carry about √ε ‖P‖ of error), and obeys the
    Hankel bound at orders whose tail exceeds 1e-4 of σ₁ (the stated floor)."""
    pytest.importorskip("slycot")
    import sys

    import scipy.linalg as sla

    system = ambopt.build_system(ambopt.load_config(ambopt.example_path("heavy_rotor_hemb")))
    pts = R.check_set(system)
    cl = R.full_loop(system)
    A, (d, _) = sla.matrix_balance(cl.A(pts.speed_rad_s), permute=False, separate=True)
    B, C = cl.Be / d[:, None], cl.output("c")[0] * d[None, :]
    with one_blas_thread():
        *_, hsv_ref = R.balanced_realization(A, B, C)
        monkeypatch.setitem(sys.modules, "slycot", None)  # the import now fails
        Ab, Bb, Cb, hsv = R.balanced_realization(A, B, C)
    assert np.max(np.abs(hsv[:40] - hsv_ref[:40])) < 5e-5 * hsv_ref[0]
    w = np.geomspace(2 * np.pi, 2 * pts.band_rad_s, 300)
    for r in (8, 16, 24):
        bound = 2 * hsv[r:].sum()
        assert bound > 1e-4 * hsv[0]
        err = max(np.linalg.norm(C @ np.linalg.solve(1j * x * np.eye(A.shape[0]) - A, B)
                                 - Cb[:, :r] @ np.linalg.solve(1j * x * np.eye(r) - Ab[:r, :r],
                                                               Bb[:r]), 2) for x in w)  # fmt: skip
        assert err <= bound


def test_a_spillover_instability_above_the_band_is_not_missed():
    """homb_rotor without its 0.5 % modal damping: the electronics' phase lag drives every
    bending mode from 2.2 to 14.9 kHz unstable (Re λ up to +50 /s at 3.5 kHz, the config's
    own note), above the 2 kHz band.  The eigenvalue check takes every unstable eigenvalue
    of the full model: with modes allowed to 30 kHz the chosen reduction keeps them and
    reproduces the largest real part to 1e-4; with the default 10 kHz cap no count can
    hold the 11-15 kHz ones, the report says so (passed false), and the stability stage
    still reports the design unstable from the full model's eigenvalues."""
    cfg = ambopt.load_config(ambopt.example_path("homb_rotor"))
    d = cfg.model_dump()
    d["rotor"]["damping"] = {"model": "modal", "ratios": [0.0]}
    for k in ("levitation", "unbalance", "run_up"):
        d["transient"][k] = None
    cfg = type(cfg).model_validate(d)
    system = ambopt.build_system(cfg)
    pts = R.check_set(system)
    with one_blas_thread():
        lam = np.linalg.eigvals(build_closed_loop(system).A(pts.speed_rad_s))
        # unstable beyond round-off: the undamped axial and torsional modes of this loop
        # sit on the axis, their real parts ±1e-10 of noise (1e-15 of |λ|); the free
        # torsional rigid-body motion is a defective double zero, which round-off splits
        # by its square root (±2e-3 /s, real on one machine, imaginary on another), so
        # roots below the check set's 1 Hz floor are not judged
        bad = lam[(lam.real > 1e-9 * np.abs(lam).max()) & (np.abs(lam) > pts.floor_rad_s)]
        assert bad.size and np.all(np.abs(bad) > pts.band_rad_s)
        wide = R.modal_reduction(system, max_frequency_hz=3e4)
        assert wide.report.passed
        lr = np.linalg.eigvals(wide.closed_loop.A(pts.speed_rad_s))
        assert lr.real.max() == pytest.approx(bad.real.max(), rel=1e-4)
        rep = R.modal_reduction(system).report
        assert not rep.passed
        assert rep.full_max_real_part_per_s == pytest.approx(bad.real.max(), rel=1e-6)
        run = ambopt.pipeline.Run(cfg)
        for name in ("geometry", "build", "stability"):
            ambopt.pipeline.stage_named(name).run(run)
        # an optimizer that reads only the stability: rejected on the full model's
        # eigenvalues, before any reduced model is searched for
        lean = ambopt.pipeline.Run(cfg, wanted=frozenset({"stability.max_real_part_per_s"}))
        for name in ("geometry", "build", "stability"):
            ambopt.pipeline.stage_named(name).run(lean)
    assert not lean.results["stability"]["stable"]
    assert "plant_operation" not in lean._models and "reduction" not in lean.results
    assert run.results["reduction"]["passed"] is False  # analyze reports it all the same
    assert run.results["stability"]["max_real_part_per_s"] == pytest.approx(bad.real.max(),
                                                                             rel=1e-6)  # fmt: skip


def test_a_dropped_twin_of_a_close_pair_fails_the_eigenvalue_check():
    """Partners are matched one to one: a reduced model that keeps one of two eigenvalues
    1e-5 apart (an anisotropic pair) and has nothing else near them fails the check, where
    a nearest-neighbour distance would pass it at 1e-5."""
    pts = R.CheckSet(0.0, 1e4, 2 * np.pi, np.zeros(0), np.zeros(0, int), np.zeros(0))
    pair = np.array([-10 + 1000j, -10 + 1000.01j])
    far = np.array([-50 + 9000j])
    full = np.concatenate([pair, pair.conj(), far, far.conj()])
    kept_one = np.concatenate([pair[:1], pair[:1].conj(), far, far.conj()])
    assert R._eigen_error(full, full, pts) == 0.0
    assert R._eigen_error(kept_one, full, pts) > 1.0  # fewer eigenvalues: inf
    # as many eigenvalues, the twin's place taken by a spurious one at 5 kHz: a nearest
    # neighbour would match both twins to the kept one (1e-5); one to one cannot
    spurious = np.array([-10 + 5000j])
    same_count = np.concatenate([kept_one, spurious, spurious.conj()])
    assert R._eigen_error(same_count, full, pts) > 1.0
    shifted = full * (1 + 1e-6)
    assert R._eigen_error(shifted, full, pts) == pytest.approx(1e-6, rel=1e-3)
