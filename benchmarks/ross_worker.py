"""ROSS side of ``ross_compare.py``: times one analysis of Friswell et al. Example 5.9.1 in
ROSS (``ross-rotordynamics``), inside ROSS's own virtual environment.

The rotor (Friswell, Penny, Garvey & Lees, *Dynamics of Rotating Machines*, 2010,
Example 5.9.1, as in ROSS's documentation ``example_05_09_01``): a 1.5 m, 50 mm steel
shaft (ρ = 7810 kg/m³, E = 211 GPa, G = 81.2 GPa) in ``n`` equal Timoshenko elements
(``ShaftElement`` defaults: shear effects, rotary inertia and gyroscopic terms, Cowper's
shear coefficient), disks of 280 mm and 350 mm by 70 mm on a 50 mm bore at 0.5 m and
1.0 m (``DiskElement.from_geometry``), isotropic 1 MN/m bearings without damping at the
ends, and an unbalance of 1e-4 kg·m at phase 0 at the first disk.  Nodes are 0-based.

Analyses (``ANALYSES``):

* ``build``: ``Rotor(shaft, disks, bearings)`` from elements made beforehand;
* ``modal``: ``run_modal(4000 rpm, num_modes=24)``: ROSS lists ``num_modes // 2``
  frequencies, so 24 gives the first 12 modes;
* ``campbell``: ``run_campbell(51 speeds 0-10 000 rpm, frequencies=12)``;
* ``unbalance``: ``run_unbalance_response(disk node, 1e-4, 0, 500 speeds 10-10 000 rpm)``;
* ``time_lsim``, ``time_newmark``, ``time_newmark_modal``: ``run_time_response`` at
  4000 rpm over 5000 steps of 1e-4 s under the rotating unbalance force
  (``unbalance_force_over_time``), with the default method (``scipy.signal.lsim`` of the
  full state space), ``method="newmark"``, and ``method="newmark"`` with
  ``model_reduction={"num_modes": 48}`` (pseudo-modal).

Every repetition runs on a freshly built ``Rotor`` (built outside the timing):
``Rotor.run_modal`` and ``Rotor._run_freq_response`` are ``lru_cache``-d per rotor, so a
second call on the same object would time a cache look-up.  Before the timed runs one
untimed small run (6 elements, few speeds or steps) of the same analysis compiles ROSS's
numba kernels (``run_modal`` compiles its orbit code, ``newmark`` its Newton loop; a few
seconds each per process).  Timings are ``time.perf_counter`` around the analysis call,
without the import and the interpreter start.

Usage (in the ROSS environment, with one BLAS thread set by the caller)::

    python ross_worker.py ELEMENTS ANALYSIS REPEAT [--max-seconds S] [--interleave] [--burst K]

prints one JSON line on stdout (the last line: ROSS prints a REFPROP warning when it is
imported): the timings, their median and a few result numbers.  With ``--interleave`` the
worker first prints a ``ready`` line, then waits for a line on stdin before each
repetition (``run``, or ``run K`` for a burst of K back-to-back calls whose median is the
repetition's time; ``stop`` or the end of input finishes early) and prints one JSON line
per repetition, then the summary line; ``ross_compare.py`` uses this to alternate the
tools without importing ROSS again for every repetition.
"""

from __future__ import annotations

import argparse
import contextlib
import gc
import json
import math
import statistics
import sys
import time
from collections.abc import Callable
from typing import Any, TextIO

import numpy as np
from numpy.typing import NDArray

LENGTH_M = 1.5
SHAFT_DIAMETER_M = 0.05
BEARING_STIFFNESS_N_PER_M = 1e6
UNBALANCE_KG_M = 1e-4
UNBALANCE_PHASE_RAD = 0.0
SPEED_RPM = 4000.0
N_MODES = 12
CAMPBELL_RPM = np.linspace(0.0, 10000.0, 51)
RESPONSE_RPM = np.linspace(10.0, 10000.0, 500)
TIME_STEP_S = 1e-4
N_STEPS = 5000
MODAL_REDUCTION_MODES = 48
# run_unbalance_response keeps three complex (ndof, ndof, n_speeds) arrays (receptance,
# mobility, accelerance) in an lru cache: refuse a run that needs more than this share
# of the memory available
MEMORY_SHARE = 0.5

RPM = math.pi / 30.0

