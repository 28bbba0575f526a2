"""Fast against reference transient path on the HOMB example (issue 5).

A levitation of 50 ms (from −2.5e-4 m, nonlinear model) and an unbalance transient at
3600 rpm from the static equilibrium to steady state, each with the fast path (reduced
plant, compiled ETD2, compile time excluded by a warm-up run) and the reference path
(full plant, Radau).  Prints both wall times, their ratio and the differences in the
results.  The fast path uses the example's steps (``transient.time_step_s`` for the
levitation, ``transient.unbalance.time_step_s`` for the unbalance run).
Usage: ``python benchmarks/transient.py [--model linear|nonlinear] [--levitation-s T]``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import ambopt
from ambopt.analysis import transient as T
from ambopt.analysis.transient import build_plant, reduced_plant


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--model", default="nonlinear", choices=["linear", "nonlinear"])
    ap.add_argument("--levitation-s", type=float, default=0.05)
    args = ap.parse_args()
    cfg = ambopt.load_config(ambopt.example_path("homb_rotor"))
    system = ambopt.build_system(cfg)
    dt_lev = cfg.transient.time_step_s
    dt_unb = cfg.transient.unbalance.time_step_s or dt_lev
    full = build_plant(system)
    t0 = time.perf_counter()
    red = reduced_plant(system, 1e4)  # built in the reduced coordinates, as the fast path
    t_red = time.perf_counter() - t0
    print(f"plant: {full.n_states} states, reduced {red.n_states} (built in {t_red * 1e3:.1f} ms)")
    fl = T.Flags.of_model(args.model)
    rpm = 3600.0
    xe_r, _ = T.static_equilibrium(red, fl, rpm)
    xe_f, _ = T.static_equilibrium(full, fl, rpm)
    t_unb = T.settle_time(red, rpm) + 10 * 60 / rpm
    runs = {
        "levitation": (
            (T.rigid_offset_state(red, 0, -2.5e-4), T.rigid_offset_state(full, 0, -2.5e-4)),
            args.levitation_s,
            T.Speed.rpm(0),
            dt_lev,
        ),
        "unbalance": ((xe_r, xe_f), t_unb, T.Speed.rpm(rpm), dt_unb),
    }
    T.run_fast(red, runs["levitation"][0][0], 1e-3, T.Speed.rpm(0), fl, 1e-5, 5e-5)  # compile
    total_fast = total_ref = 0.0
    for name, ((xr, xf), t_end, sp, dt) in runs.items():
        t0 = time.perf_counter()
        rf = T.run_fast(red, xr, t_end, sp, fl, dt, 5e-5)
        tf = time.perf_counter() - t0
        t0 = time.perf_counter()
        rr = T.run_reference(full, xf, t_end, sp, fl, 5e-5)
        tr = time.perf_counter() - t0
        total_fast += tf
        total_ref += tr
        n = min(rf.time_s.size, rr.time_s.size)
        dz = max(np.abs(rf.node(k)[:, :n] - rr.node(k)[:, :n]).max() for k in (5, 19))
        scale = max(np.abs(rr.node(k)).max() for k in (5, 19))
        di = np.abs(rf.current[:, :n] - rr.current[:, :n]).max()
        print(
            f"{name:10s} {t_end * 1e3:7.1f} ms simulated (fast step {dt * 1e6:.0f} us): "
            f"fast {tf:7.3f} s, reference {tr:8.2f} s "
            f"({rr.n_steps} RHS), ratio {tr / tf:7.0f}; status {rf.status}/{rr.status}; "
            f"max |Δ disp| {dz:.3g} m ({dz / scale:.2e} of peak), max |Δ i| {di:.3g} A, "
            f"peak i {np.abs(rf.current).max():.4g}/{np.abs(rr.current).max():.4g} A"
        )
        if name == "unbalance":
            af = T.steady_amplitude(rf, 5, 5 * 60 / rpm)
            ar = T.steady_amplitude(rr, 5, 5 * 60 / rpm)
            print(f"           steady amplitude node 5: fast {af:.5g} m, reference {ar:.5g} m "
                  f"({af / ar - 1:+.2e})")  # fmt: skip
    print(f"both runs: fast {total_fast:.3f} s, reference {total_ref:.1f} s, "
          f"ratio {total_ref / total_fast:.0f}")  # fmt: skip


if __name__ == "__main__":
    main()
