"""Command line: thin layer that parses, loads, calls the API and saves.

Exit codes: 0 success, 2 bad input (config, paths, arguments), 1 internal error.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .config import ConfigError, example_names, example_text, load_config, problem_names

__all__ = ["main"]


class UsageError(Exception):
    """Bad input that is not a config problem (missing folder, unknown example)."""


def _out_dir(given: str | None, name: str) -> Path:
    """The output folder, checked before any work: ``--out``, or ``out/NAME`` where NAME
    must be a plain folder name (a config or problem name cannot write outside ``out/``)."""
    if given is None:
        if Path(name).name != name or name in ("", ".", "..") or "\\" in name:
            raise UsageError(
                f"name = {name!r} cannot be a folder name under out/ (no path separators or "
                "'..'); rename it or give --out"
            )
        out = Path("out") / name
    else:
        out = Path(given)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out {out}: exists and is not a folder")
    _probe(out, "--out" if given is not None else "the output folder")
    return out


def _probe(out: Path, what: str) -> None:
    """Refuse (UsageError) an output folder that cannot be written, before any work: the
    missing folders are made, 4 KiB written to a probe file and synced (a full file
    system fails here), and everything this made is removed again (read-only, /proc, no
    space: each named with the path)."""
    missing, p = [], out
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    made: list[Path] = []
    try:
        for d in reversed(missing):
            d.mkdir()
            made.append(d)
        probe = out / f".ambopt-probe-{os.getpid()}"
        try:
            with open(probe, "wb") as f:
                f.write(b"\0" * 4096)
                f.flush()
                os.fsync(f.fileno())
        finally:
            probe.unlink(missing_ok=True)
    except OSError as exc:
        raise UsageError(f"{what} {out}: cannot be written ({exc.strerror or exc})") from None
    finally:
        for d in reversed(made):
            try:
                d.rmdir()
            except OSError:
                pass


def _cmd_analyze(args: argparse.Namespace) -> int:
    from .api import analyze
    from .report import render, write_results

    cfg = load_config(args.config)
    _warn(cfg)
    out = _out_dir(args.out, cfg.name)
    t0 = time.perf_counter()
    print(f"analyzing {cfg.name} ({cfg.n_nodes} nodes) ...", flush=True)

    def step(what: str) -> None:
        print(f"  [{time.perf_counter() - t0:7.1f} s] {what}", flush=True)

    res = analyze(cfg, on_step=step).to_dict()
    write_results(res, out)
    files = render(res, out)
    dt = time.perf_counter() - t0
    modal = res["modal"]
    freqs = ", ".join(f"{f:.2f}" for f in modal["natural_frequencies_hz"][:6])
    print(f"  rotor mass {res['rotor']['mass_kg']:.2f} kg, length {res['rotor']['length_m']:.3f} m")
    print(f"  modes at {modal['speed_rpm']:.0f} rpm (Hz): {freqs}; {modal['stability']}")
    print(f"  wrote {out / 'results.json'} and {len(files)} files in {dt:.1f} s")
    print(f"  report: {out / 'report.html'}")
    return 0


def _warn(cfg) -> None:
    from .checks import warnings_of

    for w in warnings_of(cfg):
        print(f"warning: {w}", file=sys.stderr)


def _is_problem_file(path: str) -> bool:
    """Whether a TOML file is an optimization problem (it has variables or objectives);
    a file that cannot be read or parsed is left to the config loader's messages."""
    import tomllib

    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False
    return "variables" in data or "objectives" in data


def _cmd_validate(args: argparse.Namespace) -> int:
    if _is_problem_file(args.config):  # checked as `optimize` loads it, no design evaluated
        from .optimize.problem import load_problem

        prob, base = load_problem(args.config)
        print(f"{args.config}: valid problem ({prob.name}: {prob.n_var} variables, "
              f"{len(prob.objectives)} objectives, {len(prob.constraints)} constraints; "
              f"base {base})")  # fmt: skip
        return 0
    cfg = load_config(args.config)
    _warn(cfg)
    print(f"{args.config}: valid ({cfg.name}: {cfg.n_nodes} nodes, {len(cfg.bearings)} bearings)")
    return 0


def _cmd_example(args: argparse.Namespace) -> int:
    if args.list or not args.name:
        for n in example_names():
            print(n)
        if args.list:
            for n in problem_names():
                print(f"{n}  (optimization problem: ambopt optimize)")
        return 0
    try:
        text = example_text(args.name)
    except KeyError as exc:
        raise UsageError(str(exc.args[0])) from None
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text, encoding="utf-8")
        print(f"wrote {args.out}")
    else:
        sys.stdout.write(text)
    return 0


