"""Files of an optimization run: pareto.csv, optimization.json, the Pareto-front and
hypervolume plots, and report.html with an interactive 3-D front (plotly, embedded so the
page works offline)."""

from __future__ import annotations

import csv
import html
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from .plots import save_figure

__all__ = [
    "chosen_designs",
    "convergence_line",
    "front_figure",
    "hypervolume_figure",
    "run_summary",
    "write_chosen_designs",
    "write_run",
]


def run_summary(result) -> dict[str, Any]:
    """JSON-ready summary of a ``RunResult``: settings, history and the Pareto designs.

    Parameters
    ----------
    result : RunResult
        The result of an optimization run.

    Returns
    -------
    dict
        ``problem``, ``description``, the ``variables`` and ``objectives`` as declared,
        ``n_evaluations``, ``n_computed``, ``seconds`` (wall time, s), the per-generation
        ``history`` and ``front``: per Pareto design its variables ``x``, objectives (in
        the problem's own units), normalized objectives, constraint values and
        evaluation time in s.  Non-finite floats become None.
    """
    prob = result.problem
    front = []
    for i in result.front:
        ev = result.evaluations[i]
        front.append(
            {
                "x": dict(zip([v.name for v in prob.variables], _clean(ev.x), strict=True)),
                "objectives": dict(
                    zip([o.name for o in prob.objectives], _clean(ev.objectives), strict=True)
                ),
                "normalized": _clean(result.Z[i].tolist()),
                "constraints": _clean(ev.constraints),
                "seconds": ev.seconds,
            }
        )
    return {
        "problem": prob.name,
        "description": prob.description,
        "variables": [v.model_dump() for v in prob.variables],
        "objectives": [o.model_dump() for o in prob.objectives],
        "n_evaluations": result.n_evaluations,
        "n_computed": result.n_computed,
        "seconds": result.seconds,
        "history": result.history,
        "convergence": _clean(result.convergence),
        "front": front,
    }


def convergence_line(conv: dict[str, Any]) -> str:
    """One sentence on whether a run's front converged (``RunResult.convergence``).

    Parameters
    ----------
    conv : dict
        ``optimize.convergence.convergence_verdict``'s dict (with
        ``stopped_on_convergence``); empty for a run of an older version.

    Returns
    -------
    str
        The verdict, the archive's growth over the window and the criterion.
    """
    if not conv:
        return "convergence: not recorded (a run of an earlier ambopt)"
    w, tol, ch = conv["window"], conv["tolerance"], conv.get("change")
    grew = (f"its hypervolume grew {100 * ch:.3g} % over the last {w} generations"
            if ch is not None
            else f"its growth over {w} generations is not yet defined (it needs {w + 1} "
            "generations and a feasible design)")  # fmt: skip
    if conv.get("stopped_on_convergence"):
        head = f"converged: stopped at generation {conv['first_generation']}"
    elif conv["converged"]:
        head = "converged"
    else:
        head = "NOT converged"
    return (
        f"{head}; archive hypervolume {conv['hypervolume']:.4f}, {grew} (criterion: "
        f"below {100 * tol:g} % over {w})"
    )


