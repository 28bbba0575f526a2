"""Transients (issue 5): the compiled circuit against the Python actuator models, the
fast path against the reference path and the harmonic response, the small-signal limit,
time-step convergence, the drop onto the catchers, amplifier limits, the interpreter
twin of the kernels."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ambopt
from ambopt.analysis import transient as T
from ambopt.analysis.frequency_response import HarmonicSolver
from ambopt.analysis.harmonic import _respond, orbit_semi_major
from ambopt.analysis.transient import build_plant, reduce_plant
from ambopt.analysis.transient.reduction import ModalParts
from ambopt.standards import iso14839_2_zone
from ambopt.system.closed_loop import build_closed_loop


def _system(name: str, **transient):
    cfg = ambopt.load_config(ambopt.example_path(name))
    d = cfg.model_dump()
    d["transient"] = {**(d.get("transient") or {}), **transient}
    return ambopt.build_system(type(cfg).model_validate(d))


@pytest.fixture(scope="module")
def homb():
    sysm = _system("homb_rotor", gravity_m_per_s2=0.0)
    cl = build_closed_loop(sysm)
    full = build_plant(sysm, closed_loop=cl)
    return sysm, cl, full, reduce_plant(full, 1e4)


@pytest.fixture(scope="module")
def heavy():
    sysm = _system("heavy_rotor_hemb", gravity_m_per_s2=0.0)
    full = build_plant(sysm)
    return sysm, full, reduce_plant(full, 1e4)


def _kernel_force(plant, b, y, z, iy, iz):
    from ambopt.analysis.transient import kernels as K

    c = plant.circuit
    U = np.zeros(max(c.n_nodes_max, 1))
    phi = np.zeros(c.R0.size)
    dphi = np.zeros(c.R0.size)
    zero = np.zeros(2 * c.bnodes.size)  # k_d, K_i: not read by the circuit solve
    circ = c.kernel_tuple(zero, zero)
    work = K.circuit_workspace(c.R0.size, c.n_nodes_max)
    st = K.solve_bearing(b, y, z, iy, iz, circ, U, phi, dphi, work)
    assert st == K.OK
    sl = slice(c.bbr[b], c.bbr[b + 1])
    e = c.derate[b] * phi[sl]
    F = np.array([-0.5 * np.sum(e * e * c.gy[sl]), -0.5 * np.sum(e * e * c.gz[sl])])
    return F, e[list(np.array(c.gap_branches[b]) - c.bbr[b])] / c.garea[b]


@pytest.mark.parametrize(
    "name", ["homb_rotor", "heavy_rotor_hemb", "hemb_design_a", "hemb_opt_base"]
)
def test_compiled_circuit_equals_the_actuator_models(name):
    """Random displacements and currents, deep into saturation: the kernel's force
    (virtual work on the table read off the branches) equals the actuator model's
    (pole forces from its own circuit solution) to 1e-8 relative.  hemb_opt_base drives
    its coils unipolar (I_b = 4 A, |i_c| up to 12 A: the clip at zero is exercised)."""
    sysm = _system(name)
    acts = [b.actuator for b in sysm.bearings if b.actuator is not None]
    from ambopt.analysis.transient import circuit_table

    tab = circuit_table(acts)

    class P:
        circuit = tab

    rng = np.random.default_rng(3)
    for b, act in enumerate(acts):
        g = act.air_gap
        for _ in range(25):
            y, z = rng.uniform(-0.6 * g, 0.6 * g, 2) / np.sqrt(2)
            iy, iz = rng.uniform(-12, 12, 2)
            F, B = _kernel_force(P, b, y, z, iy, iz)
            st = act.state(y, z, iy, iz)
            scale = max(np.abs(st.force).max(), 1.0)
            np.testing.assert_allclose(F, st.force, atol=1e-8 * scale)
            np.testing.assert_allclose(B, st.gap_flux_density, atol=1e-9)


def test_compiled_circuit_takes_its_linear_solve_only_where_the_iron_is_linear():
    """The kernel solves a bearing's circuit as a linear network when every iron segment
    stays below B₁ of its eq. 16 curve (homb_rotor: near the centre) and by Newton's
    iteration beyond (2 × 12 A at 0.5 g saturates the poles); both agree with the
    actuator model's own circuit solution (`circuit.py`) to 1e-9 T."""
    from ambopt.analysis.transient import circuit_table
    from ambopt.analysis.transient import kernels as K

    sysm = _system("homb_rotor")
    act = next(b.actuator for b in sysm.bearings if b.actuator is not None)
    tab = circuit_table([act])
    c = tab.kernel_tuple(np.zeros(2), np.zeros(2))

    class P:
        circuit = tab

    def linear(y, z, iy, iz):
        nb = tab.R0.size
        work = K.circuit_workspace(nb, tab.n_nodes_max)
        U, phi, dphi = np.zeros(tab.n_nodes_max), np.zeros(nb), np.zeros(nb)
        st = K._solve_linear(0, y, z, iy, iz, c.bbr, c.bnodes, c.lin, c.lini, U, phi, dphi,
                             work.L)  # fmt: skip
        assert st in (K.OK, K.NOT_LINEAR)
        return st == K.OK

    g = act.air_gap
    for pt, lin in (((0.0, 0.0, 0.0, 0.0), True), ((0.1 * g, -0.05 * g, 1.0, -0.5), True),
                    ((0.5 * g, 0.0, 12.0, 12.0), False)):  # fmt: skip
        assert linear(*pt) is lin
        _, B = _kernel_force(P, 0, *pt)
        np.testing.assert_allclose(B, act.state(*pt).gap_flux_density, atol=1e-9)


