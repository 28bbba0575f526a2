"""Modal solver timings, side by side in one run: dense LAPACK against sparse ARPACK
shift-invert for the HOMB rotor at several mesh sizes, and a full Campbell sweep.

Run: .venv/bin/python benchmarks/modal.py
"""

from __future__ import annotations

import time

import numpy as np

import ambopt
from ambopt.analysis.modal import complex_modes


def _best(f, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main() -> None:
    base = ambopt.load_config(ambopt.example_path("homb_rotor"))
    print(
        f"{'elements':>8} {'dof':>6} {'build s':>9} {'dense s':>9} {'sparse s':>9} "
        f"{'dense/sparse':>12} {'max rel diff':>12}"
    )
    for factor in (1, 3, 6, 12):
        over = {f"rotor.sections.{i}.n_elements": n * factor for i, n in enumerate((1, 20, 1))}
        over |= {
            "bearings.0.node": 4 * factor + 1,
            "bearings.1.node": 18 * factor + 1,
            "sensors.0.node": 4 * factor + 1,
            "sensors.1.node": 18 * factor + 1,
        }
        cfg = ambopt.apply_overrides(base, over)
        t_build, sys_ = _best(lambda cfg=cfg: ambopt.build_system(cfg))
        om = 3600 * np.pi / 30
        args = (sys_.M, sys_.C, sys_.G, sys_.K, om)
        t_dense, d = _best(lambda args=args: complex_modes(*args), repeat=1 if factor > 6 else 3)
        t_sparse, s = _best(lambda args=args: complex_modes(*args, n_modes=8, dense_limit=0))
        ld = d.eigenvalues[np.abs(d.eigenvalues) > 1.0][:8]
        ls = s.eigenvalues[np.abs(s.eigenvalues) > 1.0][:8]
        diff = float(np.max(np.abs(ls / ld - 1)))
        print(
            f"{22 * factor:8d} {sys_.n_dof:6d} {t_build:9.4f} {t_dense:9.4f} {t_sparse:9.4f} "
            f"{t_dense / t_sparse:12.1f} {diff:12.2e}"
        )
    sys_ = ambopt.build_system(base)
    t_c, c = _best(lambda: ambopt.campbell(sys_), repeat=1)
    print(
        f"Campbell of homb_rotor: {c.speeds_rpm.size} speeds x {c.n_branches} branches "
        f"in {t_c:.2f} s"
    )


if __name__ == "__main__":
    main()