ANALYSES = (
    "build",
    "modal",
    "campbell",
    "unbalance",
    "time_lsim",
    "time_newmark",
    "time_newmark_modal",
)


def disk_nodes(n_elements: int) -> tuple[int, int]:
    """0-based nodes of the two disks (at 0.5 m and 1.0 m).

    Parameters
    ----------
    n_elements : int
        Number of shaft elements, a multiple of 6.

    Returns
    -------
    tuple of int
        The nodes of the 280 mm and the 350 mm disk.
    """
    k = n_elements // 6
    return 2 * k, 4 * k


def elements(rs: Any, n_elements: int) -> tuple[list, list, list]:
    """The shaft, disk and bearing elements of the rotor.

    Parameters
    ----------
    rs : module
        The ``ross`` package.
    n_elements : int
        Number of shaft elements, a multiple of 6.

    Returns
    -------
    tuple of list
        Shaft elements, disk elements, bearing elements.
    """
    steel = rs.Material("steel", E=211e9, G_s=81.2e9, rho=7810)
    L = LENGTH_M / n_elements
    shaft = [
        rs.ShaftElement(
            L=L, idl=0.0, odl=SHAFT_DIAMETER_M, material=steel, shear_effects=True,
            rotary_inertia=True, gyroscopic=True,
        )
        for _ in range(n_elements)
    ]  # fmt: skip
    n1, n2 = disk_nodes(n_elements)
    disks = [
        rs.DiskElement.from_geometry(
            n=n1, material=steel, width=0.07, i_d=SHAFT_DIAMETER_M, o_d=0.28
        ),
        rs.DiskElement.from_geometry(
            n=n2, material=steel, width=0.07, i_d=SHAFT_DIAMETER_M, o_d=0.35
        ),
    ]
    k = BEARING_STIFFNESS_N_PER_M
    bearings = [rs.BearingElement(n=n, kxx=k, kyy=k, cxx=0) for n in (0, n_elements)]
    return shaft, disks, bearings


def semi_major(x: NDArray, y: NDArray) -> NDArray:
    """Semi-major axis of the elliptic orbits of complex amplitudes (x, y).

    Parameters
    ----------
    x, y : ndarray
        Complex amplitudes of the two lateral directions, same shape.

    Returns
    -------
    ndarray
        The semi-major axes, same shape.
    """
    ax, ay = np.abs(x) ** 2, np.abs(y) ** 2
    q = np.sqrt((ax - ay) ** 2 + 4 * np.real(x * np.conj(y)) ** 2)
    return np.sqrt(np.clip((ax + ay + q) / 2, 0, None))


def available_memory_bytes() -> float:
    """``MemAvailable`` of /proc/meminfo, bytes (inf where there is none).

    Returns
    -------
    float
        The memory available to a new process.
    """
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return float(line.split()[1]) * 1024.0
    except OSError:
        pass
    return math.inf