@pytest.mark.parametrize("name", ["homb_rotor", "hemb_design_a"])
def test_the_gap_closes_at_the_same_displacement_in_the_models_and_the_kernel(name):
    """One threshold, ``GAP_CLOSED_FRACTION`` of the nominal gap: a displacement along a
    pole axis that leaves 2e-3 of the gap is solved by both the actuator model and the
    compiled circuit; one that leaves 5e-4 is a closed gap for both (the kernel had
    1e-3 and the models 0)."""
    from ambopt.actuators.circuit import GAP_CLOSED_FRACTION
    from ambopt.analysis.transient import circuit_table
    from ambopt.analysis.transient import kernels as K

    sysm = _system(name)
    act = next(b.actuator for b in sysm.bearings if b.actuator is not None)
    tab = circuit_table([act])
    c = tab
    zero = np.zeros(2 * c.bnodes.size)
    circ = c.kernel_tuple(zero, zero)
    axis = 1.0 / float(getattr(act, "c", 1.0))  # pole-axis gap per unit y
    for left, closed in ((2 * GAP_CLOSED_FRACTION, False), (0.5 * GAP_CLOSED_FRACTION, True)):
        y = act.air_gap * (1.0 - left) * axis
        U = np.zeros(max(c.n_nodes_max, 1))
        phi, dphi = np.zeros(c.R0.size), np.zeros(c.R0.size)
        work = K.circuit_workspace(c.R0.size, c.n_nodes_max)
        st = K.solve_bearing(0, y, 0.0, 0.0, 0.0, circ, U, phi, dphi, work)
        assert (st == K.GAP_CLOSED) is closed, (left, st)
        if closed:
            with pytest.raises(ValueError, match="closes"):
                act.state(y, 0.0, 0.0, 0.0)
        else:
            assert np.all(np.isfinite(act.state(y, 0.0, 0.0, 0.0).force))


def test_linear_unbalance_transient_equals_the_harmonic_response(homb):
    """HOMB at 3600 rpm from rest, no gravity: the steady orbit of the fast linear run
    equals the harmonic response within 1 % (measured 0.08 %: the slowest mode has not
    fully decayed after 0.3 s)."""
    sysm, cl, _, red = homb
    x = _respond(HarmonicSolver(sysm, cl), sysm, 3600.0, np.array([6 * 4 + 1, 6 * 4 + 2]))
    a = float(orbit_semi_major(x[0], x[1]))
    r = T.run_fast(red, np.zeros(red.n_states), 0.3, T.Speed.rpm(3600), T.Flags.of_model("linear"),
                   2e-5, 1e-4)  # fmt: skip
    assert T.steady_amplitude(r, 5, 5 / 60) == pytest.approx(a, rel=1e-2)


def test_fast_path_equals_reference_path_linear_unbalance(homb):
    _, _, full, red = homb
    sp = T.Speed.rpm(3600)
    fl = T.Flags.of_model("linear")
    rf = T.run_fast(red, np.zeros(red.n_states), 0.06, sp, fl, 2e-5, 1e-4)
    rr = T.run_reference(full, np.zeros(full.n_states), 0.06, sp, fl, 1e-4, rtol=1e-6)
    assert rr.ok
    # measured ≤ 2.9e-5 (ETD2 at 20 µs on the reduced plant against Radau at rtol 1e-6 on
    # the full one); 1e-3 (the 1 % is the ceiling)
    for k in (5, 19):
        assert np.abs(rf.node(k)).max() == pytest.approx(np.abs(rr.node(k)).max(), rel=1e-3)
        assert T.steady_amplitude(rf, k, 2 / 60) == pytest.approx(
            T.steady_amplitude(rr, k, 2 / 60), rel=1e-3
        )
    assert np.abs(rf.current).max() == pytest.approx(np.abs(rr.current).max(), rel=1e-3)


