"""Reproduction of the paper's simulation section (Sect. 4, Figs. 2-11): run the cases,
compute the summary, write figures, ``summary.json`` and ``summary.md``.

``stratotrack paper --out DIR`` (:mod:`stratotrack.cli`) is a thin wrapper around
:func:`reproduce`; the steps are usable on their own::

    from stratotrack.experiments import paper
    runs = paper.run_cases(t_final_s=100.0)          # {name: CaseRun}
    summary = paper.summarize(runs)                  # plain, JSON-ready dict
    paper.write_outputs(runs, summary, "out/")       # figures, summary.json, summary.md

Cases (:data:`CASES`): the I&I adaptive controller (kind ``"ii"``) with gain set A (``"ii-A"``, Figs.
2-7) and B (``"ii-B"``, Figs. 8-9),
the PID baseline (Figs. 10-11) in each output mode of docs/model.md section 7 (the paper's figures
are reproduced with the default mode, ``"acceleration"``), and the certainty-equivalence
(Slotine-Li) baseline of docs/model.md section 13 with its tuned gains (case ``"ce"``; the summary's
``ce_comparison`` sets it against each ``"ii"`` case). A run that stops early (a
:class:`~stratotrack.SimulationError`) is kept with its partial result and reported as
"diverged at t = ...".

Metrics (all computed from the recorded arrays, see :func:`case_summary`):

* position error ``|z1[3:6]|`` (Euclidean, m) and attitude error ``max |z1[0:3]|`` (rad);
* band entry: the first recorded time after which the error stays inside the band (1 m,
  0.01 rad) up to the end of the run (``None`` if it is outside at the end, or the run stopped);
* energy ``E = int_0^T |s|^2 dt`` with T = 10 s for ``s = u`` and ``s = tau`` (the raw
  controller output), by :meth:`~stratotrack.SimulationResult.energy` over the dense recording.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..errors import SimulationError
from .report import verdict, summary_markdown, write_summary_json, write_summary_md  # noqa: F401 (re-exported)
from ..results.metrics import attitude_error, band_entry_time, position_error
from ..results.result import ACTUATOR_LABELS, ACTUATOR_UNITS, SimulationResult
from ..config.checks import warn_renamed
from ..config.controllers import AdaptiveGains, CEGains, PidGains
from ..config.controllers import PID_MODES
from ..config.presets import paper_scenario
from ..config.scenario import THETA_LABELS, Scenario
from ..plot.common import thin
from ..run.simulator import DEFAULT_DT_S, Simulator

__all__ = [
    "CASES",
    "PAPER_ENERGY",
    "PAPER_FIGURE_CASE",
    "DEFAULT_TIMES_S",
    "POSITION_BAND_M",
    "ATTITUDE_BAND_RAD",
    "CaseRun",
    "run_case",
    "run_cases",
    "band_entry_time",
    "case_summary",
    "summarize",
    "FIGURES",
    "write_figures",
    "write_summary_json",
    "write_summary_md",
    "write_outputs",
    "reproduce",
]

#: Case name -> scenario factory, in run order.
CASES: Dict[str, Callable[[], Scenario]] = {
    "ii-A": functools.partial(paper_scenario, "ii", gains="A"),
    "ii-B": functools.partial(paper_scenario, "ii", gains="B"),
    **{f"pid-{m}": functools.partial(paper_scenario, "pid", pid_mode=m) for m in PID_MODES},
    "ce": functools.partial(paper_scenario, "ce"),
}
#: The PID case drawn in the paper-style Figs. 10-11 (the default PID output mode).
PAPER_FIGURE_CASE = {"A": "ii-A", "B": "ii-B", "pid": "pid-acceleration"}
#: Former case names, read for one release (with a DeprecationWarning).
DEPRECATED_CASES = {"adaptive-A": "ii-A", "adaptive-B": "ii-B"}
#: Energy index E = int_0^10 |u|^2 dt printed in the paper (Sect. 4), by controller kind.
PAPER_ENERGY = {"ii": 4.334e9, "pid": 4.385e9}
PAPER_ENERGY_T_S = 10.0
POSITION_BAND_M = 1.0
ATTITUDE_BAND_RAD = 0.01
DEFAULT_TIMES_S: Tuple[float, ...] = (1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0)
#: Default recording cadence of the pipeline (s): dense enough for the energy quadrature.
DEFAULT_RECORD_DT_S = 0.01


@dataclass
class CaseRun:
    """One case of the pipeline: its scenario, the result (partial if the run stopped) and
    the error that stopped it (``None`` for a complete run)."""

    name: str
    scenario: Scenario
    result: SimulationResult
    error: Optional[SimulationError] = None
    t_final_s: float = float("nan")

    @property
    def diverged(self) -> bool:
        return self.error is not None

    @property
    def status_text(self) -> str:
        if self.error is None:
            return "ok"
        t = self.error.t_s if self.error.t_s is not None else self.result.t[-1]
        return f"diverged at t = {t:.4g} s ({type(self.error).__name__}: {self.error.state or self.error})"


def record_every_for(dt_s: float, record_dt_s: float = DEFAULT_RECORD_DT_S) -> int:
    """Steps between samples for a recording cadence of about ``record_dt_s`` seconds."""
    return max(1, int(round(record_dt_s / dt_s)))


def run_case(name: str, scenario: Optional[Scenario] = None, t_final_s: float = 100.0,
             dt_s: float = DEFAULT_DT_S, record_every: Optional[int] = None, progress=False,
             integrator=None) -> CaseRun:
    """Run one case; a :class:`SimulationError` is caught and kept with the partial result."""
    scn = scenario if scenario is not None else CASES[name]()
    rec = record_every if record_every is not None else record_every_for(dt_s)
    bar = _FinishingBar(name) if progress is True else progress
    try:
        res = Simulator(scn).run(t_final_s=t_final_s, dt_s=dt_s, record_every=rec, progress=bar,
                                 integrator=integrator)
        return CaseRun(name, scn, res, None, float(t_final_s))
    except SimulationError as e:
        if e.partial is None:  # pragma: no cover - the simulator always attaches it
            raise
        return CaseRun(name, scn, e.partial, e, float(t_final_s))
    finally:
        if isinstance(bar, _FinishingBar):
            bar.finish()


class _FinishingBar:
    """The text progress bar, closed with a newline even when the run stops early."""

    def __init__(self, label: str):
        from ..run.progress import ProgressBar

        self._bar = ProgressBar(label)
        self._done = self._total = 0
        self._closed = False

    def __call__(self, done: int, total: int) -> None:
        self._done, self._total = done, total
        self._closed = done >= total
        self._bar(done, total)

    def finish(self) -> None:
        if not self._closed and self._total and self._bar.tty:  # a plain log ends every line already
            self._bar._last = 0.0
            self._bar.stream.write("\n")
            self._bar.stream.flush()


def run_cases(t_final_s: float = 100.0, dt_s: float = DEFAULT_DT_S, record_every: Optional[int] = None,
              cases: Optional[Sequence[str]] = None, progress=False,
              on_done: Optional[Callable[[CaseRun], None]] = None, integrator=None) -> Dict[str, CaseRun]:
    """Run the paper's cases (default: all of :data:`CASES`). ``progress``: ``True`` for a
    text bar per case. ``on_done(run)`` is called after each case. ``integrator``: see
    :meth:`Simulator.run` (None: RK4 of ``dt_s``)."""
    names = list(CASES) if cases is None else list(cases)
    for i, n in enumerate(names):
        if n in DEPRECATED_CASES:
            warn_renamed(f"case {n!r}", repr(DEPRECATED_CASES[n]))
            names[i] = DEPRECATED_CASES[n]
    out: Dict[str, CaseRun] = {}
    for name in names:
        if name not in CASES:
            raise ValueError(f"invalid case = {name!r}: must be one of {list(CASES)}")
        run = run_case(name, None, t_final_s, dt_s, record_every, progress, integrator)
        out[name] = run
        if on_done is not None:
            on_done(run)
    return out


def _f(v) -> Optional[float]:
    """JSON-safe float (NaN/inf -> None)."""
    if v is None:
        return None
    v = float(v)
    return v if math.isfinite(v) else None


def _vec(a) -> List[Optional[float]]:
    return [_f(v) for v in np.asarray(a, dtype=float).ravel()]


def _controller_info(scn: Scenario) -> Dict[str, Any]:
    return scn.controller.describe()


def case_summary(run: CaseRun, times_s: Sequence[float] = DEFAULT_TIMES_S,
                 position_band_m: float = POSITION_BAND_M, attitude_band_rad: float = ATTITUDE_BAND_RAD,
                 energy_t_s: float = PAPER_ENERGY_T_S) -> Dict[str, Any]:
    """The metrics of one case as a JSON-ready dict (see the module documentation)."""
    res, scn = run.result, run.scenario
    t = res.t
    pe, ae = position_error(res), attitude_error(res)
    dv = res.y - res.y_ref
    t_end = float(t[-1])

    # errors at chosen times (the recorded sample nearest to each time within the run)
    at_times = []
    for tt in times_s:
        if tt > t_end + 1e-9:
            continue
        i = int(np.argmin(np.abs(t - tt)))
        at_times.append({
            "t_s": _f(tt), "sample_t_s": _f(t[i]),
            "position_error_m": _f(pe[i]), "attitude_error_rad": _f(ae[i]),
        })

    t_pos = band_entry_time(t, pe, position_band_m) if run.error is None else None
    t_att = band_entry_time(t, ae, attitude_band_rad) if run.error is None else None
    t_both = None if (t_pos is None or t_att is None) else max(t_pos, t_att)

    # parameter estimates at the end
    true = res.theta_true
    est = res.theta_est[-1]
    theta = {
        lab: {"true": _f(true[i]), "estimate": _f(est[i]), "error": _f(est[i] - true[i]),
              "relative_error": _f((est[i] - true[i]) / true[i]),
              "initial_relative_error": _f((res.theta_est[0, i] - true[i]) / true[i])}
        for i, lab in enumerate(THETA_LABELS)
    }

    act = res.actuators
    peak_act = {lab: _f(np.max(np.abs(act[:, j]))) for j, lab in enumerate(ACTUATOR_LABELS)}

    t_e = min(float(energy_t_s), t_end)
    e_u = res.energy(t_e, "u")
    e_tau = res.energy(t_e, "tau")
    # the paper prints E for its I&I controller and its PID only
    paper_e = PAPER_ENERGY.get(scn.controller.kind)

    converged = run.error is None and t_both is not None
    return {
        "name": run.name,
        "controller": _controller_info(scn),
        "status": "ok" if run.error is None else "diverged",
        "status_text": run.status_text,
        "error": None if run.error is None else {
            "type": type(run.error).__name__, "message": str(run.error), "t_s": _f(run.error.t_s),
            "state": run.error.state,
        },
        "t_final_s": _f(run.t_final_s),
        "t_end_s": _f(t_end),
        "n_samples": int(res.n),
        "record_dt_s": _f(res.dt_s * res.record_every),
        "wall_time_s": _f(res.wall_time_s),
        "final": {
            "position_error_m": _f(pe[-1]),
            "attitude_error_rad": _f(ae[-1]),
            "velocity_error_m_s": _f(np.linalg.norm(dv[-1, 3:6])),
            "rate_error_rad_s": _f(np.linalg.norm(dv[-1, 0:3])),
            "z1": dict(zip(("phi_rad", "theta_rad", "psi_rad", "x_n_m", "y_e_m", "z_d_m"), _vec(res.z1[-1]))),
            "z2": dict(zip(("phi_rad_s", "theta_rad_s", "psi_rad_s", "x_n_m_s", "y_e_m_s", "z_d_m_s"),
                           _vec(res.z2[-1]))),
        },
        "at_times": at_times,
        "band": {
            "position_band_m": position_band_m,
            "attitude_band_rad": attitude_band_rad,
            "t_enter_position_s": t_pos,
            "t_enter_attitude_s": t_att,
            "t_enter_both_s": t_both,
        },
        "converged": bool(converged),
        "theta": theta,
        "peak": {
            "abs_u": _vec(np.max(np.abs(res.u), axis=0)),
            "norm_u": _f(np.max(np.linalg.norm(res.u, axis=1))),
            "abs_tau": _vec(np.max(np.abs(res.tau), axis=0)),
            "norm_tau": _f(np.max(np.linalg.norm(res.tau, axis=1))),
            "actuators": peak_act,
            "actuator_units": dict(zip(ACTUATOR_LABELS, ACTUATOR_UNITS)),
        },
        "energy": {
            "t_end_s": _f(t_e),
            "complete": bool(t_e >= float(energy_t_s) - 1e-9),
            "u": _f(e_u),
            "tau": _f(e_tau),
            "paper": paper_e,
            "u_over_paper": None if paper_e is None else _f(e_u / paper_e),
            "tau_over_paper": None if paper_e is None else _f(e_tau / paper_e),
        },
    }


def summarize(runs: Dict[str, CaseRun], times_s: Sequence[float] = DEFAULT_TIMES_S,
              position_band_m: float = POSITION_BAND_M, attitude_band_rad: float = ATTITUDE_BAND_RAD,
              energy_t_s: float = PAPER_ENERGY_T_S) -> Dict[str, Any]:
    """The whole summary: settings, one :func:`case_summary` per case, the PID-mode verdicts
    and the ii-vs-PID comparison. Plain types only (``json.dump`` ready)."""
    from .._core import __version__

    cases = {name: case_summary(r, times_s, position_band_m, attitude_band_rad, energy_t_s)
             for name, r in runs.items()}
    any_run = next(iter(runs.values()))
    # controller roles from the controllers' types: the PID modes get a verdict each; every
    # I&I case is compared with every converging PID mode
    is_pid = {name: isinstance(r.scenario.controller, PidGains) for name, r in runs.items()}
    # the immersion-and-invariance controller (the paper's); the certainty-equivalence baseline
    # is compared with it below
    is_ii = {name: isinstance(r.scenario.controller, AdaptiveGains) for name, r in runs.items()}
    is_ce = {name: isinstance(r.scenario.controller, CEGains) for name, r in runs.items()}
    pid_modes = {}
    for name, c in cases.items():
        if is_pid[name]:
            pid_modes[c["controller"]["mode"]] = {
                "case": name,
                "outcome": "diverges" if c["status"] != "ok" else ("converges" if c["converged"] else "does not converge"),
                "text": verdict(c),
            }
    converging_pid = [c for name, c in cases.items() if is_pid[name] and c["converged"]]

    def inf(v):
        return math.inf if v is None else v

    comparison = []
    for name, c in cases.items():
        if not is_ii[name]:
            continue
        for p in converging_pid:
            ta, tp = inf(c["band"]["t_enter_both_s"]), inf(p["band"]["t_enter_both_s"])
            fa, fp = c["final"]["position_error_m"], p["final"]["position_error_m"]
            aa, ap = c["final"]["attitude_error_rad"], p["final"]["attitude_error_rad"]
            comparison.append({
                "ii": name, "pid": p["name"],
                "t_enter_band_s": [_f(ta), _f(tp)],
                "final_position_error_m": [fa, fp],
                "final_attitude_error_rad": [aa, ap],
                "faster_transient": bool(ta < tp),
                "smaller_final_error": bool(fa < fp and aa < ap),
                "ii_better": bool(ta < tp and fa < fp and aa < ap),
            })
    ce_comparison = []
    for name, c in cases.items():
        if not is_ii[name]:
            continue
        for p in (cases[n] for n in cases if is_ce[n]):
            ta, tc = c["band"]["t_enter_both_s"], p["band"]["t_enter_both_s"]
            ce_comparison.append({
                "ii": name, "ce": p["name"],
                "t_enter_band_s": [ta, tc],
                "band_time_ratio": None if (ta is None or tc is None or ta == 0) else _f(tc / ta),
                "final_position_error_m": [c["final"]["position_error_m"], p["final"]["position_error_m"]],
                "final_attitude_error_rad": [c["final"]["attitude_error_rad"], p["final"]["attitude_error_rad"]],
                "energy_u": [c["energy"]["u"], p["energy"]["u"]],
                "peak_norm_u": [c["peak"]["norm_u"], p["peak"]["norm_u"]],
                "final_max_relative_estimate_error": [
                    _f(max(abs(v["relative_error"]) for v in c["theta"].values())),
                    _f(max(abs(v["relative_error"]) for v in p["theta"].values()))],
            })
    return {
        "stratotrack_version": __version__,
        "settings": {
            "t_final_s": _f(any_run.t_final_s),
            "dt_s": _f(any_run.result.dt_s),
            "record_every": int(any_run.result.record_every),
            "record_dt_s": _f(any_run.result.dt_s * any_run.result.record_every),
            "times_s": [float(v) for v in times_s],
            "position_band_m": position_band_m,
            "attitude_band_rad": attitude_band_rad,
            "energy_t_s": energy_t_s,
            "position_error": "Euclidean norm of z1[3:6] (m)",
            "attitude_error": "max |z1[0:3]| over phi, theta, psi (rad)",
            "band_entry": "first recorded time after which the error stays inside the band until the end",
            "energy": "trapezoid of |s|^2 over the recorded samples, s = u (actuator vector) or tau (raw controller output)",
        },
        "paper": {"energy_ii": PAPER_ENERGY["ii"], "energy_pid": PAPER_ENERGY["pid"],
                  "energy_t_s": PAPER_ENERGY_T_S},
        "cases": cases,
        "pid_modes": pid_modes,
        "comparison": comparison,
        "ce_comparison": ce_comparison,
    }


# ---------------------------------------------------------------------------- outputs

FIGURES: Tuple[Tuple[str, str, Optional[str], Dict[str, Any]], ...] = (
    ("fig02_path_3d_A", "plot_path_3d", "A", {}),
    ("fig03_attitude_errors_A", "plot_attitude_errors", "A", {}),
    ("fig04_position_errors_A", "plot_position_errors", "A", {}),
    ("fig05_estimates_1-3_A", "plot_estimates", "A", {"indices": (0, 1, 2)}),
    ("fig06_estimates_4-6_A", "plot_estimates", "A", {"indices": (3, 4, 5)}),
    ("fig07_estimates_7-8_A", "plot_estimates", "A", {"indices": (6, 7)}),
    ("fig08_attitude_errors_B", "plot_attitude_errors", "B", {}),
    ("fig09_position_errors_B", "plot_position_errors", "B", {}),
    ("fig10_attitude_errors_pid", "plot_attitude_errors", "pid", {}),
    ("fig11_position_errors_pid", "plot_position_errors", "pid", {}),
    ("actuators_A", "plot_actuators", "A", {}),
    ("actuators_pid", "plot_actuators", "pid", {}),
    ("comparison", "plot_comparison", None, {}),
    ("overview_A", "plot_overview", "A", {}),
)


def _figure_tasks(runs: Dict[str, CaseRun]) -> List[Tuple[str, str, Any, Dict[str, Any]]]:
    """(stem, helper name, result(s), kwargs) for the figures whose cases were run; results
    are thinned to what is drawn (so that the tasks are cheap to send to worker processes)."""
    tasks = []
    for stem, helper, key, kwargs in FIGURES:
        if key is None:
            data: Any = {n: thin(r.result) for n, r in runs.items()}
        else:
            name = PAPER_FIGURE_CASE.get(key, key)
            if name not in runs:
                continue
            data = thin(runs[name].result)
        tasks.append((stem, helper, data, kwargs))
    return tasks


def _render(task, out_dir: str, formats: Sequence[str], dpi: int) -> List[str]:
    """Draw one figure and save it in every format."""
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "pdf", "svg", "ps", "cairo"):
        try:
            matplotlib.use("Agg")
        except Exception:  # pragma: no cover - an interactive backend already in use
            pass
    import matplotlib.pyplot as plt

    from ..plot import figures as plotting

    stem, helper, data, kwargs = task
    fig = getattr(plotting, helper)(data, **kwargs)
    paths = []
    try:
        for k, ext in enumerate(formats):
            path = os.path.join(out_dir, f"{stem}.{ext}")
            fig.savefig(path, dpi=dpi)
            paths.append(path)
            if k == 0:
                # keep the layout solved for the first format (text sizes are in points, so it
                # holds for every format) instead of solving it again
                fig.set_layout_engine("none")
    finally:
        plt.close(fig)
    return paths


def write_figures(runs: Dict[str, CaseRun], out_dir, formats: Sequence[str] = ("png", "pdf"),
                  dpi: int = 110, jobs: Optional[int] = None) -> List[str]:
    """Write every figure of :data:`FIGURES` in each of ``formats``; returns the paths.
    ``jobs``: worker processes drawing the figures (default 1: draw in this process; more
    helps on an idle multi-core machine, each worker pays one matplotlib import)."""
    out_dir = os.fspath(out_dir)
    os.makedirs(out_dir, exist_ok=True)
    tasks = _figure_tasks(runs)
    jobs = 1 if jobs is None else max(1, int(jobs))
    if jobs > 1 and len(tasks) > 1:
        import concurrent.futures as cf
        import multiprocessing as mp

        # "spawn": fresh interpreters (no fork of a process holding the core's threads)
        with cf.ProcessPoolExecutor(max_workers=min(jobs, len(tasks)), mp_context=mp.get_context("spawn")) as ex:
            # the biggest figures first, so that the workers finish together
            order = sorted(range(len(tasks)), key=lambda i: tasks[i][1] not in ("plot_overview", "plot_comparison"))
            futures = {i: ex.submit(_render, tasks[i], out_dir, tuple(formats), dpi) for i in order}
            return [p for i in range(len(tasks)) for p in futures[i].result()]
    return [p for t in tasks for p in _render(t, out_dir, formats, dpi)]


def write_outputs(runs: Dict[str, CaseRun], summary: Dict[str, Any], out_dir,
                  formats: Sequence[str] = ("png", "pdf"), jobs: Optional[int] = None) -> List[str]:
    """Figures plus ``summary.json`` and ``summary.md`` in ``out_dir``; returns the paths."""
    os.makedirs(out_dir, exist_ok=True)
    paths = write_figures(runs, out_dir, formats, jobs=jobs) if formats else []
    pj, pm = os.path.join(out_dir, "summary.json"), os.path.join(out_dir, "summary.md")
    write_summary_json(summary, pj)
    write_summary_md(summary, pm)
    return paths + [pj, pm]


def reproduce(out_dir, t_final_s: float = 100.0, dt_s: float = DEFAULT_DT_S,
              record_dt_s: float = DEFAULT_RECORD_DT_S, formats: Sequence[str] = ("png", "pdf"),
              progress=False, cases: Optional[Sequence[str]] = None,
              on_done: Optional[Callable[[CaseRun], None]] = None, jobs: Optional[int] = None,
              integrator=None) -> Dict[str, Any]:
    """Run every case, write the figures and summaries to ``out_dir`` and return the
    summary dict (``stratotrack paper``). ``integrator``: see :meth:`Simulator.run`."""
    runs = run_cases(t_final_s, dt_s, record_every_for(dt_s, record_dt_s), cases, progress, on_done,
                     integrator)
    summary = summarize(runs)
    summary["files"] = [os.path.basename(p) for p in write_outputs(runs, summary, out_dir, formats, jobs)]
    # rewrite so that the file list is in the JSON too
    write_summary_json(summary, os.path.join(out_dir, "summary.json"))
    return summary