class Case:
    """One analysis of one mesh: builds rotors and runs the analysis.

    Parameters
    ----------
    rs : module
        The ``ross`` package.
    n_elements : int
        Number of shaft elements.
    analysis : str
        One of ``ANALYSES``.
    small : bool
        A warm-up case: a few speeds or steps instead of the full grid.
    """

    def __init__(self, rs: Any, n_elements: int, analysis: str, small: bool = False) -> None:
        self.rs = rs
        self.n_elements = n_elements
        self.analysis = analysis
        self.parts = elements(rs, n_elements)
        self.campbell_rpm = CAMPBELL_RPM[[0, 20, 50]] if small else CAMPBELL_RPM
        self.response_rpm = RESPONSE_RPM[::100] if small else RESPONSE_RPM
        self.n_steps = 50 if small else N_STEPS

    def rotor(self) -> Any:
        """A new ``Rotor`` of the case's elements (ROSS copies the shaft elements)."""
        return self.rs.Rotor(*self.parts)

    def skip_reason(self) -> str | None:
        """Why the case cannot run on this machine (None: it can).

        Returns
        -------
        str or None
            The reason, for an unbalance response too large for the memory.
        """
        if self.analysis != "unbalance":
            return None
        ndof = 6 * (self.n_elements + 1)
        need = 3 * ndof**2 * self.response_rpm.size * 16.0
        avail = available_memory_bytes()
        if need > MEMORY_SHARE * avail:
            return (
                f"run_unbalance_response keeps 3 complex ({ndof}, {ndof}, "
                f"{self.response_rpm.size}) arrays: {need / 1e9:.1f} GB, more than "
                f"{MEMORY_SHARE:.0%} of the {avail / 1e9:.1f} GB available"
            )
        return None

    def run(self) -> tuple[float, dict[str, Any]]:
        """Run the analysis once on a fresh rotor.

        Returns
        -------
        tuple
            The wall time of the analysis call (s) and its result numbers.
        """
        if self.analysis == "build":
            t0 = time.perf_counter()
            rotor = self.rotor()
            dt = time.perf_counter() - t0
            return dt, {"n_dof": int(rotor.ndof)}
        rotor = self.rotor()
        run: Callable[[Any], dict[str, Any]] = getattr(self, "_" + self.analysis)
        t0 = time.perf_counter()
        out = run(rotor)
        dt = time.perf_counter() - t0
        out = self._summary(rotor, out)
        del rotor
        gc.collect()
        return dt, out

    # -------------------------------------------------------------- the analyses
    def _modal(self, rotor: Any) -> dict[str, Any]:
        return {"modal": rotor.run_modal(SPEED_RPM * RPM, num_modes=2 * N_MODES)}

    def _campbell(self, rotor: Any) -> dict[str, Any]:
        return {"campbell": rotor.run_campbell(self.campbell_rpm * RPM, frequencies=N_MODES)}

    def _unbalance(self, rotor: Any) -> dict[str, Any]:
        n1, _ = disk_nodes(self.n_elements)
        res = rotor.run_unbalance_response(
            n1, UNBALANCE_KG_M, UNBALANCE_PHASE_RAD, frequency=self.response_rpm * RPM
        )
        return {"unbalance": res}

    def _time(self, rotor: Any, **options: Any) -> dict[str, Any]:
        n1, _ = disk_nodes(self.n_elements)
        t = np.arange(self.n_steps + 1) * TIME_STEP_S
        w = SPEED_RPM * RPM
        t0 = time.perf_counter()
        F = rotor.unbalance_force_over_time(
            node=[n1], magnitude=[UNBALANCE_KG_M], phase=[UNBALANCE_PHASE_RAD], omega=w, t=t
        ).T
        t_force = time.perf_counter() - t0
        res = rotor.run_time_response(w, F, t, **options)
        return {"time": res, "force_s": t_force}

    def _time_lsim(self, rotor: Any) -> dict[str, Any]:
        return self._time(rotor)

    def _time_newmark(self, rotor: Any) -> dict[str, Any]:
        return self._time(rotor, method="newmark")

    def _time_newmark_modal(self, rotor: Any) -> dict[str, Any]:
        return self._time(
            rotor, method="newmark", model_reduction={"num_modes": MODAL_REDUCTION_MODES}
        )

    # -------------------------------------------------------------- the result numbers
    def _summary(self, rotor: Any, out: dict[str, Any]) -> dict[str, Any]:
        s: dict[str, Any] = {"n_dof": int(rotor.ndof)}
        if "modal" in out:
            s["frequencies_hz"] = (np.asarray(out["modal"].wn) / (2 * np.pi)).tolist()
        if "campbell" in out:
            wd = np.asarray(out["campbell"].wd)
            i = int(np.argmin(np.abs(self.campbell_rpm - SPEED_RPM)))
            s["campbell_speed_rpm"] = float(self.campbell_rpm[i])
            s["campbell_frequencies_hz"] = (np.sort(wd[i]) / (2 * np.pi)).tolist()
            s["campbell_shape"] = list(wd.shape)
        if "unbalance" in out:
            resp = np.asarray(out["unbalance"].forced_resp)
            n1, _ = disk_nodes(self.n_elements)
            nodes = sorted({0, n1, self.n_elements})
            peaks, at = [], []
            for n in nodes:
                a = semi_major(resp[6 * n], resp[6 * n + 1])
                peaks.append(float(a.max()))
                at.append(float(self.response_rpm[int(np.argmax(a))]))
            s |= {"nodes": nodes, "peak_amplitude_m": peaks, "peak_speed_rpm": at}
        if "time" in out:
            y = np.asarray(out["time"].yout)
            n1, _ = disk_nodes(self.n_elements)
            r = np.hypot(y[:, 6 * n1], y[:, 6 * n1 + 1])
            s |= {
                "node": n1,
                "max_orbit_radius_m": float(r.max()),
                "final_radius_m": float(r[-1]),
                "n_time_points": int(y.shape[0]),
                "force_s": out["force_s"],
            }
        if self.analysis == "time_newmark_modal":
            s["modal_reduction_modes"] = min(MODAL_REDUCTION_MODES, int(rotor.ndof))
        return s