def test_fast_path_with_sensor_runout_equals_the_reference_path():
    """The runout inputs (homb_rotor's five-harmonic runouts of Table 2 on its four channels)
    through the fast path (reduced plant, only the input columns a run can make nonzero)
    and the reference path (full plant, Radau, the interpreted inputs): the same bearing
    orbit and coil currents over 12 ms at 3600 rpm (measured 1.6e-5 and 1.0e-5 over 20 ms),
    to 1e-3 as the unbalance case; without the runout the run stays at rest."""
    sysm = _system("homb_rotor", gravity_m_per_s2=0.0)
    d = sysm.config.model_dump()
    d["unbalances"] = []
    sysm = ambopt.build_system(type(sysm.config).model_validate(d))
    f = sysm.config.transient.max_mode_frequency_hz
    red = T.reduced_plant(sysm, f, runout=True)
    full = build_plant(sysm, runout=True)
    assert red.runout[0].size == 20  # 4 channels x 5 harmonics
    sp = T.Speed.rpm(3600)
    fl = T.Flags.of_model("linear")
    rf = T.run_fast(red, np.zeros(red.n_states), 0.012, sp, fl, 2e-5, 1e-4)
    rr = T.run_reference(full, np.zeros(full.n_states), 0.012, sp, fl, 1e-4, rtol=1e-6)
    assert rf.ok and rr.ok
    node = sysm.config.bearings[0].node
    peak = np.abs(rr.node(node)).max()
    assert peak > 1e-7  # the runout drives the rotor: the comparison below is not 0 = 0
    assert np.abs(rf.node(node)).max() == pytest.approx(peak, rel=1e-3)
    assert np.abs(rf.current).max() == pytest.approx(np.abs(rr.current).max(), rel=1e-3)


def test_fast_path_equals_reference_path_nonlinear_levitation(heavy):
    """§ 4.4 heavy rotor (no gravity) lifted from −2.5e-4 m with circuit forces, amplifier
    limits and catchers: maximum displacement, the whole z(t), peak current and flux
    density within 1e-4 (measured ≤ 3.9e-6; the issue's 1 % is the ceiling)."""
    _, full, red = heavy
    sp = T.Speed.rpm(0)
    fl = T.Flags.of_model("nonlinear")
    t_end = 0.02
    rf = T.run_fast(red, T.rigid_offset_state(red, 0, -2.5e-4), t_end, sp, fl, 1e-5, 1e-4)
    rr = T.run_reference(full, T.rigid_offset_state(full, 0, -2.5e-4), t_end, sp, fl, 1e-4)
    assert rf.ok and rr.ok
    for k in (7, 21):
        zf, zr = rf.node(k)[1], rr.node(k)[1]
        assert np.abs(zf).max() == pytest.approx(np.abs(zr).max(), rel=1e-4)
        assert np.abs(zf - zr).max() <= 1e-4 * np.abs(zr).max()
    assert np.abs(rf.current).max() == pytest.approx(np.abs(rr.current).max(), rel=1e-4)
    assert rf.max_flux_density() == pytest.approx(rr.max_flux_density(), rel=1e-4)


def test_small_signal_nonlinear_equals_linear(heavy):
    """A 1 µm lift (4e-3 of the gap): the nonlinear run (circuits, limits, catchers)
    equals the linear one to 1e-5 of its amplitude (measured 7e-7 and 9e-7: the force is
    odd in offset and current together, so its first nonlinear term is cubic and the
    relative error goes as (x/g)² ≈ 1.6e-5 times a coefficient below 1)."""
    _, _, red = heavy
    x0 = T.rigid_offset_state(red, 0, -1e-6)
    sp = T.Speed.rpm(0)
    rn = T.run_fast(red, x0, 0.02, sp, T.Flags.of_model("nonlinear"), 1e-5, 1e-4)
    rl = T.run_fast(red, x0, 0.02, sp, T.Flags.of_model("linear"), 1e-5, 1e-4)
    assert np.abs(rn.node(7) - rl.node(7)).max() <= 1e-5 * np.abs(rl.node(7)).max()
    assert np.abs(rn.current - rl.current).max() <= 1e-5 * np.abs(rl.current).max()


def test_fast_path_converges_at_second_order():
    """ETD2 on the nonlinear unbalance transient of the HOMB rotor (circuit forces,
    gravity, from the static equilibrium; smooth right-hand side): the error against
    h/16 falls by 4 per halving of h (measured orders 2.01, 1.99, 2.00).  A levitation
    kick is not in the asymptotic range at these steps: its inputs change on the 10 µs
    time scale of the electronics."""
    sysm = _system("homb_rotor", gravity_m_per_s2=9.80665)
    red = reduce_plant(build_plant(sysm), 1e4)
    fl = T.Flags(forces=True, amplifier_limits=False, catchers=False)
    x0, ok = T.static_equilibrium(red, fl, 3600.0)
    assert ok
    sp = T.Speed.rpm(3600)
    hs = [8e-5, 4e-5, 2e-5, 1e-5]
    ref = T.run_fast(red, x0, 0.02, sp, fl, hs[-1] / 16, hs[0])
    errs = [np.abs(T.run_fast(red, x0, 0.02, sp, fl, h, hs[0]).node(5) - ref.node(5)).max()
            for h in hs]  # fmt: skip
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2.0) < 0.15), orders