def _clean(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, list | tuple):
        return [_clean(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def write_pareto_csv(result, path: str | Path) -> Path:
    """One row per Pareto design: variables, objectives, constraint values.  A name that
    an earlier column has (an objective that is a variable, as ch. 9's static load) is
    told apart by its group: ``static_load (objective)``."""
    prob = result.problem
    cons = [c.name for c in prob.constraints]
    header: list[str] = []
    for group, names in (("variable", [v.name for v in prob.variables]),
                         ("objective", [o.name for o in prob.objectives]),
                         ("constraint", cons)):  # fmt: skip
        header += [f"{n} ({group})" if n in header else n for n in names]
    p = Path(path)
    with p.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for i in result.front:
            ev = result.evaluations[i]
            w.writerow(list(ev.x) + list(ev.objectives) + [ev.constraints.get(c) for c in cons])
    return p


def front_figure(summary: dict[str, Any]) -> Figure:
    """The Pareto front: 3-D view and top view for three objectives (Figs. 71–73, 81),
    a plane plot for two.

    Parameters
    ----------
    summary : dict
        A run summary, as ``run_summary`` gives it (the contents of optimization.json).

    Returns
    -------
    matplotlib.figure.Figure
        The objectives of the Pareto designs (the first three when there are more); a
        note when there is no feasible design.
    """
    objs = [o["name"] for o in summary["objectives"]]
    pts = np.array([[f["objectives"][n] for n in objs] for f in summary["front"]], dtype=float)
    fig = Figure(figsize=(12, 5))
    if pts.size == 0:
        ax = fig.subplots()
        ax.text(0.5, 0.5, "no feasible design yet", ha="center", va="center")
        return fig
    if len(objs) >= 3:
        ax = fig.add_subplot(1, 2, 1, projection="3d")
        sc = ax.scatter(pts[:, 0], pts[:, 1], pts[:, 2], c=pts[:, 2], cmap="viridis", s=18)
        ax.set_xlabel(objs[0])
        ax.set_ylabel(objs[1])
        ax.set_zlabel(objs[2])
        ax.set_title("Pareto front")
        ax2 = fig.add_subplot(1, 2, 2)
        ax2.scatter(pts[:, 0], pts[:, 1], c=pts[:, 2], cmap="viridis", s=18)
        ax2.set_xlabel(objs[0])
        ax2.set_ylabel(objs[1])
        ax2.set_title(f"top view (colour: {objs[2]})")
        ax2.grid(True, alpha=0.3)
        fig.colorbar(sc, ax=ax2, label=objs[2])
    else:
        ax = fig.subplots()
        ax.scatter(pts[:, 0], pts[:, 1] if len(objs) > 1 else np.zeros(len(pts)), s=18)
        ax.set_xlabel(objs[0])
        if len(objs) > 1:
            ax.set_ylabel(objs[1])
        ax.grid(True, alpha=0.3)
        ax.set_title("Pareto front")
    return fig


def hypervolume_figure(summary: dict[str, Any]) -> Figure:
    """Hypervolume (normalized objectives) and feasible designs against generations.

    Parameters
    ----------
    summary : dict
        A run summary, as ``run_summary`` gives it; its ``history`` items need
        ``generation``, ``hypervolume`` and ``feasible``.

    Returns
    -------
    matplotlib.figure.Figure
        Hypervolume and the number of feasible designs, on two y axes.
    """
    h = summary["history"]
    fig = Figure(figsize=(8, 4))
    ax = fig.subplots()
    g = [r["generation"] for r in h]
    ax.plot(g, [r["hypervolume"] for r in h], "b-", lw=1, label="population")
    if h and "archive_hypervolume" in h[0]:
        ax.plot(g, [r["archive_hypervolume"] for r in h], "k-", lw=2,
                label="archive (every non-dominated design)")  # fmt: skip
    ax.legend(loc="lower right", fontsize=8)
    ax.set_xlabel("generation")
    ax.set_ylabel("hypervolume (normalized objectives)", color="b")
    ax2 = ax.twinx()
    ax2.plot(g, [r["feasible"] for r in h], "g--", label="feasible designs")
    ax2.set_ylabel("feasible designs in the population", color="g")
    ax.grid(True, alpha=0.3)
    ax.set_title(f"{summary['problem']}: convergence")
    return fig


def _plotly_front(summary: dict[str, Any]) -> str:
    import plotly.graph_objects as go

    objs = [o["name"] for o in summary["objectives"]]
    pts = np.array([[f["objectives"][n] for n in objs] for f in summary["front"]], dtype=float)
    text = [
        "<br>".join(f"{k} = {v:.4g}" for k, v in f["x"].items() if v is not None)
        for f in summary["front"]
    ]
    if pts.size and len(objs) >= 3:
        trace = go.Scatter3d(x=pts[:, 0], y=pts[:, 1], z=pts[:, 2], mode="markers",
                             marker={"size": 4, "color": pts[:, 2], "colorscale": "Viridis"},
                             text=text, hoverinfo="text+x+y+z")  # fmt: skip
        layout = {"scene": {"xaxis_title": objs[0], "yaxis_title": objs[1],
                            "zaxis_title": objs[2]}}  # fmt: skip
    else:
        y = pts[:, 1] if pts.size and len(objs) > 1 else np.zeros(len(pts))
        trace = go.Scatter(x=pts[:, 0] if pts.size else [], y=y, mode="markers", text=text)
        layout = {"xaxis_title": objs[0], "yaxis_title": objs[1] if len(objs) > 1 else ""}
    fig = go.Figure(trace, layout={**layout, "title": "Pareto front", "height": 600})
    return fig.to_html(full_html=False, include_plotlyjs=True, div_id="pareto-front")


def write_run(result, out_dir: str | Path, evaluator=None) -> list[Path]:
    """Write pareto.csv, optimization.json, the plots (with the chosen designs' transients
    when an evaluator that builds configs is given) and report.html; return the files.

    Parameters
    ----------
    result : RunResult
        The result of an optimization run.
    out_dir : str or pathlib.Path
        Folder to write into (created if missing); existing files of the same names are
        overwritten.
    evaluator : Evaluator, optional
        The run's evaluator; when it has a ``config`` method, the chosen designs'
        transients are plotted as well (see ``write_chosen_designs``).  None: no such plots.

    Returns
    -------
    list of pathlib.Path
        pareto.csv, optimization.json, pareto_front.png, hypervolume.png, report.html and
        the chosen designs' PNG files.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    summary = run_summary(result)
    chosen_files = write_chosen_designs(result, evaluator, out) if evaluator is not None else []
    summary["chosen"] = {
        label: {
            "index": i,
            "objectives": dict(zip([o.name for o in result.problem.objectives],
                                   _clean(list(result.evaluations[i].objectives)), strict=True)),
            "images": [f.name for f in chosen_files if f.name.startswith(f"design_{label}_")],
        }
        for label, i in chosen_designs(result).items()
    }  # fmt: skip
    files = [write_pareto_csv(result, out / "pareto.csv")]
    p = out / "optimization.json"
    p.write_text(json.dumps(summary, indent=1), encoding="utf-8")
    files.append(p)
    files.append(save_figure(front_figure(summary), out / "pareto_front.png"))
    files.append(save_figure(hypervolume_figure(summary), out / "hypervolume.png"))
    page = out / "report.html"
    page.write_text(_html(summary), encoding="utf-8")
    files.append(page)
    return files + chosen_files


def _html(summary: dict[str, Any]) -> str:
    h = summary["history"][-1] if summary["history"] else {}
    objs = [o["name"] for o in summary["objectives"]]
    rows = "".join(
        "<tr>" + "".join(f"<td>{_f(f['objectives'][n])}</td>" for n in objs)
        + "".join(f"<td>{_f(v)}</td>" for v in f["x"].values()) + "</tr>"
        for f in summary["front"]
    )  # fmt: skip
    head = "".join(f"<th>{html.escape(n)}</th>" for n in objs) + "".join(
        f"<th>{html.escape(v['name'])}</th>" for v in summary["variables"]
    )
    return f"""<!doctype html><html><head><meta charset="utf-8">
<title>ambopt optimization: {html.escape(summary["problem"])}</title>
<style>body{{font-family:sans-serif;margin:2em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 6px;font-size:12px}}</style></head><body>
<h1>ambopt optimization: {html.escape(summary["problem"])}</h1>
<p>{html.escape(summary["description"])}</p>
<p>{summary["n_evaluations"]} evaluations ({summary["n_computed"]} computed in this session),
{h.get("generation", 0)} generations, {len(summary["front"])} Pareto designs, hypervolume
{_f(h.get("hypervolume", 0.0))}, {_f(summary["seconds"])} s.</p>
<p><b>{html.escape(convergence_line(summary.get("convergence") or {}))}</b></p>
{_plotly_front(summary)}
<h2>Convergence</h2><img src="hypervolume.png" alt="hypervolume">
<h2>Pareto front</h2><img src="pareto_front.png" alt="Pareto front">
<h2>Pareto designs</h2><table><tr>{head}</tr>{rows}</table>
{_chosen_html(summary)}
</body></html>"""


def _chosen_html(summary: dict[str, Any]) -> str:
    parts = []
    for label, d in summary.get("chosen", {}).items():
        objs = ", ".join(f"{k} = {_f(v)}" for k, v in d["objectives"].items())
        imgs = "".join(f'<img src="{html.escape(f)}" alt="{html.escape(f)}" width="640">'
                       for f in d.get("images", []))  # fmt: skip
        parts.append(f"<h3>Design {label}</h3><p>{objs}</p>{imgs}")
    return ("<h2>Chosen designs</h2>" + "".join(parts)) if parts else ""


def _f(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return f"{v:.5g}"
    return html.escape(str(v))


def chosen_designs(result) -> dict[str, int]:
    """Representative Pareto designs: A, best in the first objective; B, best in the
    second (as the reference's points A and B).

    Parameters
    ----------
    result : RunResult
        The result of an optimization run.

    Returns
    -------
    dict of str to int
        Label (``"A"``, and ``"B"`` when it is another design) to the index of the design
        in ``result.evaluations``; empty without Pareto designs.
    """
    front = result.front
    if not front:
        return {}
    out = {"A": min(front, key=lambda i: result.Z[i, 0])}
    if result.Z.shape[1] > 1:
        b = min(front, key=lambda i: result.Z[i, 1])
        if b != out["A"]:
            out["B"] = b
    return out


def write_chosen_designs(result, evaluator, out_dir: str | Path) -> list[Path]:
    """Levitation and unbalance-transient plots of the chosen designs (rotordynamic
    problems only: the evaluator must build configs).

    Parameters
    ----------
    result : RunResult
        The result of an optimization run.
    evaluator : Evaluator
        The run's evaluator; without a ``config`` method nothing is drawn.
    out_dir : str or pathlib.Path
        Existing folder to write the PNG files into.

    Returns
    -------
    list of pathlib.Path
        The files written: ``design_<label>_<stem>.png`` and
        ``design_<label>_<stem>_channels.png`` for the stems ``levitation`` and
        ``unbalance_transient``, for each phase whose config has a ``transient`` table
        (and, for the operating phase, unbalances).  The transients are recomputed.
    """
    from ..analysis import transient as trn
    from ..results import transient_section
    from ..system.model import build_system
    from . import plots

    if not hasattr(evaluator, "config"):
        return []
    out = Path(out_dir)
    files = []
    for label, i in chosen_designs(result).items():
        x = [float(v) for v in result.X[i]]
        for phase, study_fn, fig_fn, stem in (
            ("levitation", trn.levitation, plots.levitation_figure, "levitation"),
            ("operation", trn.unbalance_transient, plots.unbalance_transient_figure,
             "unbalance_transient"),
        ):  # fmt: skip
            cfg = evaluator.config(x, phase)
            if cfg.transient is None or (phase == "operation" and not cfg.unbalances):
                continue
            system = build_system(cfg)
            sec = transient_section(study_fn(system))
            files.append(save_figure(fig_fn(sec), out / f"design_{label}_{stem}.png"))
            title = f"design {label}: actuator channels ({stem.replace('_', ' ')})"
            fig = plots.transient_channels_figure(sec, title)
            files.append(save_figure(fig, out / f"design_{label}_{stem}_channels.png"))
    return files