def _emit(stream: TextIO, obj: dict[str, Any]) -> None:
    stream.write(json.dumps(obj) + "\n")
    stream.flush()


def run(
    n_elements: int,
    analysis: str,
    repeat: int,
    max_seconds: float,
    interleave: bool,
    out: TextIO,
    burst: int = 1,
) -> int:
    """Warm up, time ``repeat`` runs and write the JSON lines to ``out``.

    Parameters
    ----------
    n_elements : int
        Number of shaft elements, a multiple of 6.
    analysis : str
        One of ``ANALYSES``.
    repeat : int
        Number of timed runs.
    max_seconds : float
        A run longer than this ends the repetitions (one run is kept).
    interleave : bool
        Wait for a command line on stdin before each run (see the module docstring).
    out : TextIO
        The stream of the JSON lines (the process's stdout).
    burst : int, default 1
        Calls per timed run, back to back, each on a fresh rotor; a run's time is their
        median (with ``interleave``, ``run K`` asks for K).

    Returns
    -------
    int
        The exit status: 0, or 1 when ROSS failed.
    """
    head: dict[str, Any] = {"tool": "ross", "elements": n_elements, "analysis": analysis}
    try:
        import ross as rs

        head["ross_version"] = str(rs.__version__)
        head["numpy_version"] = np.__version__
        case = Case(rs, n_elements, analysis)
        reason = case.skip_reason()
        if reason is not None:
            _emit(out, head | {"skipped": reason})
            return 0
        t0 = time.perf_counter()
        Case(rs, 6, analysis, small=True).run()
        head["warmup_s"] = time.perf_counter() - t0
    except Exception as err:  # pragma: no cover - reported to the caller
        _emit(out, head | {"error": f"{type(err).__name__}: {err}"})
        return 1
    if interleave:
        _emit(out, head | {"ready": True})
    times: list[float] = []
    result: dict[str, Any] = {}
    budget_hit = False
    for i in range(repeat):
        k = burst
        if interleave:
            cmd = sys.stdin.readline().split()
            if not cmd or cmd[0] != "run":
                break
            k = int(cmd[1]) if len(cmd) > 1 else 1
        try:
            burst_times = []
            for _ in range(max(1, k)):
                dt, result = case.run()
                burst_times.append(dt)
                if dt > max_seconds:
                    break
            dt = statistics.median(burst_times)
        except Exception as err:  # pragma: no cover - reported to the caller
            _emit(out, head | {"error": f"{type(err).__name__}: {err}", "times_s": times})
            return 1
        times.append(dt)
        if interleave:
            _emit(out, {"rep": i, "time_s": dt})
        if dt > max_seconds:
            budget_hit = True
            break
    summary = head | {
        "times_s": times,
        "median_s": statistics.median(times) if times else None,
        "budget_hit": budget_hit,
        "result": result,
    }
    _emit(out, summary)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Command line entry (see the module docstring).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default: ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit status.
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("elements", type=int, help="number of shaft elements (a multiple of 6)")
    ap.add_argument("analysis", choices=ANALYSES)
    ap.add_argument("repeat", type=int, help="number of timed runs")
    ap.add_argument(
        "--max-seconds", type=float, default=math.inf,
        help="stop repeating after a run longer than this (s)",
    )  # fmt: skip
    ap.add_argument("--interleave", action="store_true", help="wait for 'run' before each run")
    ap.add_argument("--burst", type=int, default=1, help="calls per run, back to back (median)")
    args = ap.parse_args(argv)
    if args.elements < 6 or args.elements % 6:
        ap.error("elements must be a positive multiple of 6")
    out = sys.stdout
    # ROSS prints progress ("Running direct method"): keep stdout for the JSON lines
    with contextlib.redirect_stdout(sys.stderr):
        return run(
            args.elements, args.analysis, max(1, args.repeat), args.max_seconds,
            args.interleave, out, max(1, args.burst),
        )  # fmt: skip


if __name__ == "__main__":
    sys.exit(main())