def test_rotor_dropped_with_bearings_off_rests_on_the_catchers():
    sysm = _system("homb_rotor")
    plant = reduce_plant(build_plant(sysm, bearings_on=False), 1e4)
    r = T.run_fast(plant, np.zeros(plant.n_states), 0.3, T.Speed.rpm(0),
                   T.Flags.of_model("nonlinear"), 1e-5, 1e-4)  # fmt: skip
    assert r.ok
    weight = sysm.rotor.mass * 9.80665
    fz = r.catcher_force[:, 1, -1].sum()
    assert fz == pytest.approx(weight, rel=2e-3)  # measured 2.3e-4 (contact damping decaying)
    for k in r.catcher_nodes:
        assert r.node(k)[1, -1] < -2.5e-4  # resting in contact, below the clearance


def test_amplifier_limits_hold_and_removing_them_gives_the_linear_run(heavy):
    _, _, red = heavy
    x0 = T.rigid_offset_state(red, 0, -2.5e-4)
    sp = T.Speed.rpm(0)
    lim = T.run_fast(red, x0, 0.02, sp, T.Flags(False, True, False), 1e-5, 1e-5)
    vs = red.voltage_limit[0]
    assert np.abs(lim.voltage).max() <= vs * (1 + 1e-12)
    assert np.abs(lim.current).max() <= red.current_limit[0] * (1 + 1e-12)
    from dataclasses import replace

    tight = replace(red, voltage_limit=np.full(4, 2.0), current_limit=np.full(4, 0.2))
    r2 = T.run_fast(tight, x0, 0.02, sp, T.Flags(False, True, False), 1e-5, 1e-5)
    assert np.abs(r2.voltage).max() <= 2.0 * (1 + 1e-12)
    assert np.abs(r2.current).max() <= 0.2 * (1 + 1e-12)
    assert np.abs(r2.voltage).max() == pytest.approx(2.0)
    free = replace(red, voltage_limit=np.full(4, np.inf), current_limit=np.full(4, np.inf))
    r3 = T.run_fast(free, x0, 0.02, sp, T.Flags(False, True, False), 1e-5, 1e-5)
    rl = T.run_fast(red, x0, 0.02, sp, T.Flags.of_model("linear"), 1e-5, 1e-5)
    # equal to round-off: the linear run's ETD matrices come from the exponential of a
    # smaller augmented matrix (only its active inputs), so they differ in the last bits;
    # over 2000 steps that is 5e-12 of the peak current (measured)
    for a, b in ((r3.displacement, rl.displacement), (r3.current, rl.current)):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-10 * np.abs(b).max())


_TWIN = r"""
import json, sys, numpy as np, ambopt
from ambopt.analysis import transient as T
from ambopt.analysis.transient import build_plant, reduce_plant
cfg = ambopt.load_config(ambopt.example_path("heavy_rotor_hemb"))
d = cfg.model_dump(); d["transient"] = {"gravity_m_per_s2": 0.0}
s = ambopt.build_system(type(cfg).model_validate(d))
p = reduce_plant(build_plant(s), 1e4)
r = T.run_fast(p, T.rigid_offset_state(p, 0, -2.5e-4), 0.002, T.Speed.rpm(0),
               T.Flags.of_model("nonlinear"), 1e-5, 1e-4)
print(json.dumps({"z": r.node(7)[1].tolist(), "i": r.current.ravel().tolist(),
                  "b": r.flux_density[0].ravel().tolist()}))
"""


def test_interpreted_twin_equals_the_compiled_kernel():
    out = {}
    for jit in ("0", "1"):
        env = {**os.environ, "NUMBA_DISABLE_JIT": jit}
        p = subprocess.run([sys.executable, "-c", _TWIN], env=env, capture_output=True,
                           text=True, check=True)  # fmt: skip
        out[jit] = json.loads(p.stdout.strip().splitlines()[-1])
    for k in ("z", "i", "b"):  # the compiled dot products are reassociated (vectorized):
        # agreement to 1e-10 of each signal's largest value, not bit for bit
        scale = np.abs(out["1"][k]).max()
        np.testing.assert_allclose(out["0"][k], out["1"][k], rtol=1e-10, atol=1e-10 * scale)


