"""Command line of studies: ``stratotrack run scenario.toml --out DIR`` (one run: figure,
summary, CSV and NPZ) and ``stratotrack study study.toml --out DIR [--scheduler ADDRESS |
--workers N]`` (the dataset, summary tables and plots). Exit status 0 when the run or the
study completed (failed runs of a study are results, not errors), 1 when ``run``'s simulation
failed, 2 on a usage or configuration error."""

from __future__ import annotations

import json
import math
import os
import shutil
import sys
import time
from typing import Any, Dict, Optional

__all__ = ["add_subcommands", "dispatch", "study_summary"]


def add_subcommands(sub) -> None:
    """Register ``run`` and ``study`` on an argparse subparsers object."""
    p = sub.add_parser("run", help="simulate one scenario file",
                       description="Run one scenario (TOML) and write overview.png, summary.json, result.csv "
                                   "and result.npz to DIR. A [run] table in the file (t_final_s, dt_s, "
                                   "record_every) sets the run; the options override it.")
    p.add_argument("scenario", metavar="SCENARIO.toml")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--t-final", type=float, default=None, metavar="S",
                   help="simulated horizon in s (default: the file's [run] t_final_s, else 100)")
    p.add_argument("--dt", type=float, default=None, metavar="S",
                   help="RK4 step in s (default: the file's [run] dt_s, else 0.001)")
    p.add_argument("--record-every", type=int, default=None, metavar="N",
                   help="record every N steps (default: the file's [run] record_every, else 100)")
    p.add_argument("--no-figures", action="store_true", help="write no figure")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")

    p = sub.add_parser("study", help="run a study file (sweep or Monte-Carlo), locally or on Dask, or a "
                                     "built-in study (stratosphere)",
                       description="Run a study (TOML) and write its dataset, summary.md, summary.json and "
                                   "plots to DIR. A name that is not an existing file and names a built-in "
                                   f"study ({', '.join(BUILTIN_STUDIES)}) runs that study instead.")
    p.add_argument("study", metavar="STUDY.toml|NAME")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--scheduler", metavar="ADDRESS", help="address of a running Dask scheduler (tcp://host:8786)")
    g.add_argument("--workers", type=int, metavar="N", help="start a local Dask cluster of N worker processes")
    p.add_argument("--no-plots", action="store_true", help="write no figure (overrides outputs.plots)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    b = p.add_argument_group("built-in studies only")
    b.add_argument("--t-final", type=float, default=None, metavar="S",
                   help="simulated horizon in s (stratosphere: 1800)")
    b.add_argument("--dt", type=float, default=None, metavar="S", help="RK4 step in s (stratosphere: 0.02)")
    b.add_argument("--seed", type=int, default=None, metavar="N", help="turbulence seed (stratosphere: 0)")


#: Studies that ``stratotrack study NAME`` runs without a file: name -> description.
BUILTIN_STUDIES = {"stratosphere": "every controller on the stratosphere scenario: ideal vs limits vs limits + wind"}


def _builtin(args) -> int:
    from .cli_checks import check_destinations, check_run_options, short_status
    from .config.presets import STRATOSPHERE_GAINS
    from .errors import ConfigurationError
    from .experiments.stratosphere_study import (CONFIGURATIONS, DEFAULT_DT_S, DEFAULT_RECORD_DT_S, DEFAULT_T_FINAL_S,
                                                 _record_every, figure_names, run_stratosphere_study)

    say = _say(args)
    if args.scheduler or args.workers:
        print(f"stratotrack study: error: the built-in study {args.study} runs locally (no --scheduler/--workers)",
              file=sys.stderr)
        return 2
    t_final = DEFAULT_T_FINAL_S if args.t_final is None else args.t_final
    dt = DEFAULT_DT_S if args.dt is None else args.dt
    seed = 0 if args.seed is None else args.seed
    names = ("--t-final" if args.t_final is not None else "--t-final {v} (the default)",
             "--dt" if args.dt is not None else "--dt {v} (the default)",
             f"record_every = {{v}} (= {DEFAULT_RECORD_DT_S:g} s / --dt)")
    # the options first, then what is derived from them (record_every = 1 s / dt), then the
    # files: nothing is simulated before every check has passed
    problem = check_run_options(t_final, dt, 1, n_runs=0, names=names)
    if problem is None:
        problem = check_run_options(t_final, dt, _record_every(dt, DEFAULT_RECORD_DT_S),
                                    n_runs=len(STRATOSPHERE_GAINS) * len(CONFIGURATIONS), names=names,
                                    derived_every=True)
    if problem is None:
        problem = check_destinations(args.out, ("summary.json", "summary.md") + (
            () if args.no_plots else figure_names()))
    if problem is not None:
        print(f"stratotrack study: error: {problem}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    try:
        s = run_stratosphere_study(args.out, t_final_s=t_final, dt_s=dt, seed=seed, figures=not args.no_plots)
    except ConfigurationError as e:
        print(f"stratotrack study: error: {e}", file=sys.stderr)
        return 2

    def g(v):
        return "-" if v is None else f"{v:.4g}"

    for c, case in s["cases"].items():
        for k in s["configurations"]:
            m = case[k]
            say(f"{c:<4} {k:<12} {short_status(m['status'], 30):<30} final {g(m['final_position_error_m'])} m, "
                f"RMS 2nd half {g(m['rms_position_error_second_half_m'])} m, peak {g(m['peak_position_error_m'])} m")
    say(f"stratosphere: wrote {len(s['files'])} files to {args.out} in {time.perf_counter() - start:.1f} s")
    return 0


def _say(args):
    return (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))


def _run_values(args, settings, given, path):
    """t_final_s, dt_s, record_every and the name of each one's source (the option given, the
    file's [run] key, or the option's default) for error messages."""
    out, names = [], []
    for attr, key, option, default in (("t_final", "t_final_s", "--t-final", 100.0), ("dt", "dt_s", "--dt", 1e-3),
                                       ("record_every", "record_every", "--record-every", 100)):
        v = getattr(args, attr)
        if v is not None:
            out.append(v)
            names.append(option)
        elif key in given:
            out.append(getattr(settings, key))
            names.append(f"{key} = {{v}} ([run] of {path})")
        else:
            out.append(default)
            names.append(f"{option} {{v}} (the default)")
    return out, tuple(names)


_RUN_FILES = ("scenario.toml", "result.csv", "result.npz", "summary.json")


def _run(args) -> int:
    from .cli_checks import check_destinations, check_run_options
    from .errors import ConfigurationError
    from .run.simulator import Simulator
    from .study.spec import load_scenario_with_run

    say = _say(args)
    try:
        scn, settings, given = load_scenario_with_run(args.scenario)
    except ConfigurationError as e:
        print(f"stratotrack run: error: {e}", file=sys.stderr)
        return 2
    (t_final, dt, every), names = _run_values(args, settings, given, args.scenario)
    files = _RUN_FILES + (() if args.no_figures else ("overview.png",))
    problem = check_run_options(t_final, dt, every, names=names) or check_destinations(args.out, files)
    if problem is not None:
        print(f"stratotrack run: error: {problem}", file=sys.stderr)
        return 2
    err: Any = None
    res: Any
    try:
        res = Simulator(scn).run(t_final, dt, every, progress=not args.quiet)
    except ConfigurationError as e:
        print(f"stratotrack run: error: {e}", file=sys.stderr)
        return 2
    except (Exception, KeyboardInterrupt) as e:  # a SimulationError or Ctrl-C: keep what was recorded
        res, err = getattr(e, "partial", None), e
        if res is None:
            raise
    _write_run(args, scn, res)
    summary = res.summary()
    fe = summary.get("final_position_error_m")
    fe_text = "-" if fe is None or not math.isfinite(fe) else f"{fe:#.4g}"
    say(f"{scn.name}: {res.status}; final position error {fe_text} m; wrote {args.out}")
    if isinstance(err, KeyboardInterrupt):
        print(f"stratotrack run: interrupted; wrote what was recorded to {args.out}", file=sys.stderr)
        return 130
    if err is not None:
        print(f"stratotrack run: the run stopped: {err}", file=sys.stderr)
        return 1
    return 0


def _write_run(args, scn, res) -> None:
    with open(os.path.join(args.out, "scenario.toml"), "w") as f:
        f.write(scn.to_toml())
    res.to_csv(os.path.join(args.out, "result.csv"))
    res.to_npz(os.path.join(args.out, "result.npz"))
    summary = {k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in res.summary().items()}
    summary["wall_time_s"] = res.wall_time_s
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    if not args.no_figures:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig = res.plot()
        fig.savefig(os.path.join(args.out, "overview.png"), dpi=110)
        plt.close(fig)


def study_summary(ds) -> Dict[str, Any]:
    """Status counts and min / median / max of every scalar metric over the successful runs."""
    import numpy as np

    status = ds["status"].values.ravel().astype(str)
    names, counts = np.unique(status, return_counts=True)
    ok = ds["success"].values.ravel()
    stats = {}
    for name, da in ds.data_vars.items():
        if da.dims != ds["status"].dims or da.dtype.kind != "f" or name == "wall_time_s":
            continue
        v = da.values.ravel()[ok]
        v = v[np.isfinite(v)]
        stats[name] = {"units": da.attrs.get("units", ""), "finite_runs": int(v.size),
                       **({"min": float(v.min()), "median": float(np.median(v)), "max": float(v.max())}
                          if v.size else {"min": None, "median": None, "max": None})}
    return {"runs": int(status.size), "succeeded": int(ok.sum()), "status": dict(zip(names.tolist(), counts.tolist())),
            "dims": {d: int(n) for d, n in ds["status"].sizes.items()}, "metrics": stats}


def _markdown(name: str, s: Dict[str, Any], seconds: float) -> str:
    lines = [f"# Study {name}", "",
             f"{s['runs']} runs on {' x '.join(f'{d} ({n})' for d, n in s['dims'].items())}: "
             f"{s['succeeded']} succeeded ({100.0 * s['succeeded'] / max(s['runs'], 1):.1f} %), "
             f"{seconds:.1f} s wall.", "", "| status | runs |", "| --- | ---: |"]
    lines += [f"| {k} | {v} |" for k, v in s["status"].items()]
    lines += ["", "Metrics over the successful runs:", "", "| metric | units | runs | min | median | max |",
              "| --- | --- | ---: | ---: | ---: | ---: |"]
    def f(v):
        return "-" if v is None else f"{v:.4g}"

    for k, m in s["metrics"].items():
        lines.append(f"| {k} | {m['units']} | {m['finite_runs']} | {f(m['min'])} | {f(m['median'])} | {f(m['max'])} |")
    return "\n".join(lines) + "\n"


def _client(args):
    if args.scheduler:
        from distributed import Client

        return Client(args.scheduler), None
    if args.workers:
        import dask
        from distributed import Client, LocalCluster

        # Dask's statistical profiler samples every worker thread each 10 ms: a few % of CPU
        # that a study does not need (docs/scaling.md, measured throughput)
        with dask.config.set({"distributed.worker.profile.enabled": False}):
            cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                                   dashboard_address=":0")
        return Client(cluster), cluster
    return None, None


def _study(args) -> int:
    from .cli_checks import MAX_LOCAL_WORKERS, check_destinations
    from .errors import ConfigurationError
    from .study.io import write_dataset
    from .study.runner import split_traces
    from .study.spec import load_study

    if not os.path.exists(args.study) and args.study in BUILTIN_STUDIES:
        return _builtin(args)
    if args.t_final is not None or args.dt is not None or args.seed is not None:
        print("stratotrack study: error: --t-final, --dt and --seed apply to built-in studies "
              f"({', '.join(BUILTIN_STUDIES)}) only; a study file sets its own run settings", file=sys.stderr)
        return 2
    say = _say(args)
    if args.workers is not None and not 1 <= args.workers <= MAX_LOCAL_WORKERS:
        print(f"stratotrack study: error: invalid --workers {args.workers}: must be between 1 and "
              f"{MAX_LOCAL_WORKERS} on this machine (each worker is a process of about 100 MB); start a larger "
              "cluster apart and give its --scheduler", file=sys.stderr)
        return 2
    try:
        study = load_study(args.study)
    except ConfigurationError as e:
        print(f"stratotrack study: error: {e}", file=sys.stderr)
        return 2
    import importlib.util

    out = study.outputs
    for name in (out.dataset, out.traces if out.traces_every else ""):
        if name.endswith(".zarr") and importlib.util.find_spec("zarr") is None:
            print(f"stratotrack study: error: {name}: writing zarr needs the zarr package (pip install zarr)",
                  file=sys.stderr)
            return 2
    names = [out.dataset, "summary.json", "summary.md"] + ([out.traces] if out.traces_every else [])
    if os.path.abspath(args.study) != os.path.abspath(os.path.join(args.out, "study.toml")):
        names.append("study.toml")
    problem = check_destinations(args.out, names)
    if problem is not None:
        print(f"stratotrack study: error: {problem}", file=sys.stderr)
        return 2
    try:
        client, cluster = _client(args)
    except (OSError, TimeoutError) as e:
        print(f"stratotrack study: error: cannot reach the Dask scheduler {args.scheduler}: {e}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    interrupted: Optional[BaseException] = None
    try:
        ds = study.execute(client=client, progress=not (args.no_progress or args.quiet))
    except KeyboardInterrupt as e:  # keep every finished run: write the partial dataset
        ds, interrupted = getattr(e, "partial", None), e
        if ds is None:
            raise
    except TimeoutError as e:
        print(f"stratotrack study: error: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # a lost cluster, ...: keep every finished run too
        ds, interrupted = getattr(e, "partial", None), e
        if ds is None:
            raise
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    seconds = time.perf_counter() - start
    metrics, traces = split_traces(ds)
    files = [write_dataset(metrics, os.path.join(args.out, out.dataset))]
    if traces is not None:
        files.append(write_dataset(traces, os.path.join(args.out, out.traces)))
    summary = study_summary(ds)
    summary["wall_time_s"] = seconds
    with open(os.path.join(args.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write(_markdown(study.name, summary, seconds))
    if interrupted is not None:
        if "study.toml" in names:
            shutil.copyfile(args.study, os.path.join(args.out, "study.toml"))
        if isinstance(interrupted, KeyboardInterrupt):
            print(f"stratotrack study: {interrupted}; wrote the finished runs to {args.out}", file=sys.stderr)
            return 130
        print(f"stratotrack study: error: the study stopped ({type(interrupted).__name__}: {interrupted}); wrote "
              f"the finished runs to {args.out}", file=sys.stderr)
        return 1
    shutil.copyfile(args.study, os.path.join(args.out, "study.toml")) if os.path.abspath(args.study) != \
        os.path.abspath(os.path.join(args.out, "study.toml")) else None
    files += [os.path.join(args.out, n) for n in ("summary.json", "summary.md", "study.toml")]
    if out.plots and not args.no_plots:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from .plot.study_figures import plot_study

        figs: Dict[str, Any] = plot_study(ds)
        for name, fig in figs.items():
            path = os.path.join(args.out, f"{name}.png")
            fig.savefig(path, dpi=110)
            plt.close(fig)
            files.append(path)
    say(f"{study.name}: {summary['succeeded']}/{summary['runs']} runs succeeded in {seconds:.1f} s; "
        f"wrote {len(files)} files to {args.out}")
    return 0


def dispatch(args) -> int:
    """Run the ``run`` or ``study`` subcommand."""
    return _run(args) if args.command == "run" else _study(args)
