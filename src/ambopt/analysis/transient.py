"""Time transients: the reference path (scipy ``solve_ivp``, implicit, tight tolerances).

For now the linear closed loop under unbalance: Ẋ = A(Ω) X + B_f Re(F e^{iΩt}), from rest
or a given state, integrated with Radau and the constant Jacobian A.  It serves as the
reference against which the harmonic solution is checked, and as the reference path
that the fast fixed-step kernel of the transient issue will be held to.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

from ..system.closed_loop import ClosedLoop
from ..system.model import System
from .harmonic import _forces

__all__ = ["LinearTransient", "linear_unbalance_transient"]


@dataclass(frozen=True)
class LinearTransient:
    """Time history (rows: signals, columns: time) of the chosen DOFs."""

    time_s: NDArray
    dofs: NDArray
    values: NDArray  # (n_dofs, n_time), m
    n_rhs: int

    def steady_orbit_radius(self, k: int, revolutions_s: float) -> float:
        """Largest |(y, z)| of DOF pair k (y at row 2k, z at 2k+1) over the last
        ``revolutions_s`` seconds, m."""
        sel = self.time_s >= self.time_s[-1] - revolutions_s
        y, z = self.values[2 * k, sel], self.values[2 * k + 1, sel]
        return float(np.max(np.hypot(y, z)))


def linear_unbalance_transient(
    system: System,
    cl: ClosedLoop,
    speed_rpm: float,
    t_end: float,
    nodes: list[int],
    n_out: int = 4000,
    x0: NDArray | None = None,
    rtol: float = 1e-8,
    atol: float = 1e-14,
) -> LinearTransient:
    """Integrate the linear closed loop under the configured unbalances at constant speed.

    Parameters
    ----------
    nodes
        1-based nodes whose y and z are returned.
    """
    om = speed_rpm * np.pi / 30
    A = cl.A(om)
    bF = cl.Bf @ _forces(system, om)
    x0 = np.zeros(cl.n_states) if x0 is None else x0
    count = [0]

    def rhs(t, x):
        count[0] += 1
        return A @ x + np.real(bF * np.exp(1j * om * t))

    t_eval = np.linspace(0.0, t_end, n_out)
    sol = solve_ivp(
        rhs, (0.0, t_end), x0, method="Radau", t_eval=t_eval, jac=A, rtol=rtol, atol=atol
    )
    if not sol.success:
        raise RuntimeError(f"linear transient failed: {sol.message}")
    dofs = np.array([6 * (k - 1) + d for k in nodes for d in (1, 2)])
    return LinearTransient(sol.t, dofs, sol.y[dofs], count[0])