def test_results_sections_and_plots(tmp_path):
    from ambopt.cli import main

    assert main(["analyze", str(ambopt.example_path("homb_rotor")), "--out",
                 str(tmp_path)]) == 0  # fmt: skip
    d = json.loads((tmp_path / "results.json").read_text())
    for key in ("success", "final_position_m", "max_current_A", "max_voltage_V",
                "max_flux_density_T", "current_saturated", "voltage_saturated",
                "flux_saturated"):  # fmt: skip
        assert key in d["levitation"]
    for key in ("speed_rpm", "max_displacement_m", "steady_amplitude_m", "max_current_A",
                "max_voltage_V", "max_flux_density_T", "clearance_ratio", "zone"):  # fmt: skip
        assert key in d["unbalance_transient"]
    u = d["unbalance_transient"]
    assert u["zone"] == iso14839_2_zone(u["steady_amplitude_m"], u["min_clearance_m"]) == "A"
    assert u["clearance_ratio"] == pytest.approx(u["steady_amplitude_m"] / u["min_clearance_m"])
    assert d["levitation"]["max_voltage_V"] <= 220.0 + 1e-9
    assert (d["levitation"]["model"], d["levitation"]["method"]) == ("nonlinear", "fast")
    for f in ("levitation.png", "unbalance_transient.png", "levitation_channels.png"):
        assert (tmp_path / f).stat().st_size > 1000


def test_static_equilibrium_solves_the_ill_conditioned_closed_loop():
    """The ch. 8 base with a 100 Hz amplifier (cond(A) ≈ 7e16): the equilibrium satisfies
    A x + b = 0 in every row (relative to the row's scale), and the bearing sag equals
    the weight share over the static closed-loop stiffness K_i·(1181 G_p) + k_pos within
    1e-8 (statics: each bearing of the symmetric rotor carries half the weight through its
    spring to ground, whatever the shaft's bending between them; measured 7e-11).
    An unscaled least-squares solve once returned 0.61 mm here for 84 µm."""
    from ambopt.optimize.evaluate import Evaluator
    from ambopt.optimize.problem import load_problem

    prob, base = load_problem(ambopt.example_path("homb_opt_3600"))
    x = [0.04, 5e-4, 0.018, 0.036, 0.002, 0.002, 54, 0.09, 43.387, 0.769]
    sysm = ambopt.build_system(Evaluator(prob, base).config(x))
    plant = T.plant_for(sysm, "fast")
    xe, ok = T.static_equilibrium(plant, T.Flags.of_model("linear"), 3600.0)
    A = plant.A0 + 3600 * np.pi / 30 * plant.A1
    res = A @ xe + plant.B[:, -1]
    scale = np.abs(A).max(axis=1) * np.abs(xe).max() + np.abs(plant.B[:, -1])
    assert ok and np.all(np.abs(res) <= 1e-9 * np.maximum(scale, 1e-300))
    act = sysm.bearings[0].actuator
    k_static = act.current_stiffness * 1181.0 * 43.387 - abs(act.position_stiffness)
    sag = -(plant.CY @ xe)[1]
    from ambopt.results import rotor_summary

    weight = rotor_summary(sysm).mass_kg * 9.80665
    assert sag == pytest.approx(weight / 2 / k_static, rel=1e-8)


def test_heteropolar_current_limit_is_per_coil_and_static_loads_wait_for_operation():
    """The amplifier limit bounds each coil's current I_b ± i_c, so the control current
    saturates at limit − I_b; the levitation runs under gravity alone unless
    ``transient.levitation.static_loads`` (reference § 9.1.1)."""
    from ambopt.analysis.transient import build_plant

    cfg = ambopt.load_config(ambopt.example_path("hemb_opt_base"))
    b = cfg.bearings[0]
    plant = build_plant(ambopt.build_system(cfg))
    assert plant.current_limit == pytest.approx(
        b.control.amplifier_current_limit_A - b.bias_current_A
    )
    # the constant input without the static loads is that of the same rotor unloaded
    bare = ambopt.load_config(ambopt.example_path("hemb_opt_base"), {"static_loads": []})
    ref = build_plant(ambopt.build_system(bare)).B[:, -1]
    assert np.abs(ref).max() > 0
    np.testing.assert_allclose(
        plant.without_static_loads().B[:, -1], ref, rtol=0, atol=1e-12 * np.abs(ref).max()
    )
    assert not np.allclose(plant.B[:, -1], ref)
    with pytest.raises(ambopt.ConfigError, match="bias_current_A"):
        ambopt.load_config(
            ambopt.example_path("hemb_opt_base"), {"bearings.0.bias_current_A": 15.0}
        )


