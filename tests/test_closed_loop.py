"""Closed loop: block realizations, hand-derived poles, python-control oracle for the
sensitivity and open-loop functions, unbalance peaks against Campbell crossings."""

from __future__ import annotations

import control
import numpy as np
import pytest
from conftest import STEEL
from scipy.optimize import brentq

import ambopt
from ambopt.analysis.harmonic import unbalance_response
from ambopt.analysis.sensitivity import sensitivity
from ambopt.electronics import (
    TransferFunction,
    actuator_low_pass,
    amplifier,
    amplifier_loop_gains,
    lead_lag,
    low_pass,
    notch,
    pd_controller,
    sensor,
)
from ambopt.standards import api617_required_separation_margin, iso14839_3_zone
from ambopt.system.closed_loop import build_closed_loop, channel_chain

BLOCKS = {
    "sensor": sensor(1181.0, 1e-5),
    "pd": pd_controller(20.0, 0.02, 1e-5, 1e-5, 2),
    "lead": lead_lag(3.0, 200.0, 2000.0),
    "lag": lead_lag(1.0, 1.2, 1.0),
    "notch": notch(377.0, 0.05),
    "butterworth4": low_pass(2 * np.pi * 2000, 4),
    "repeated3": low_pass(1e4, 3, "repeated"),
    "amplifier": amplifier(1.5623, 6032.8),
    "actuator": actuator_low_pass(2e4, 0.7),
    "rational": TransferFunction.of([1.0, 0.5, 3.0, 2.0], [2.0, 3.0, 5.0, 7.0, 11.0]),
    "chain": sensor(8009.6, 1.5924e-6)
    * pd_controller(0.1368, 1.3712e-5, 1e-5, 1e-5)
    * amplifier(1.5623, 6032.8),
}


@pytest.mark.parametrize("name", sorted(BLOCKS))
def test_block_realization_reproduces_transfer_function(name):
    tf = BLOCKS[name]
    ss = tf.realize()
    s = 1j * np.geomspace(1e-2, 1e7, 400)
    np.testing.assert_allclose(ss.freqresp(s), tf(s), rtol=1e-9)
    assert ss.n == len(tf.den) - 1


def test_amplifier_loop_gains_give_eq43():
    L, R, gdc, wbd = 2e-3, 0.5, 1.56, 6032.8
    k, g = amplifier_loop_gains(gdc, wbd, L, R)
    s = 1j * np.geomspace(1, 1e6, 50)
    np.testing.assert_allclose(k / (L * s + R + k * g), amplifier(gdc, wbd)(s), rtol=1e-12)


def test_improper_and_bad_transfer_functions_rejected():
    with pytest.raises(ValueError, match="improper"):
        TransferFunction.of([1.0, 0.0, 0.0], [1.0, 1.0])
    with pytest.raises(ValueError):
        ambopt.parse_config(
            {
                "name": "x",
                "materials": {"s": STEEL},
                "magnetic_materials": {"fe": {"model": "linear", "permeability_H_per_m": 0.002}},
                "rotor": {
                    "sections": [
                        {"length_m": 1.0, "outer_diameter_m": 0.1, "material": "s", "n_elements": 2}
                    ]
                },
                "bearings": [
                    {
                        "type": "heteropolar",
                        "name": "a",
                        "node": 2,
                        "turns": 500,
                        "bias_current_A": 1.0,
                        "air_gap_m": 5e-4,
                        "gap_area_m2": 0.01,
                        "stator_path_m": 0.2,
                        "rotor_path_m": 0.25,
                        "stator_material": "fe",
                        "rotor_material": "fe",
                        "control": {
                            "model": "loop",
                            "sensor_gain_V_per_m": 1e3,
                            "proportional": 1.0,
                            "derivative_s": 1e-3,
                            "amplifier_gain_A_per_V": 1.0,
                            "amplifier_bandwidth_rad_per_s": 1e4,
                        },
                    }
                ],
            }
        )


LOOP = {
    "model": "loop",
    "sensor_gain_V_per_m": 8000.0,
    "sensor_time_constant_s": 1.5924e-6,
    "proportional": 0.1368,
    "derivative_s": 1.3712e-5,
    "proportional_time_constant_s": 1e-5,
    "derivative_time_constant_s": 1e-5,
    "filters": [
        {"type": "lead_lag", "gain": 1.0, "zero_rad_per_s": 300.0, "pole_rad_per_s": 3000.0},
        {"type": "notch", "center_rad_per_s": 8000.0, "damping": 0.1},
    ],
    "amplifier_gain_A_per_V": 1.5623,
    "amplifier_bandwidth_rad_per_s": 6032.8,
}


def rigid_rotor_one_amb():
    """A stiff uniform rotor (E × 1e6) with one Table-3 AMB at its centre of mass: the
    centre node's y and z see the plant 1/(M s² − k_d), tilt does not reach it."""
    stiff = dict(STEEL, youngs_modulus_Pa=2.1e17)
    return ambopt.parse_config(
        {
            "name": "rigid",
            "materials": {"s": stiff},
            "magnetic_materials": {"fe": {"model": "linear", "permeability_H_per_m": 0.002}},
            "rotor": {
                "sections": [
                    {"length_m": 0.4, "outer_diameter_m": 0.1, "material": "s", "n_elements": 4}
                ]
            },
            "bearings": [
                {
                    "type": "heteropolar",
                    "layout": "c_core",
                    "name": "amb",
                    "node": 3,
                    "turns": 500,
                    "bias_current_A": 1.0,
                    "air_gap_m": 5e-4,
                    "gap_area_m2": 0.01,
                    "stator_path_m": 0.2,
                    "rotor_path_m": 0.25,
                    "stator_material": "fe",
                    "rotor_material": "fe",
                    "control": LOOP,
                }
            ],
        }
    )


