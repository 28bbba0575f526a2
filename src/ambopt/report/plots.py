"""Plots drawn from the JSON form of the results, so `ambopt report` can redraw them.

Uses matplotlib's object API (no pyplot, no global state).  Every function takes
sections of results.json (dicts) and returns a ``Figure``; `save_figure` writes PNG.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon, Rectangle

__all__ = [
    "campbell_figure",
    "mode_shapes_figure",
    "rotor_profile_figure",
    "save_figure",
]

WHIRL_COLORS = {
    "forward": "tab:blue",
    "backward": "tab:red",
    "mixed": "tab:purple",
    "planar": "tab:gray",
    "none": "tab:green",
    "": "tab:gray",
}


def save_figure(fig: Figure, path: str | Path, dpi: int = 130) -> Path:
    """Write a figure as PNG and return the path."""
    p = Path(path)
    FigureCanvasAgg(fig)
    fig.savefig(p, dpi=dpi, bbox_inches="tight")
    return p


def rotor_profile_figure(geometry: dict[str, Any], title: str = "") -> Figure:
    """Rotor profile with nodes, disks, bearings and sensors (like the reference's Fig. 24).

    Shaft sections are drawn to scale (radius in mm against axial position in m);
    non-structural mass diameter is shaded lighter; disks as dark blocks.
    """
    nodes = np.asarray(geometry["nodes_m"])
    do = np.asarray(geometry["element_outer_diameter_m"])
    di = np.asarray(geometry["element_inner_diameter_m"])
    dm = np.asarray(geometry["element_mass_outer_diameter_m"])
    fig = Figure(figsize=(10, 4.2))
    ax = fig.add_subplot()
    r_max = float(max(do.max(), dm.max())) / 2 * 1e3
    for e in range(do.size):
        x0, L = nodes[e], nodes[e + 1] - nodes[e]
        ro, ri, rm = do[e] / 2 * 1e3, di[e] / 2 * 1e3, dm[e] / 2 * 1e3
        for sgn in (1, -1):
            if rm > ro:
                y = ro if sgn > 0 else -rm
                ax.add_patch(Rectangle((x0, y), L, rm - ro, fc="#c9d6e3", ec="#7f8c99", lw=0.5))
            y = ri if sgn > 0 else -ro
            ax.add_patch(Rectangle((x0, y), L, ro - ri, fc="#9aa7b4", ec="#4d5966", lw=0.6))
    for d in geometry.get("disks", []):
        x = nodes[d["node"] - 1]
        if d.get("outer_diameter_m"):
            r = d["outer_diameter_m"] / 2 * 1e3
            w = d.get("width_m") or 0.01
        else:  # mass without geometry: a symbolic block
            r = 1.6 * r_max
            w = 0.012 * (nodes[-1] - nodes[0])
        ax.add_patch(Rectangle((x - w / 2, -r), w, 2 * r, fc="#2c3e50", ec="k", lw=0.6, alpha=0.85))
        r_max = max(r_max, r)
    ax.plot(nodes, np.zeros_like(nodes), "o", ms=3, color="k", zorder=5)
    step = max(1, nodes.size // 30)
    for i in range(0, nodes.size, step):
        ax.annotate(
            str(i + 1),
            (nodes[i], 0),
            xytext=(0, 4),
            textcoords="offset points",
            ha="center",
            fontsize=7,
            color="k",
        )
    r_node = np.zeros(nodes.size)  # largest shaft radius touching each node, mm
    r_el = np.maximum(do, dm) / 2 * 1e3
    r_node[:-1] = r_el
    r_node[1:] = np.maximum(r_node[1:], r_el)
    half_w = 0.015 * (nodes[-1] - nodes[0])
    for b in geometry.get("bearings", []):
        x = nodes[b["node"] - 1]
        top = -r_node[b["node"] - 1]
        base = top - 0.35 * r_max
        ax.add_patch(
            Polygon(
                [[x, top], [x - half_w, base], [x + half_w, base]],
                fc="tab:orange",
                ec="k",
                zorder=4,
            )
        )
        ax.annotate(
            f"{b['name']} (node {b['node']})",
            (x, base),
            xytext=(0, -11),
            textcoords="offset points",
            ha="center",
            fontsize=8,
        )
    for s_ in geometry.get("sensors", []):
        x = nodes[s_["node"] - 1]
        ax.plot([x], [1.15 * r_max], "v", color="tab:green", ms=8)
        ax.annotate(
            f"{s_['name']} (node {s_['node']})",
            (x, 1.15 * r_max),
            xytext=(0, 6),
            textcoords="offset points",
            ha="center",
            fontsize=8,
            color="tab:green",
        )
    ax.set_xlim(nodes[0] - 0.03 * nodes[-1], nodes[-1] * 1.03)
    ax.set_ylim(-1.75 * r_max, 1.45 * r_max)
    ax.set_xlabel("axial position x (m)")
    ax.set_ylabel("radius (mm)")
    ax.set_title(title or "Rotor profile (node numbers above the axis)")
    ax.grid(True, lw=0.3)
    return fig


def mode_shapes_figure(mode_shapes: dict[str, Any], n: int = 4) -> Figure:
    """First ``n`` mode shapes: y and z deflection along the shaft (normalized, real part
    and the quarter-period later imaginary part dashed)."""
    nodes = np.asarray(mode_shapes["nodes_m"])
    modes = mode_shapes["modes"][:n]
    k = max(len(modes), 1)
    fig = Figure(figsize=(10, 2.3 * k))
    for j, m in enumerate(modes):
        ax = fig.add_subplot(k, 1, j + 1)
        if m["kind"] == "lateral":
            ax.plot(nodes, m["y_real"], "-o", ms=2.5, color="tab:blue", label="y")
            ax.plot(nodes, m["z_real"], "-s", ms=2.5, color="tab:red", label="z")
            ax.plot(nodes, m["y_imag"], "--", lw=0.8, color="tab:blue")
            ax.plot(nodes, m["z_imag"], "--", lw=0.8, color="tab:red")
        elif m["kind"] == "axial":
            ax.plot(nodes, m["x_real"], "-o", ms=2.5, color="tab:green", label="x (axial)")
        else:
            v = np.asarray(m["tx_real"])
            ax.plot(
                nodes,
                v / max(np.abs(v).max(), 1e-300),
                "-o",
                ms=2.5,
                color="tab:purple",
                label="θx (torsion, normalized)",
            )
        ax.axhline(0, color="k", lw=0.4)
        ax.set_ylabel("deflection")
        ax.set_title(
            f"mode {j + 1}: {m['frequency_hz']:.2f} Hz, ζ = {m['damping_ratio']:.4f}, "
            f"{m['kind']}, {m['whirl']} whirl",
            fontsize=9,
        )
        ax.legend(fontsize=7, loc="upper right")
        ax.grid(True, lw=0.3)
    fig.axes[-1].set_xlabel("axial position x (m)") if fig.axes else None
    fig.suptitle(f"Mode shapes at {mode_shapes['speed_rpm']:.0f} rpm", fontsize=11)
    fig.tight_layout()
    return fig


def campbell_figure(campbell: dict[str, Any], operating_speed_rpm: float | None = None) -> Figure:
    """Campbell diagram: damped natural frequencies against speed, coloured by whirl,
    with the synchronous (1X) line and its crossings."""
    s = np.asarray(campbell["speeds_rpm"], dtype=float)
    f = np.array(
        [[np.nan if v is None else v for v in row] for row in campbell["frequencies_hz"]],
        dtype=float,
    )
    whirl = campbell["whirl"]
    fig = Figure(figsize=(8, 5.5))
    ax = fig.add_subplot()
    for j in range(f.shape[1]):
        ax.plot(s, f[:, j], "-", color="0.75", lw=0.8, zorder=1)
        cols = [WHIRL_COLORS.get(whirl[i][j], "tab:gray") for i in range(s.size)]
        ax.scatter(s, f[:, j], c=cols, s=10, zorder=2)
    fmax = np.nanmax(f) if np.isfinite(f).any() else 1.0
    ax.plot(s, s / 60.0, "k--", lw=1, label="1X (synchronous)")
    for c in campbell.get("synchronous_crossings", []):
        ax.plot(c["speed_rpm"], c["frequency_hz"], "kx", ms=8)
        ax.annotate(
            f"{c['speed_rpm']:.0f} rpm",
            (c["speed_rpm"], c["frequency_hz"]),
            xytext=(4, -10),
            textcoords="offset points",
            fontsize=7,
        )
    if operating_speed_rpm:
        ax.axvline(operating_speed_rpm, color="tab:orange", lw=1, label="operating speed")
    for name in ("forward", "backward", "none"):
        ax.scatter(
            [],
            [],
            c=WHIRL_COLORS[name],
            s=12,
            label={"none": "axial/torsional"}.get(name, f"{name} whirl"),
        )
    ax.set_ylim(0, 1.08 * fmax)
    ax.set_xlim(s[0], s[-1])
    ax.set_xlabel("spin speed (rpm)")
    ax.set_ylabel("damped natural frequency (Hz)")
    ax.set_title("Campbell diagram")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=8, loc="upper left")
    return fig