def test_a_design_saturated_at_bias_fails_with_its_reason():
    """A homopolar design whose magnet alone drives every gap to the 2.3 T cap has no
    incremental inductance: the evaluation records that reason, not a ZeroDivisionError
    (seen in the homb_opt_3600 study)."""
    from ambopt.optimize.evaluate import Evaluator
    from ambopt.optimize.problem import load_problem

    prob, base = load_problem(ambopt.example_path("homb_opt_3600"))
    x = [0.02302, 3.236e-4, 0.02924, 0.008923, 1.727e-4, 0.003124, 74.78, 0.07657, 32.61, 0.401]
    e = Evaluator(prob, base)(x)
    assert e.status == "failed"
    assert "incremental inductance is 0 H" in e.reason and "bearings.AMB-A" in e.reason


def test_a_stopped_unbalance_transient_reports_null_not_zone_a():
    """An unbalance of 0.2 kg·m at 3600 rpm (28 kN) with no catchers closes an air gap: the
    summary says so and leaves the steady amplitude, its ratio and the ISO zone null
    (they had read 0.0 m and zone A)."""
    cfg = ambopt.load_config(
        ambopt.example_path("hemb_opt_base"),
        {"unbalances.0.amount_kg_m": 0.2, "transient.unbalance.duration_s": 0.05, "catchers": []},
    )
    st = T.unbalance_transient(ambopt.build_system(cfg))
    s = st.summary
    assert s["status"] != "ok"
    assert s["steady_amplitude_m"] is None and s["clearance_ratio"] is None
    assert s["zone"] is None and s["steady_state_reached"] is False
    assert s["max_displacement_m"] > 0


def test_static_equilibrium_converges_where_the_plain_iteration_crawls():
    """Table 10's design B (unipolar coils, 8 kN): the plain fixed-point iteration
    contracts by 0.79 per step and had not reached 1e-12 in its 60 steps, so the design
    was recorded as unconverged.  The Anderson-mixed solve converges, and its state is the
    fixed point that 400 plain steps reach (to 1e-12 of the state's largest entry; the
    plain steps' own error after 400 steps is 0.79^400 ≈ 1e-41 of the first), and it
    satisfies the nonlinear equilibrium A x + b + B u(x) = 0 row by row."""
    from dataclasses import replace

    sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))
    from reproduce import CH9_READINGS, TABLE10, evaluator

    ev = evaluator("hemb_opt_3600", {"conventions": CH9_READINGS["reference, Hiperco iron"][0]})

    cfg = ev.config([TABLE10["B"][v.name] for v in ev.problem.variables])
    plant = T.plant_for(ambopt.build_system(cfg), "fast")
    flags = T.Flags.of_model(cfg.transient.model)
    xe, ok = T.static_equilibrium(plant, flags, 3600.0)
    assert ok
    sp = T.Speed.rpm(3600.0)
    A = plant.A0 + sp.omega0 * plant.A1
    from ambopt.analysis.transient.equilibrium import _equilibrated_lstsq

    solve = _equilibrated_lstsq(A)
    fl = replace(flags, amplifier_limits=False)
    x = solve(-plant.B[:, -1])
    for _ in range(400):
        u, _ = T.py_inputs(plant, 0.0, x, fl, sp, dynamic=False)
        u[-1] = 0.0
        x = solve(-(plant.B[:, -1] + plant.B @ u))
    assert np.max(np.abs(xe - x)) <= 1e-12 * np.max(np.abs(x))  # measured 3.8e-15
    u, _ = T.py_inputs(plant, 0.0, xe, fl, sp, dynamic=False)
    res = A @ xe + plant.B @ u
    scale = np.abs(A).max(axis=1) * np.abs(xe).max() + np.abs(plant.B).max(axis=1)
    assert np.all(np.abs(res) <= 1e-12 * scale)  # measured 1.5e-18


def test_the_compiled_bh_curves_equal_the_actuator_models():
    """The B-H laws exist twice, as curve objects (the actuator models) and as table rows
    the kernels read (``h_of_b``): for every compiled curve kind, H and dH/dB agree at
    flux densities across the knee and deep into saturation to 1e-12 relative (the same
    formulas, evaluated in another order)."""
    from ambopt.actuators.bh import FroehlichBH, LinearBH, PiecewiseLinearBH
    from ambopt.analysis.transient import kernels as K
    from ambopt.analysis.transient.plant import _curve_row

    curves = [
        LinearBH(0.002),
        PiecewiseLinearBH(),
        PiecewiseLinearBH(0.016, 5.1064e-5, 2.0, 2.3, 4e-7 * np.pi),
        FroehlichBH(2.1, 80.0),
    ]
    bs = np.concatenate([np.linspace(0.0, 2.5, 251), [1.999999, 2.000001, 2.3, 2.8, 3.5]])
    for curve in curves:
        cpar = np.array([_curve_row(curve)])
        for b in bs:
            if b >= getattr(curve, "b_max", np.inf):
                continue
            h, dh = K.h_of_b(cpar, 0, float(b))
            assert h == pytest.approx(float(curve.h_of_b(b)), rel=1e-12, abs=1e-9), (curve, b)
            assert dh == pytest.approx(float(curve.dh_db(b)), rel=1e-12), (curve, b)


