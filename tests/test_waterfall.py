"""Waterfall diagram (issue 5): the spectrum scaling on synthetic signals and the 1X ridge
of a slow linear run-up against the harmonic unbalance response."""

from __future__ import annotations

import numpy as np
import pytest

import ambopt
from ambopt.analysis import transient as T
from ambopt.analysis.frequency_response import HarmonicSolver
from ambopt.analysis.harmonic import _respond
from ambopt.analysis.transient import build_plant, reduce_plant
from ambopt.analysis.waterfall import waterfall
from ambopt.system.closed_loop import build_closed_loop

HANN_ENBW = 1.5  # equivalent noise bandwidth of the Hann window, bins


def _band_amplitude(freqs, spectrum, f0, half_width_hz):
    """Amplitude of a (possibly drifting) sinusoid from the power in a band around f0:
    with the 2/Σw scaling, Σ A_k² over the band equals a² · ENBW."""
    sel = np.abs(freqs - f0) <= half_width_hz
    return float(np.sqrt(np.sum(spectrum[sel] ** 2) / HANN_ENBW))


def test_bin_centred_sinusoids_show_their_amplitude_and_speed_labels():
    """Two sinusoids on bin frequencies: the peaks equal their amplitudes (to round-off),
    the mean is removed, and each spectrum carries the mean speed of its window."""
    dt, n_spec, n = 1e-4, 8, 1000  # windows of 0.1 s: 10 Hz bins
    t = np.arange(n_spec * n) * dt
    sig = 3e-6 + 2e-5 * np.cos(2 * np.pi * 50 * t + 0.3) + 5e-6 * np.sin(2 * np.pi * 120 * t)
    speed = np.linspace(100.0, 900.0, t.size)  # rad/s
    wf = waterfall(t, sig, speed, n_spec)
    k50 = int(np.argmin(np.abs(wf.frequency_hz - 50)))
    k120 = int(np.argmin(np.abs(wf.frequency_hz - 120)))
    np.testing.assert_allclose(wf.amplitude_m[:, k50], 2e-5, rtol=1e-3)
    np.testing.assert_allclose(wf.amplitude_m[:, k120], 5e-6, rtol=1e-3)
    assert np.all(wf.amplitude_m[:, 0] < 1e-3 * 3e-6)  # the offset is removed (leakage only)
    expected = [speed[k * n : (k + 1) * n].mean() * 30 / np.pi for k in range(n_spec)]
    np.testing.assert_allclose(wf.speed_rpm, expected, rtol=1e-12)
    # off-bin sinusoid: the band power still returns its amplitude (Hann scalloping aside)
    wf2 = waterfall(t, 1e-5 * np.cos(2 * np.pi * 55 * t), speed, n_spec)
    for row in wf2.amplitude_m:
        assert _band_amplitude(wf2.frequency_hz, row, 55.0, 40.0) == pytest.approx(1e-5, rel=2e-3)


def test_too_short_windows_are_refused():
    t = np.arange(40) * 1e-3
    with pytest.raises(ValueError, match="run_up"):
        waterfall(t, np.sin(t), np.ones_like(t), 10)


def test_slow_run_up_ridge_follows_the_harmonic_unbalance_response():
    """HOMB, linear model, 2000 → 6000 rpm in 1.2 s (no gravity): each spectrum has its
    ridge at 1X, and the ridge amplitude (band power) equals the harmonic response at the
    window's mean speed within 3 % (the ramp is quasi-static: the slowest closed-loop
    mode decays in 28 ms, a window lasts 60 ms and changes the speed by 4 %; the
    amplitude's variation over a window biases the band power by < 0.1 %)."""
    cfg = ambopt.load_config(ambopt.example_path("homb_rotor"))
    d = cfg.model_dump()
    d["transient"] = {**d["transient"], "gravity_m_per_s2": 0.0, "model": "linear"}
    sysm = ambopt.build_system(type(cfg).model_validate(d))
    cl = build_closed_loop(sysm)
    red = reduce_plant(build_plant(sysm, closed_loop=cl), 1e4)
    node = sysm.config.bearings[0].node
    res = T.run_fast(red, np.zeros(red.n_states), 1.2, T.Speed.ramp(2000, 6000, 1.2),
                     T.Flags.of_model("linear"), 2e-5, 1e-4)  # fmt: skip
    assert res.status == "ok"
    wf = waterfall(res.time_s, res.node(node)[0], res.speed_rad_s, 20)
    df = wf.frequency_hz[1]
    errs = []
    for row, rpm in zip(wf.amplitude_m[3:], wf.speed_rpm[3:], strict=True):  # start transient
        f1 = rpm / 60
        assert abs(wf.frequency_hz[np.argmax(row)] - f1) <= df
        h = HarmonicSolver(sysm, cl)
        harmonic = abs(_respond(h, sysm, rpm, np.array([6 * (node - 1) + 1]))[0])
        errs.append(_band_amplitude(wf.frequency_hz, row, f1, 4 * df) / harmonic - 1)
    assert np.max(np.abs(errs)) < 0.03, errs
