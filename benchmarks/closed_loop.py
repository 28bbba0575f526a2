"""Closed-loop analysis timings for the HOMB example, side by side in one run.

Prints the time of each step, and the ratio of the sensitivity sweep done with one
linear solve per frequency for all channels (what ambopt does) against one solve per
frequency and channel.

Run: .venv/bin/python benchmarks/closed_loop.py
"""

from __future__ import annotations

import time

import numpy as np

import ambopt
from ambopt.analysis.harmonic import unbalance_response
from ambopt.analysis.sensitivity import sensitivity
from ambopt.system.closed_loop import build_closed_loop


def _t(f):
    t0 = time.perf_counter()
    out = f()
    return time.perf_counter() - t0, out


def main() -> None:
    cfg = ambopt.load_config(ambopt.example_path("homb_rotor"))
    t_sys, system = _t(lambda: ambopt.build_system(cfg))
    t_cl, cl = _t(lambda: build_closed_loop(system))
    om = 3600 * np.pi / 30
    t_eig, _ = _t(lambda: np.linalg.eigvals(cl.A(om)))
    t_modal, _ = _t(lambda: ambopt.modal_analysis(system, closed_loop=cl))
    t_unb, unb = _t(lambda: unbalance_response(system, closed_loop=cl))
    t_sens, _ = _t(lambda: sensitivity(cl, 3600.0, 1.0, 2000.0, 400))

    def per_channel():
        A = cl.A(om)
        C, De, _ = cl.output("c")
        eye = np.eye(cl.n_states)
        for f in np.geomspace(1.0, 2000.0, 400):
            for a in range(len(cl.channels)):
                x = np.linalg.solve(2j * np.pi * f * eye - A, cl.Be[:, a])
                _ = C[a] @ x + De[a, a]

    t_naive, _ = _t(per_channel)
    print(f"states {cl.n_states} ({cl.n_dof} DOF, {cl.n_electronics} electronics)")
    print(f"build system {t_sys:.3f} s, closed loop {t_cl:.3f} s, eigenvalues {t_eig:.3f} s")
    print(f"closed-loop modal analysis {t_modal:.3f} s")
    print(f"unbalance response, {unb.speeds_rpm.size} speeds with peak refinement: {t_unb:.2f} s")
    print(
        f"sensitivity, 4 channels x 400 frequencies: {t_sens:.2f} s "
        f"(one solve per frequency and channel: {t_naive:.2f} s, ratio {t_naive / t_sens:.1f})"
    )


if __name__ == "__main__":
    main()