def _cmd_report(args: argparse.Namespace) -> int:
    from .report import read_results, render

    d = Path(args.dir)
    if not (d / "results.json").is_file():
        raise UsageError(f"{d}: no results.json here (run `ambopt analyze CONFIG --out {d}`)")
    files = render(read_results(d), d)
    print(f"rendered {len(files)} files in {d}; report: {d / 'report.html'}")
    return 0


#: what must be the same in this process and on every Dask worker: ambopt and the
#: numerical libraries (a study's numbers would otherwise depend on which worker computed
#: a design) and Dask's own transport (a mismatch fails in the pickling, obscurely)
CLUSTER_PACKAGES = ("ambopt", "numpy", "scipy", "numba", "pydantic", "dask", "distributed",
                    "cloudpickle", "msgpack")  # fmt: skip


def check_cluster_versions(client: Any, here: dict[str, str | None] | None = None) -> None:
    """Refuse a Dask cluster whose workers run other versions than this process.

    Parameters
    ----------
    client : distributed.Client
        The connected client.
    here : dict, optional
        This process's versions (package → version; ``python`` as major.minor): default
        the installed ones, as Dask reports them.

    Raises
    ------
    UsageError
        Naming each package that differs (or is missing) on a worker, the worker, its
        version and this process's.
    """
    got = client.get_versions(packages=list(CLUSTER_PACKAGES))

    def wanted(info: dict | None) -> dict[str, str | None]:
        pk = dict((info or {}).get("packages") or {})
        py = pk.get("python")
        out = {k: pk.get(k) for k in CLUSTER_PACKAGES}
        out["python"] = ".".join(str(py).split(".")[:2]) if py else None
        return out

    mine = here if here is not None else wanted(got["client"])
    problems = []
    for addr, info in sorted(got["workers"].items()):
        theirs = wanted(info)
        for pkg, v in sorted(mine.items()):
            if theirs.get(pkg) != v:
                problems.append(f"{pkg} {theirs.get(pkg) or 'missing'} on worker {addr} "
                                f"(here {v or 'missing'})")  # fmt: skip
    if problems:
        raise UsageError("--scheduler: the workers must run the versions this process runs "
                         "(a study's numbers would depend on the worker): "
                         + "; ".join(problems))  # fmt: skip


def _executor(args: argparse.Namespace):
    """The evaluation executor: Dask (--scheduler), a process pool (--workers > 1) or
    inline.  Returns (executor, renew, close): ``renew`` replaces a broken pool (None when
    the executor heals itself or cannot break), ``close`` ends whichever is current."""
    from .optimize.run import InlineExecutor

    if args.scheduler:
        try:
            from dask.distributed import Client
        except ImportError:
            raise UsageError("--scheduler needs dask[distributed] (pip install "
                             "'ambopt[cluster]')") from None  # fmt: skip
        client = Client(args.scheduler)
        try:
            check_cluster_versions(client)
        except BaseException:
            client.close()
            raise
        # impure tasks: a resubmitted design is a new task (with the default pure=True
        # Dask would hand back the failed future of the same key)
        return client.get_executor(pure=False), None, client.close
    workers = 1 if args.workers is None else args.workers  # >= 1: checked by argparse
    if workers == 1:
        return InlineExecutor(), None, lambda: None
    from .optimize.workers import LocalPool

    pool = LocalPool(workers)
    return pool.current, pool.renew, pool.close


