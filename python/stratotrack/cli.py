"""Command line: ``stratotrack paper --out DIR [--t-final S] [--dt S] [--integrator rk4|adaptive]``.

Runs the paper's cases (the I&I controller ii with gain sets A and B, PID in every output mode) on the paper's
helix scenario, with a progress bar per case, and writes the figures (PNG and PDF),
``summary.json`` and ``summary.md`` to ``DIR``. A case that diverges is reported as
"diverged at t = ..." and the others carry on. See ``docs/reproduction.md``.

Exit status: 0 when the pipeline ran (diverging PID modes are an expected outcome), 1 when an
adaptive case failed, 2 on a usage or configuration error. The options and the output folder
(``--out``: a directory that can be created and written) are checked before anything is
simulated; an error is one line naming the option.
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, List, Optional

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    from ._core import __version__
    from .experiments.paper import CASES, DEFAULT_RECORD_DT_S, DEPRECATED_CASES

    parser = argparse.ArgumentParser(
        prog="stratotrack",
        description="Closed-loop simulation of stratospheric-airship trajectory tracking "
                    "(non-certainty-equivalence adaptive controller and PID baseline).",
    )
    parser.add_argument("--version", action="version", version=f"stratotrack {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    p = sub.add_parser(
        "paper",
        help="reproduce the paper's simulation section (Figs. 2-11, energy, PID comparison)",
        description="Run gain set A, gain set B and the PID baseline (every output mode) on the "
                    "paper's helix scenario and write figures, summary.json and summary.md.",
    )
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    p.add_argument("--t-final", type=float, default=100.0, metavar="S",
                   help="simulated horizon in s (default: 100)")
    p.add_argument("--dt", type=float, default=1e-3, metavar="S", help="RK4 step in s (default: 0.001)")
    p.add_argument("--record-dt", type=float, default=DEFAULT_RECORD_DT_S, metavar="S",
                   help=f"recording cadence in s, also the energy quadrature step (default: {DEFAULT_RECORD_DT_S:g})")
    p.add_argument("--integrator", choices=["rk4", "adaptive"], default="rk4",
                   help="rk4: fixed step --dt (default); adaptive: Tsitouras 5(4) with error control "
                        "(--rtol), recording every --record-dt")
    p.add_argument("--rtol", type=float, default=1e-8, metavar="TOL",
                   help="relative tolerance of --integrator adaptive (default: 1e-8)")
    p.add_argument("--cases", nargs="+", choices=list(CASES) + list(DEPRECATED_CASES), metavar="CASE",
                   help=f"run only these cases (default: all of {', '.join(CASES)})")
    p.add_argument("--no-pdf", action="store_true", help="write PNG figures only")
    p.add_argument("--no-figures", action="store_true", help="write the summaries only")
    p.add_argument("--jobs", type=_positive_int, default=None, metavar="N",
                   help="processes drawing the figures in parallel (default: 1)")
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.add_argument("-q", "--quiet", action="store_true", help="print nothing but errors")
    from .cli_study import add_subcommands

    add_subcommands(sub)
    return parser


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {n}")
    return n


#: The option behind each run argument, to name what the user typed in an error.
_OPTION_OF = {"t_final_s": "--t-final", "dt_s": "--dt", "record_every": "--record-dt", "record_dt_s": "--record-dt"}


def _option_error(e: Any, args: argparse.Namespace) -> str:
    """A ConfigurationError about a run argument, told in terms of the option given."""
    opt = _OPTION_OF.get(getattr(e, "param", None) or "")
    if opt is None:
        return str(e)
    given = {"--t-final": args.t_final, "--dt": args.dt, "--record-dt": args.record_dt}[opt]
    derived = ""
    if e.param == "record_every":
        derived = f" (gives record_every = --record-dt / --dt = {args.record_dt / args.dt:.6g} steps)"
    return f"invalid {opt} {given:g}{derived}: {e.reason}"


def _check_run_options(args: argparse.Namespace) -> Optional[str]:
    """The run options as the simulator will see them, before anything runs."""
    from .run.args import check_memory, check_run_args
    from .errors import ConfigurationError
    from .experiments.paper import CASES, record_every_for

    longer = args.t_final > 0 and args.record_dt > args.t_final
    try:
        record_every = record_every_for(args.dt, args.record_dt)
        t_final_s, dt_s, record_every = check_run_args(args.t_final, args.dt, record_every)
        n_cases = len(args.cases) if args.cases else len(CASES)
        check_memory(n_cases, t_final_s, dt_s, record_every)
    except (ConfigurationError, OverflowError) as e:
        if isinstance(e, OverflowError):
            return f"invalid --record-dt {args.record_dt:g} / --dt {args.dt:g}: too large a ratio"
        return _option_error(e, args)
    if longer:  # the figures would have two samples: t = 0 and --t-final
        return (f"invalid --record-dt {args.record_dt:g}: longer than --t-final {args.t_final:g} (the figures "
                "would hold only t = 0 and the final state); use --record-dt <= --t-final")
    return None


def _paper(args) -> int:
    from .cli_checks import check_out_dir
    from .errors import ConfigurationError
    from .experiments.paper import reproduce
    from .experiments.report import outcome

    problem = _check_run_options(args) or check_out_dir(args.out)
    if problem is not None:
        print(f"stratotrack paper: error: {problem}", file=sys.stderr)
        return 2

    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    formats = () if args.no_figures else (("png",) if args.no_pdf else ("png", "pdf"))

    def on_done(run):
        # the verdict (converges or not) is the summary's, printed in the table below
        if run.error is None:
            c = run.result
            say(f"{run.name}: completed, {c.t[-1]:g} s simulated in {c.wall_time_s:.2f} s")
        else:
            say(f"{run.name}: {run.status_text}")

    start = time.perf_counter()
    try:
        integrator = None
        if args.integrator != "rk4":  # "adaptive"
            from .run.integrators import Adaptive

            integrator = Adaptive(rtol=args.rtol, record_dt_s=args.record_dt)
        summary = reproduce(args.out, t_final_s=args.t_final, dt_s=args.dt, record_dt_s=args.record_dt,
                            formats=formats, progress=not (args.no_progress or args.quiet),
                            cases=args.cases, on_done=on_done, jobs=args.jobs, integrator=integrator)
    except ConfigurationError as e:
        print(f"stratotrack paper: error: {_option_error(e, args)}", file=sys.stderr)
        return 2
    cases = summary["cases"]
    say("")
    say(f"{'case':<18} {'outcome':<17} {'pos err (m)':>12} {'att err (rad)':>13} {'band from':>10} "
        f"{'E(u) 0-10s':>11} {'E(tau)':>10}")
    for name, c in cases.items():
        tb = c["band"]["t_enter_both_s"]
        en = c["energy"]
        say(f"{name:<18} {outcome(c):<17} {c['final']['position_error_m']:>12.4g} "
            f"{c['final']['attitude_error_rad']:>13.4g} {('-' if tb is None else f'{tb:.3g} s'):>10} "
            f"{en['u']:>11.4g} {en['tau']:>10.4g}" + ("" if en["complete"] else f"  (E over 0-{en['t_end_s']:.3g} s only)"))
    say(f"paper: E = {summary['paper']['energy_ii']:.4g} (ii), {summary['paper']['energy_pid']:.4g} (PID)")
    for mode, v in summary["pid_modes"].items():
        say(f"PID mode {mode}: {v['text']}")
    say(f"wrote {len(summary['files'])} files to {args.out} in {time.perf_counter() - start:.1f} s "
        f"(summary.md, summary.json, figures)")
    failed = [n for n, c in cases.items() if c["controller"]["adaptive"] and c["status"] != "ok"]
    if failed:
        print(f"stratotrack paper: adaptive case(s) failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    """Entry point of the ``stratotrack`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command == "paper":
        if not (args.t_final > 0) or not (args.dt > 0) or not (args.record_dt > 0):
            parser.error("--t-final, --dt and --record-dt must be positive")
        return _paper(args)
    if args.command in ("run", "study"):
        from .cli_study import dispatch

        return dispatch(args)
    parser.print_help()
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
