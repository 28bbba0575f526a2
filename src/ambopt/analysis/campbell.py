"""Campbell diagram: modes over a speed range, tracked between speeds.

Branches are followed from speed to speed by solving an assignment problem on
1 − MAC (modal assurance criterion of the complex displacement shapes) plus a
small frequency-distance term, so that crossing and veering modes keep their
identity instead of being re-sorted by frequency.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.optimize import linear_sum_assignment

from ..system.model import System
from .modal import ModalResult, closed_loop_of, modal_analysis

__all__ = ["CampbellResult", "campbell", "mac_matrix", "synchronous_crossings"]


def mac_matrix(a: NDArray, b: NDArray) -> NDArray:
    """MAC between the columns of two complex shape matrices (0..1).

    Parameters
    ----------
    a : ndarray, shape (n_dof, n_a)
        Complex mode shapes, one per column.
    b : ndarray, shape (n_dof, n_b)
        Complex mode shapes, one per column, on the same DOFs as ``a``.

    Returns
    -------
    ndarray, shape (n_a, n_b)
        MAC of every pair of columns, -, from 0 (orthogonal) to 1 (same shape); 0 where
        a column is zero.
    """
    num = np.abs(a.conj().T @ b) ** 2
    den = np.outer(np.sum(np.abs(a) ** 2, axis=0), np.sum(np.abs(b) ** 2, axis=0))
    return num / np.where(den > 0, den, 1.0)


@dataclass(frozen=True)
class CampbellResult:
    """Tracked modes over speed.  Arrays are (n_speeds, n_branches); NaN = branch lost."""

    speeds_rpm: NDArray
    frequencies_hz: NDArray  # damped natural frequencies
    damping_ratios: NDArray
    whirl: tuple[tuple[str, ...], ...]  # [speed][branch]
    kinds: tuple[str, ...]  # kind of each branch at the first speed
    max_real_part_per_s: tuple[float, ...] = ()  # per speed, over all lateral modes
    stability: tuple[str, ...] = ()  # per speed

    @property
    def instability_onset_rpm(self) -> float | None:
        """First speed of the range at which the system is unstable (None if never)."""
        for rpm, st in zip(self.speeds_rpm, self.stability, strict=False):
            if st == "unstable":
                return float(rpm)
        return None

    @property
    def n_branches(self) -> int:
        """Number of tracked branches."""
        return int(self.frequencies_hz.shape[1])

    def branch_whirl(self) -> list[str]:
        """Dominant whirl label of each branch over the speeds."""
        out = []
        for j in range(self.n_branches):
            labels = [w[j] for w in self.whirl if w[j]]
            out.append(max(set(labels), key=labels.count) if labels else "")
        return out

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict (NaN → None)."""
        f = np.where(np.isfinite(self.frequencies_hz), self.frequencies_hz, np.nan)
        z = self.damping_ratios
        crossings = synchronous_crossings(self)
        return {
            "speeds_rpm": self.speeds_rpm.tolist(),
            "frequencies_hz": [[None if np.isnan(v) else float(v) for v in row] for row in f],
            "damping_ratios": [[None if np.isnan(v) else float(v) for v in row] for row in z],
            "whirl": [list(w) for w in self.whirl],
            "branch_whirl": self.branch_whirl(),
            "branch_kind": list(self.kinds),
            "synchronous_crossings": crossings,
            "max_real_part_per_s": list(self.max_real_part_per_s),
            "stability": list(self.stability),
            "instability_onset_rpm": self.instability_onset_rpm,
        }


def synchronous_crossings(result: CampbellResult, order: float = 1.0) -> list[dict[str, Any]]:
    """Speeds where a branch crosses the line f = order · speed / 60 (linear interpolation).

    Parameters
    ----------
    result : CampbellResult
        The tracked branches (damped frequencies in Hz over speeds in rpm).
    order : float, default 1.0
        Excitation order, -: multiple of the spin frequency (1 = synchronous).

    Returns
    -------
    list of dict
        One ``{"branch", "speed_rpm", "frequency_hz", "whirl", "kind"}`` per crossing,
        sorted by speed: branch index, crossing speed (rpm), frequency there (Hz), the
        branch's dominant whirl and its kind.
    """
    out = []
    s = result.speeds_rpm
    bw = result.branch_whirl()
    for j in range(result.n_branches):
        g = result.frequencies_hz[:, j] - order * s / 60.0
        for i in range(s.size - 1):
            a, b = g[i], g[i + 1]
            if not (np.isfinite(a) and np.isfinite(b)) or a * b > 0 or a == b:
                continue
            if a == 0 and i > 0:
                continue
            t = a / (a - b)
            rpm = float(s[i] + t * (s[i + 1] - s[i]))
            out.append(
                {
                    "branch": j,
                    "speed_rpm": rpm,
                    "frequency_hz": order * rpm / 60.0,
                    "whirl": bw[j],
                    "kind": result.kinds[j],
                }
            )
    out.sort(key=lambda d: d["speed_rpm"])
    return out