class _Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread like Ctrl-C, so that both stop a run the same way
    (every finished evaluation is already stored)."""


def _on_sigterm(signum, frame) -> None:
    raise _Terminated


def _cmd_optimize(args: argparse.Namespace) -> int:
    from .optimize.problem import load_problem
    from .optimize.run import ExecutorFailedError, make_evaluator, run_optimization
    from .optimize.store import StoreError
    from .report.optimization import convergence_line, write_run

    prob, base = load_problem(args.problem)  # --population, --generations: argparse checks
    out = _out_dir(args.out, prob.name)
    initial = None
    if args.initial:
        from .optimize.initial import InitialDesignError, read_initial

        if (args.algorithm or prob.algorithm.name) == "surrogate":
            raise UsageError("--initial works with nsga2 and ncga: the surrogate search "
                             "starts from its own Latin hypercube")  # fmt: skip
        try:
            initial = read_initial(args.initial, prob, args.population or prob.algorithm.population)
        except InitialDesignError as exc:
            raise UsageError(str(exc)) from None
    evaluator = make_evaluator(prob, base)
    executor, renew, close = _executor(args)
    gens = args.generations or prob.algorithm.generations
    tty = sys.stderr.isatty()
    from .optimize.problem import TerminationConfig

    crit = prob.termination or TerminationConfig()
    window = crit.window
    if prob.termination is not None or args.until_converged:
        unit = "iterations" if (args.algorithm or prob.algorithm.name) == "surrogate" else (
            "generations")  # fmt: skip
        cap = "the budget" if unit == "iterations" else f"cap {gens}"
        print(
            f"stopping when the archive's hypervolume grows by less than "
            f"{100 * crit.tolerance:g} % over {window} {unit} ({cap})",
            flush=True,
        )

    def progress(done: int, total: int) -> None:
        if tty:
            bar = "#" * int(30 * done / max(total, 1))
            print(f"\r  [{bar:<30}] {done}/{total}", end="", file=sys.stderr, flush=True)

    surrogate = (args.algorithm or prob.algorithm.name) == "surrogate"
    if surrogate:
        from .optimize.surrogate import with_budget

        budget = with_budget(
            prob.algorithm.surrogate, args.population or prob.algorithm.population, gens
        ).evaluations

    def generation(info: dict) -> None:
        if tty:
            print("\r" + " " * 50 + "\r", end="", file=sys.stderr)
        if info.get("note"):
            print(f"note: {info['note']}", flush=True)
        head = (f"iteration {info['generation'] - 1:3d}, {info['evaluations']}/{budget} true"
                if surrogate else f"gen {info['generation']:4d}/{gens}: "
                f"{info['evaluations']}")  # fmt: skip
        change = info.get("hypervolume_change")
        grew = (f"{100 * change:+.2f} % over {window}" if change is not None
                else f"window {window}")  # fmt: skip
        print(
            f"{head} evaluations "
            f"({info['computed']} computed), {info['feasible']} feasible, front "
            f"{info['front']}, hypervolume {info['hypervolume']:.4f}; archive "
            f"{info['archive_front']}, {info['archive_hypervolume']:.4f} ({grew}); "
            f"{info['seconds']:.1f} s",
            flush=True,
        )

    print(f"optimizing {prob.name} ({len(prob.variables)} variables, {len(prob.objectives)} "
          f"objectives) into {out}", flush=True)  # fmt: skip
    try:
        result = run_optimization(
            prob, evaluator, out, executor, algorithm=args.algorithm,
            population=args.population, generations=args.generations, seed=args.seed,
            resume=args.resume, renew=renew, on_progress=progress, on_generation=generation,
            initial=initial, until_converged=args.until_converged,
        )  # fmt: skip
    except (FileExistsError, StoreError) as exc:
        raise UsageError(str(exc)) from None
    except ValueError as exc:
        if str(exc).startswith("resume"):
            raise UsageError(str(exc)) from None
        raise
    except ExecutorFailedError as exc:
        print(f"ambopt: {exc}; every finished evaluation is stored in {out}: continue with "
              "--resume", file=sys.stderr)  # fmt: skip
        return 1
    except KeyboardInterrupt:
        close()
        again = f"ambopt optimize {args.problem} --out {out} --resume"
        print(f"ambopt: stopped; every finished evaluation is stored in {out}: continue with "
              f"`{again}`", file=sys.stderr)  # fmt: skip
        raise
    finally:
        close()
    files = write_run(result, out, evaluator)
    print(f"  {convergence_line(result.convergence)}", flush=True)
    print(f"  {len(result.front)} Pareto designs; wrote {len(files)} files; "
          f"report: {out / 'report.html'}")  # fmt: skip
    return 0


def _cmd_stages(args: argparse.Namespace) -> int:
    from . import pipeline

    run = None
    if args.config:
        run = set(pipeline.asked(load_config(args.config)))
    for s in pipeline.STAGES:
        mark = "" if run is None else ("[runs] " if s.name in run else "[not asked] ")
        needs = f" (needs {', '.join(s.needs)})" if s.needs else ""
        print(f"{mark}{s.name}{needs}")
        if s.fails:
            print(f"    fails: {s.fails}")
        if args.keys:
            for k, kind in s.keys.items():
                print(f"    {k}  [{kind}]")
        elif s.keys:
            print(f"    {len(s.keys)} keys (--keys lists them)")
    return 0


def _int_in(lo: int, hi: int):
    """An argparse type: an integer in lo..hi, refused as ``argument --NAME: ...``."""

    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f"{v} is outside {lo}..{hi}")
        return v

    return parse


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="ambopt",
        description="Model, simulate and optimize flexible rotors on active magnetic bearings.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("analyze", help="analyze a config: results.json, plots, report.html")
    a.add_argument("config", help="TOML config file")
    a.add_argument("--out", help="output folder (default out/NAME)")
    a.set_defaults(func=_cmd_analyze)
    v = sub.add_parser("validate", help="check a config; exit 0, or list every problem, exit 2")
    v.add_argument("config")
    v.set_defaults(func=_cmd_validate)
    e = sub.add_parser("example", help="write a shipped example config")
    e.add_argument("name", nargs="?")
    e.add_argument("--out", help="file to write (default: standard output)")
    e.add_argument("--list", action="store_true", help="list the shipped examples")
    e.set_defaults(func=_cmd_example)
    o = sub.add_parser("optimize", help="run a multi-objective design optimization")
    o.add_argument("problem", help="problem TOML file")
    o.add_argument("--out", help="run folder (default out/NAME)")
    o.add_argument("--resume", action="store_true", help="continue the run in --out")
    o.add_argument("--workers", type=_int_in(1, 1024),
                   help="local worker processes (default 1)")  # fmt: skip
    o.add_argument("--scheduler", help="Dask scheduler address (cluster runs)")
    o.add_argument("--seed", type=_int_in(0, 2**32 - 1))
    o.add_argument("--algorithm", choices=["nsga2", "ncga", "surrogate"])
    o.add_argument("--population", type=_int_in(4, 10000))
    o.add_argument(
        "--generations",
        type=_int_in(1, 100000),
        help="generations (with a stopping criterion: the cap)",
    )
    o.add_argument(
        "--until-converged",
        action="store_true",
        help="stop when the archive's hypervolume has converged ([termination] "
        "of the problem, default: below 0.1 %% growth over 20 generations)",
    )
    o.add_argument("--initial", metavar="CSV",
                   help="start the first population from these designs (a column per design "
                        "variable, as an earlier run's pareto.csv), the rest random")  # fmt: skip
    o.set_defaults(func=_cmd_optimize)
    s = sub.add_parser("stages", help="list the analysis stages and the results keys they produce")
    s.add_argument("config", nargs="?", help="mark the stages this config asks for")
    s.add_argument("--keys", action="store_true", help="list each stage's keys and kinds")
    s.set_defaults(func=_cmd_stages)
    r = sub.add_parser("report", help="(re)render plots and report.html from a results folder")
    r.add_argument("dir")
    r.set_defaults(func=_cmd_report)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the `ambopt` command; returns the exit code.

    Parameters
    ----------
    argv : sequence of str, optional
        The command line arguments without the program name, e.g.
        ``["analyze", "rotor.toml"]``; None takes ``sys.argv[1:]``.

    Returns
    -------
    int
        0 on success, 1 for an internal error (or a stopped optimization executor), 2 for
        bad input, 130 when interrupted and 143 when terminated.  argparse itself exits
        (``SystemExit``) on bad arguments.
    """
    args = _parser().parse_args(argv)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _on_sigterm) if main_thread else None
    try:
        return int(args.func(args))
    except ConfigError as exc:
        print(exc.report(), file=sys.stderr)
        return 2
    except UsageError as exc:
        print(f"ambopt: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # a model that cannot be built from valid-looking input
        if os.environ.get("AMBOPT_DEBUG"):
            raise
        print(f"ambopt: cannot build or analyse the model: {exc}", file=sys.stderr)
        return 2
    except _Terminated:
        print("ambopt: terminated", file=sys.stderr)
        return 143  # 128 + SIGTERM
    except KeyboardInterrupt:
        print("ambopt: interrupted", file=sys.stderr)
        return 130  # 128 + SIGINT
    except Exception as exc:  # an internal error: say so plainly, traceback on request
        if os.environ.get("AMBOPT_DEBUG"):
            raise
        print(
            f"ambopt: internal error: {type(exc).__name__}: {exc}\n"
            "(set AMBOPT_DEBUG=1 for the traceback, and please report it)",
            file=sys.stderr,
        )
        return 1
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