def _loop_tf(cfg):
    sen, ctl, amp, _ = channel_chain(cfg.bearings[0].control)
    return sen * ctl * amp


def test_rigid_mass_poles_are_roots_of_characteristic_polynomial():
    cfg = rigid_rotor_one_amb()
    system = ambopt.build_system(cfg)
    act = system.bearings[0].actuator
    m = system.rotor.mass
    kd, ki = -act.position_stiffness, act.current_stiffness
    G = _loop_tf(cfg)
    # (m s² − k_d) den_G + K_i num_G = 0
    char = np.polyadd(np.polymul([m, 0.0, -kd], G.den), ki * np.asarray(G.num))
    roots = np.roots(char)
    cl = build_closed_loop(system)
    eig = np.linalg.eigvals(cl.A(0.0))
    for r in roots:
        d = np.min(np.abs(eig - r))
        # np.roots of this degree-10 polynomial (coefficients over ~40 decades, a triple
        # pole at 1e5 rad/s) is itself good to about 1e-6; measured worst 1.3e-6
        assert d <= 1e-5 * abs(r), (r, d)
    assert np.all(roots.real < 0)  # the loop is stable


def test_sensitivity_and_open_loop_against_python_control():
    cfg = rigid_rotor_one_amb()
    system = ambopt.build_system(cfg)
    act = system.bearings[0].actuator
    m = system.rotor.mass
    kd, ki = -act.position_stiffness, act.current_stiffness
    G = _loop_tf(cfg)
    plant = control.tf([ki], [m, 0.0, -kd])
    Lc = plant * control.tf(list(G.num), list(G.den))
    S = control.feedback(1, Lc)
    cl = build_closed_loop(system)
    res = sensitivity(cl, 0.0, 1.0, 3000.0, 300)
    w = 2 * np.pi * res.axes[0].frequencies_hz
    ref = S(1j * w)
    for ax in res.axes:  # y and z alike
        np.testing.assert_allclose(ax.values, ref, rtol=1e-6)
        np.testing.assert_allclose(ax.open_loop, Lc(1j * w), rtol=1e-5)
    peak_ref = float(np.max(np.abs(S(1j * np.geomspace(2 * np.pi, 2 * np.pi * 3000, 20000)))))
    assert res.peak == pytest.approx(peak_ref, rel=1e-4)
    assert res.axes[0].zone == iso14839_3_zone(res.peak)


def test_zones_and_api617_margins():
    assert [iso14839_3_zone(v) for v in (2.9, 3.0, 3.9, 4.0, 4.99, 5.0, 40)] == list("ABBCCDD")
    assert api617_required_separation_margin(2.0, True) == 0.0
    assert api617_required_separation_margin(5.5, True) == pytest.approx(17 * (1 - 1 / 4))
    assert api617_required_separation_margin(5.5, False) == pytest.approx(10 + 17 * 0.75)


def test_unbalance_peak_at_the_synchronous_crossing():
    """HOMB example: the lightly damped forward bending mode's unbalance peak sits where
    its damped natural frequency crosses 1X on the Campbell diagram."""
    cfg = ambopt.load_config(ambopt.example_path("homb_rotor"))
    system = ambopt.build_system(cfg)
    cl = build_closed_loop(system)
    unb = unbalance_response(system, np.linspace(20000, 36000, 161), [12], cl)
    peaks = [c for c in unb.critical_speeds if c.node == 12]
    assert len(peaks) == 1
    nc = peaks[0].speed_rpm

    def gap(rpm):
        m = ambopt.modal_analysis(system, rpm, n_modes=10, closed_loop=cl)
        fw = [
            f
            for f, w, k in zip(m.damped_natural_frequencies_hz, m.whirl, m.kinds, strict=True)
            if w == "forward" and k == "lateral" and 300 < f < 700
        ]
        return fw[0] - rpm / 60.0

    crossing = brentq(gap, 20000, 36000, xtol=1e-3)
    assert nc == pytest.approx(crossing, rel=2e-3)
    af = peaks[0].amplification_factor
    m = ambopt.modal_analysis(system, crossing, n_modes=10, closed_loop=cl)
    i = int(np.argmin(np.abs(m.damped_natural_frequencies_hz - crossing / 60)))
    assert af == pytest.approx(1 / (2 * m.damping_ratios[i]), rel=0.1)  # AF ≈ 1/(2ζ)


def test_examples_closed_loop_sections():
    res = ambopt.analyze(ambopt.load_config(ambopt.example_path("homb_rotor"))).to_dict()
    assert res["modal"]["closed_loop"] is True and res["modal"]["stable"] is True
    u = res["unbalance_response"]
    assert u["critical_speeds_rpm"] and u["peak_amplitude_m"] > 0
    s = res["sensitivity"]
    assert len(s["axes"]) == 4 and s["zone"] in "ABCD" and s["peak"] >= 1.0
    assert s["peak_db"] == pytest.approx(20 * np.log10(s["peak"]))
