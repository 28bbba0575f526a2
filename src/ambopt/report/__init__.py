"""Reporting: results.json, PNG plots, report.html (imports the core, never the reverse)."""

from .helpers import plot_campbell, plot_mode_shapes, plot_rotor
from .plots import campbell_figure, mode_shapes_figure, rotor_profile_figure, save_figure
from .render import read_results, render, write_results

__all__ = [
    "campbell_figure",
    "mode_shapes_figure",
    "plot_campbell",
    "plot_mode_shapes",
    "plot_rotor",
    "read_results",
    "render",
    "rotor_profile_figure",
    "save_figure",
    "write_results",
]