def campbell(
    system: System,
    speeds_rpm: NDArray | None = None,
    n_modes: int | None = None,
    max_frequency_hz: float | None = None,
) -> CampbellResult:
    """Track the lowest ``n_modes`` modes over ``speeds_rpm`` (default: the config's range).

    Parameters
    ----------
    system : System
        The assembled system; with AMB ``loop`` controls the modes are the closed loop's.
    speeds_rpm : ndarray, optional
        Spin speeds, rpm.  Default: ``operating.n_speeds`` speeds over
        ``operating.speed_range_rpm`` (or 0 to 1.5 × the operating speed).
    n_modes : int, optional
        Number of branches to track (default: ``analysis.n_modes``).
    max_frequency_hz : float, optional
        Damped frequencies above this, Hz, are blanked (NaN) after tracking.  None: no
        cut here, though each speed's ``modal_analysis`` still applies the config's
        ``analysis.max_frequency_hz``.

    Returns
    -------
    CampbellResult
        Damped frequencies (Hz), damping ratios (-) and whirl per speed and branch, with
        the stability verdict per speed.  The eigen path is chosen by the cost of the
        modes tracked alone (``full_spectrum=False`` of `modal_analysis`): when it is
        the sparse one, the verdicts cover the lowest modes only.
    """
    cfg = system.config
    if speeds_rpm is None:
        lo, hi = cfg.operating.speed_range_rpm or (0.0, max(cfg.operating.speed_rpm, 1.0) * 1.5)
        speeds_rpm = np.linspace(lo, hi, cfg.operating.n_speeds)
    speeds = np.asarray(speeds_rpm, dtype=float)
    n_modes = cfg.analysis.n_modes if n_modes is None else n_modes
    n_track = n_modes + 4  # candidates beyond the window let branches re-enter
    cl = closed_loop_of(system)
    results: list[ModalResult] = [
        modal_analysis(
            system,
            rpm,
            n_modes=n_track,
            max_frequency_hz=None,
            closed_loop=cl if cl is not None else False,
            full_spectrum=False,
        )
        for rpm in speeds
    ]
    first = results[0]
    nb = min(n_modes, first.eigenvalues.size)
    freq = np.full((speeds.size, nb), np.nan)
    zeta = np.full((speeds.size, nb), np.nan)
    whirl = [["" for _ in range(nb)] for _ in speeds]
    prev_shapes = first.shapes[:, :nb]
    prev_f = first.damped_natural_frequencies_hz[:nb]
    for i, r in enumerate(results):
        if i == 0:
            assign = np.arange(nb)
        else:
            cand_f = r.damped_natural_frequencies_hz
            cost = 1.0 - mac_matrix(prev_shapes, r.shapes)
            cost += (
                0.1 * np.abs(prev_f[:, None] - cand_f[None, :]) / np.maximum(prev_f[:, None], 1e-12)
            )
            rows, cols = linear_sum_assignment(cost)
            assign = np.full(nb, -1)
            assign[rows] = cols
        for j, c in enumerate(assign):
            if c < 0:
                continue
            freq[i, j] = r.damped_natural_frequencies_hz[c]
            zeta[i, j] = r.damping_ratios[c]
            whirl[i][j] = r.whirl[c]
        ok = assign >= 0
        prev_shapes = prev_shapes.copy()
        prev_shapes[:, ok] = r.shapes[:, assign[ok]]
        prev_f = np.where(ok, freq[i], prev_f)
    if max_frequency_hz is not None:
        freq = np.where(freq <= max_frequency_hz, freq, np.nan)
    return CampbellResult(
        speeds_rpm=speeds,
        frequencies_hz=freq,
        damping_ratios=zeta,
        whirl=tuple(tuple(w) for w in whirl),
        kinds=tuple(first.kinds[:nb]),
        max_real_part_per_s=tuple(float(r.max_real_part_per_s) for r in results),
        stability=tuple(r.stability for r in results),
    )