def _unbalance_summary(name, **over):
    cfg = ambopt.load_config(ambopt.example_path(name))
    over = {f"transient.unbalance.{k}": v for k, v in over.items()}
    return T.unbalance_transient(ambopt.build_system(ambopt.apply_overrides(cfg, over)))


def test_windowed_run_is_one_long_run():
    """The windows of `run_fast_until_steady` carry the ETD2 history across their
    boundaries: run to the end, they make one long run's trajectory to round-off
    (5e-19 m measured; a restart with an ETD1 step would leave 1.7e-9 m)."""
    cfg = ambopt.load_config(ambopt.example_path("homb_opt_base"))
    s = ambopt.build_system(cfg)
    plant = T.plant_for(s, "fast")
    fl = T.Flags.of_model("nonlinear")
    x0, _ = T.static_equilibrium(plant, fl, 3600.0)
    win, h = 0.05, 4e-5  # three revolutions, 1250 steps
    nodes = [b.node for b in cfg.bearings]
    sp = T.Speed.rpm(3600.0)
    one = T.run_fast(plant, x0, 6 * win, sp, fl, h, h, model="nonlinear")
    # decay rate 0 makes the tail bound infinite: every window runs
    win_run = T.run_fast_until_steady(plant, x0, 6 * win, sp, fl, h, h, win, nodes, 0.0, 1e-4,
                                      model="nonlinear")  # fmt: skip
    np.testing.assert_array_equal(win_run.time_s.size, one.time_s.size)
    np.testing.assert_allclose(win_run.time_s, one.time_s, rtol=0, atol=1e-15)
    scale = np.abs(one.displacement).max()
    np.testing.assert_allclose(win_run.displacement, one.displacement, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(win_run.current, one.current, rtol=0,
                               atol=1e-12 * np.abs(one.current).max())  # fmt: skip


@pytest.mark.parametrize("name", ["homb_opt_base", "hemb_opt_base"])
def test_stopping_at_steady_state_keeps_the_full_runs_results(name):
    """Stopped once the amplitude can move by less than 1e-4, the unbalance transient
    keeps the full run's steady amplitude within 1e-3 (measured 3.6e-5 and 8e-5; against
    a 3 s run, 3.6e-5 and 2e-10) and its peaks (from the start-up transient) within 1e-5
    (measured 1.5e-5 at most, on the voltage of the heteropolar design)."""
    full = _unbalance_summary(name, stop_at_steady_state=False).summary
    stop = _unbalance_summary(name).summary
    long = _unbalance_summary(name, duration_s=3.0).summary
    assert stop["steady_state_reached"] and full["steady_state_reached"]
    assert stop["duration_s"] <= full["duration_s"]
    a = stop["steady_amplitude_m"]
    assert a == pytest.approx(full["steady_amplitude_m"], rel=1e-3)
    assert a == pytest.approx(long["steady_amplitude_m"], rel=2e-4)  # 2x the stop tolerance
    for k in ("max_current_A", "max_voltage_V", "max_flux_density_T", "max_displacement_m"):
        assert stop[k] == pytest.approx(full[k], rel=2e-4), k


def test_harmonic_start_is_on_the_steady_orbit():
    """Started on the linear plant's steady orbit, the linear unbalance transient of
    homb_opt_base is periodic from t = 0: its first window's amplitude is the steady
    one within 1e-4 (4.3e-5 measured: the first step is ETD1), it stops after the three
    windows the stop needs, and its steady amplitude equals the full equilibrium-start
    run's within 1e-3 (issue 15; 6e-6 measured)."""
    full = _unbalance_summary("homb_opt_base", stop_at_steady_state=False).summary
    st = _unbalance_summary("homb_opt_base", start="harmonic")
    s = st.summary
    win = 3 * 60.0 / 3600.0  # steady_revolutions = 3
    assert s["duration_s"] == pytest.approx(3 * win, rel=1e-9)
    assert s["steady_amplitude_m"] == pytest.approx(full["steady_amplitude_m"], rel=1e-3)
    first = T.steady_amplitude(replace_time(st.result, win), 5, win)
    assert first == pytest.approx(s["steady_amplitude_per_bearing_m"][0], rel=1e-4)


def replace_time(res, t_end):
    """The part of a run up to t_end (a TransientResult cut at a recorded time)."""
    from dataclasses import replace

    k = int(np.searchsorted(res.time_s, t_end + 1e-12))
    return replace(res, time_s=res.time_s[:k], displacement=res.displacement[:, :, :k])


@pytest.mark.parametrize(
    ("name", "bearings_on", "support"),
    [("homb_rotor", True, False), ("heavy_rotor_hemb", True, False),
     ("heavy_rotor_hemb", True, True), ("homb_rotor", False, False)],
)  # fmt: skip
def test_reduced_plant_built_directly_equals_the_projection(name, bearings_on, support):
    """The plant built in the Rayleigh–Ritz coordinates (ΨᵀKΨ, rows of Ψ, no M⁻¹) is the
    Galerkin projection P A T of the full plant: every matrix agrees to round-off (1e-12
    of each matrix's largest entry asked, 2.6e-15 measured; the full plant's M⁻¹ products,
    which the projection cancels analytically, would allow up to cond(M) ε).  One case adds
    a flexible support (the § 5.3 eq. 101 pedestal of flexible_support.toml)."""
    sysm = _system(name, gravity_m_per_s2=9.80665)
    d = sysm.config.model_dump()
    d["analysis"]["reduction"]["auto"] = False  # every mode to the cap, as reduce_plant
    sysm = ambopt.build_system(type(sysm.config).model_validate(d))
    if support:
        d = sysm.config.model_dump()
        d["support"] = {"type": "flexible",
                        "diagonal": {"num": [1.0], "den": [10.0, 100.0, 7.2e7]}}  # fmt: skip
        sysm = ambopt.build_system(type(sysm.config).model_validate(d))
    f = sysm.config.transient.max_mode_frequency_hz
    ref = reduce_plant(build_plant(sysm, bearings_on=bearings_on), f)
    new = T.reduced_plant(sysm, f, bearings_on)
    assert new.n_states == ref.n_states and new.n_mech == ref.n_mech
    np.testing.assert_array_equal(new.amp_index, ref.amp_index)
    np.testing.assert_array_equal(new.rec_rows, ref.rec_rows)
    for field in ("A0", "A1", "B", "Bgyro", "CY", "DY", "static_input", "basis"):
        a, b = getattr(new, field), getattr(ref, field)
        if b.size == 0:
            assert a.shape == b.shape, field
            continue
        scale = max(np.abs(b).max(), 1e-300)
        assert np.abs(a - b).max() <= 1e-12 * scale, (field, np.abs(a - b).max() / scale)
    # the same initial state from a displacement (Ψᵀ M q with the sparse M)
    q = np.random.default_rng(0).standard_normal(sysm.n_dof)
    np.testing.assert_allclose(new.state_of_displacement(q), ref.state_of_displacement(q),
                               rtol=1e-12, atol=1e-14)  # fmt: skip


def test_a_basis_of_every_lateral_mode_is_an_exact_change_of_coordinates():
    """When every lateral mode is below the cap (the 6-element Friswell 5.9.1 rotor: 28
    lateral DOFs, all modes under 10 kHz) the basis is the modes alone, Ψᵀ M Ψ = I, and the
    reduction is a change of coordinates: ETD2 (the exponentials of hA and the input
    interpolation) is unchanged by a similarity, so 5000 steps of the unbalance transient
    on the reduced plant equal those on the full first-order plant (84 states, built
    without a basis) to round-off, both with the same discretization error: 1e-9 of the
    largest displacement asked (1.0e-10 measured), the growth of ε over 5000 steps of a
    norm-≈1 map.  Capped at 2 kHz (24 modes and the corrections) the two differ by
    1.5e-4."""
    sys.path.insert(0, str(Path(__file__).parent))
    from test_gyroscopic import friswell_591

    d = friswell_591().model_dump(mode="python", exclude_unset=True)
    d["unbalances"] = [{"name": "disk 1", "node": 3, "amount_kg_m": 1e-4}]
    d["operating"] = {"speed_rpm": 4000.0}
    d["transient"] = {"model": "linear", "method": "fast", "gravity_m_per_s2": 0.0}
    sysm = ambopt.build_system(ambopt.parse_config(d))
    red = T.reduced_plant(sysm, 1e4)
    assert red.n_mech == 28  # every lateral DOF: no static correction added
    parts = ModalParts.of(sysm, 1e4, T.force_dofs(sysm))
    Psi = red.basis
    np.testing.assert_array_equal(Psi[parts.lateral], parts.modes)  # the modes themselves
    np.testing.assert_allclose(Psi.T @ sysm.M.toarray() @ Psi, np.eye(28), atol=1e-12)
    full = build_plant(sysm)
    speed = T.Speed.rpm(4000.0)
    runs = [T.simulate(p, np.zeros(p.n_states), 0.5, speed, model="linear", method="fast",
                       dt=1e-4, record_dt=1e-4) for p in (red, full)]  # fmt: skip
    a, b = (r.displacement for r in runs)
    assert a.shape == b.shape and np.abs(b).max() > 1e-6
    assert np.abs(a - b).max() <= 1e-9 * np.abs(b).max()
