"""High-level API mirroring the CLI: load a config, analyze it, get frozen results.

>>> import ambopt
>>> cfg = ambopt.load_config(ambopt.example_path("homb_rotor"))   # doctest: +SKIP
>>> res = ambopt.analyze(cfg)                                       # doctest: +SKIP
>>> res.modal.natural_frequencies_hz[:4]                            # doctest: +SKIP
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from .analysis.campbell import campbell
from .analysis.harmonic import unbalance_response
from .analysis.modal import closed_loop_of, modal_analysis
from .analysis.runout import effective_stiffness_damping, runout_response
from .analysis.sensitivity import sensitivity
from .config.loader import load_config
from .config.schema import LevitationConfig, SystemConfig
from .results import AnalysisResults, bearings_list, geometry_dict, rotor_summary
from .system.closed_loop import build_closed_loop
from .system.model import build_system

__all__ = ["analyze"]


def analyze(
    config: SystemConfig | str | Path, on_step: Callable[[str], None] | None = None
) -> AnalysisResults:
    """Run every analysis the config asks for (modal at the operating speed, Campbell).

    Parameters
    ----------
    config
        A validated config, or the path of a TOML config.
    on_step
        Called with a description before each analysis starts (progress of a long run).
    """
    step = on_step or (lambda what: None)
    cfg = config if isinstance(config, SystemConfig) else load_config(config)
    step(f"model ({cfg.n_nodes} nodes, {len(cfg.bearings)} bearings)")
    system = build_system(cfg)
    cl = closed_loop_of(system)
    step("modal analysis and stability")
    modal = modal_analysis(system, closed_loop=cl if cl is not None else False)
    if cfg.analysis.campbell:
        step(f"Campbell diagram ({cfg.operating.n_speeds} speeds)")
    camp = campbell(system) if cfg.analysis.campbell else None
    unb = None
    if cfg.unbalances:
        step(f"unbalance response ({cfg.analysis.n_response_speeds} speeds)")
        unb = unbalance_response(system, nodes=cfg.analysis.response_nodes, closed_loop=cl)
    sens = None
    eig = None
    effective = None
    runout = None
    if cl is not None:
        a = cfg.analysis
        step(f"sensitivity, effective stiffness and runout ({a.n_sensitivity_frequencies} "
             "frequencies)")  # fmt: skip
        sens = sensitivity(
            cl,
            cfg.operating.speed_rpm,
            a.sensitivity_min_frequency_hz,
            a.sensitivity_max_frequency_hz,
            a.n_sensitivity_frequencies,
        )
        eig = np.linalg.eigvals(cl.A(cfg.operating.speed_rpm * np.pi / 30))
        effective = effective_stiffness_damping(
            cl, np.geomspace(1.0, a.sensitivity_max_frequency_hz, 200)
        )
        if cfg.runouts and cfg.operating.speed_rpm > 0:
            runout = runout_response(cl, cfg.runouts, cfg.operating.speed_rpm)
    if cfg.support_cases:
        step(f"support cases ({len(cfg.support_cases)})")
    cases = _support_cases(cfg, system) if cfg.support_cases else None
    lev = unb_tr = ru = None
    tr = cfg.transient
    if tr is not None and cl is not None:
        from .analysis import transient as trn

        step(f"transient plant ({tr.method})")
        plant = trn.plant_for(system, tr.method)
        if tr.levitation is None or tr.levitation.enabled:
            lv = tr.levitation or LevitationConfig()
            step(f"levitation transient ({lv.duration_s:g} s simulated, {tr.model})")
            lev = trn.levitation(system, plant)
        if cfg.unbalances and (tr.unbalance is None or tr.unbalance.enabled):
            step(f"unbalance transient ({tr.model})")
            unb_tr = trn.unbalance_transient(system, plant)
        if tr.run_up is not None:
            step(f"run-up {tr.run_up.start_rpm:g} to {tr.run_up.end_rpm:g} rpm "
                 f"({tr.run_up.duration_s:g} s simulated)")  # fmt: skip
            ru = trn.run_up(system, plant)
    loss = therm = None
    if (cfg.losses is not None and cfg.losses.enabled) or (
        cfg.thermal is not None and cfg.thermal.enabled
    ):
        from .analysis.power import power_loss, thermal

        step("power losses" + (" and thermal model" if cfg.thermal is not None else ""))
        items, loss_section = power_loss(system, unb_tr)
        loss = (items, loss_section)
        if cfg.thermal is not None and cfg.thermal.enabled:
            therm = thermal(system, items)
    return AnalysisResults(
        name=cfg.name,
        rotor=rotor_summary(system),
        bearings=tuple(bearings_list(system)),
        modal=modal,
        campbell=camp,
        geometry=geometry_dict(system),
        n_mode_shapes=cfg.analysis.n_mode_shape_plots,
        unbalance=unb,
        sensitivity=sens,
        closed_loop_eigenvalues=eig,
        support_cases=cases,
        effective=effective,
        runout=runout,
        levitation=lev,
        unbalance_transient=unb_tr,
        run_up=ru,
        power_loss=loss,
        thermal=therm,
    )


def _support_cases(cfg: SystemConfig, system) -> dict:
    """Stability and unbalance response of every alternative support, side by side."""
    out = {}
    for name, sup in cfg.support_cases.items():
        case_cfg = cfg.model_copy(update={"support": sup})
        case_sys = build_system(case_cfg)
        cl = build_closed_loop(case_sys)
        modal = modal_analysis(case_sys, closed_loop=cl)
        entry = {
            "type": sup.type,
            "n_support_states": cl.n_support,
            "stable": modal.stable,
            "max_real_part_per_s": modal.max_real_part_per_s,
            "max_amplification_factor": modal.max_amplification_factor,
        }
        if cfg.unbalances:
            unb = unbalance_response(case_sys, nodes=cfg.analysis.response_nodes, closed_loop=cl)
            d = unb.to_dict()
            entry.update(
                {
                    k: d[k]
                    for k in (
                        "critical_speeds_rpm",
                        "amplification_factors",
                        "peak_amplitude_m",
                        "nodes",
                        "speeds_rpm",
                        "amplitude_m",
                    )
                }
            )
        out[name] = entry
    del system
    return out
