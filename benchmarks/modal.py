"""The eigen paths' cost model, measured: dense LAPACK against sparse ARPACK shift-invert.

For the Friswell 5.9.1 rotor refined to 6 … 192 elements (84 … 2316 states) and for
k = 24, 36 and 48 eigenvalues, the dense and the sparse solves are timed side by side with
one BLAS thread (best of three), beside what ``analysis.modal``'s cost model
(``dense_cost``, which splits the decoupled lateral, axial and torsional DOFs, and
``SPARSE_COST_S``) predicts and the path ``eigen_path`` takes.  The
model's constants come from this table; rerun it on another machine to see whether the
choice still holds there.  Last, a 51-speed Campbell diagram at each size.

Run: .venv/bin/python benchmarks/modal.py [--sizes 6 12 24 48 96 192]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import ambopt
from ambopt.analysis.modal import SPARSE_COST_S, complex_modes, dense_cost, eigen_path
from ambopt.threads import one_blas_thread

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_gyroscopic import friswell_refined  # the rotor of the validation test


def _best(f, repeat=3):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        best = min(best, time.perf_counter() - t0)
    return best, out


def friswell(ne: int):
    """The Friswell 5.9.1 rotor in ``ne`` elements (a multiple of 6), as a System."""
    return ambopt.build_system(friswell_refined(ne))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[6, 12, 24, 48, 96, 192])
    args = ap.parse_args()
    om = 4000 * np.pi / 30
    print(f"{'elements':>8} {'states':>6} {'k':>3} {'dense s':>9} {'(model)':>8} "
          f"{'sparse s':>9} {'(model)':>8} {'auto':>6} {'faster':>6}")  # fmt: skip
    with one_blas_thread():
        for ne in args.sizes:
            s = friswell(ne)
            N = 2 * s.n_dof
            mats = (s.M, s.C, s.G, s.K, om)
            t_d, _ = _best(lambda m=mats: complex_modes(*m), 1 if N > 1200 else 3)
            for k in (24, 36, 48):
                n_modes = (k - 12) // 2
                t_s, _ = _best(lambda m=mats, q=n_modes: complex_modes(*m, q, "sparse", 1e-3))
                pd = dense_cost(s.n_dof, (s.M, s.C + om * s.G, s.K))
                ps = SPARSE_COST_S[0] + SPARSE_COST_S[1] * k * N
                choice = eigen_path(N, k, dense_s=pd)
                faster = "dense" if t_d < t_s else "sparse"
                print(f"{ne:8d} {N:6d} {k:3d} {t_d:9.4f} {pd:8.4f} {t_s:9.4f} {ps:8.4f} "
                      f"{choice:>6} {faster:>6}")  # fmt: skip
        for ne in args.sizes:
            s = friswell(ne)
            t_c, c = _best(lambda s=s: ambopt.campbell(s, np.linspace(0, 10000, 51), 12), 1)
            print(f"Campbell, {ne} elements: 51 speeds x {c.n_branches} branches in {t_c:.2f} s")


if __name__ == "__main__":
    main()
