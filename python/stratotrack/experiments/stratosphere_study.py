"""The built-in study ``stratotrack study stratosphere --out DIR`` (docs/realism.md).

Runs every controller (I&I ``"ii"``, certainty equivalence ``"ce"``, PID ``"pid"``, gains from
:data:`~stratotrack.STRATOSPHERE_GAINS`) on the "stratosphere" scenario (docs/model.md section
14) in three configurations of the same path and start:

* ``ideal``: ideal actuators in still air (the paper's assumptions);
* ``limits``: the section 14 actuators (limits, lags, rates) in still air;
* ``limits+wind``: the actuators and the wind (mean, shear, Dryden turbulence).

and writes ``summary.json`` / ``summary.md`` (per controller and configuration: status, final,
peak and RMS position error, the RMS over the second half of the horizon, final attitude
error, peak commanded and applied thrust, fraction of steps at each limit, airspeed range,
largest sideslip, final estimate error: relative, largest over the parameters with a nonzero
true value) and the figures ``ground_track.png``, ``errors.png``,
``actuators_<controller>.png`` (commanded vs applied, limits + wind), ``air_data.png`` and
``estimates.png``.
"""

from __future__ import annotations

import json
import math
import os
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from ..config.checks import invalid
from ..run.batch import run_batch
from ..results.result import SimulationResult
from ..config.presets import STRATOSPHERE_GAINS, stratosphere_scenario

__all__ = ["CONFIGURATIONS", "DEFAULT_T_FINAL_S", "DEFAULT_DT_S", "run_runs", "summarize", "run_stratosphere_study",
           "figure_names"]

#: The three configurations: name -> (wind, actuators).
CONFIGURATIONS: Dict[str, Tuple[bool, bool]] = {"ideal": (False, False), "limits": (False, True),
                                                 "limits+wind": (True, True)}
DEFAULT_T_FINAL_S = 1800.0
#: RK4 step: with active limits RK4 is first order (docs/realism.md, step size); 0.02 s and
#: 0.01 s agree to 1e-3 m on this scenario.
DEFAULT_DT_S = 0.02
DEFAULT_RECORD_DT_S = 1.0


def _record_every(dt_s: float, record_dt_s: float) -> int:
    return max(1, int(round(record_dt_s / dt_s)))


def run_runs(t_final_s: float = DEFAULT_T_FINAL_S, dt_s: float = DEFAULT_DT_S, seed: int = 0,
             controllers: Sequence[str] = tuple(STRATOSPHERE_GAINS), record_dt_s: float = DEFAULT_RECORD_DT_S,
             threads: Optional[int] = None) -> Dict[Tuple[str, str], SimulationResult]:
    """Every (controller, configuration) run, keyed ``(controller, configuration)``."""
    for c in controllers:
        if c not in STRATOSPHERE_GAINS:
            raise invalid("controllers", c, f"must be among {tuple(STRATOSPHERE_GAINS)}")
    keys = [(c, k) for c in controllers for k in CONFIGURATIONS]
    scns = []
    for c, k in keys:
        wind, act = CONFIGURATIONS[k]
        s = stratosphere_scenario(c, seed=seed, wind=wind, actuators=act)
        scns.append(s)
    res = run_batch(scns, t_final_s, dt_s, _record_every(dt_s, record_dt_s), threads=threads)
    return dict(zip(keys, res))


def _f(v: float) -> Optional[float]:
    v = float(v)
    return v if math.isfinite(v) else None


def run_metrics(res: SimulationResult) -> Dict[str, Any]:
    """The summary entry of one run (JSON-ready: NaN/inf are None)."""
    e = np.linalg.norm(res.z1[:, 3:], axis=1)
    t = res.t
    half = t >= 0.5 * t[-1]
    rms_half = math.sqrt(np.trapezoid(e[half] ** 2, t[half]) / (t[half][-1] - t[half][0])) if half.sum() > 1 else math.nan
    i = int(np.argmax(e))
    true = res.theta_true
    nz = true != 0.0  # theta_7 = m x_g is 0 with x_g = 0: no relative error
    est = np.abs(res.theta_est[-1, nz] / true[nz] - 1.0)
    return {
        "status": res.status,
        "t_end_s": _f(t[-1]),
        "final_position_error_m": _f(e[-1]),
        # a run that stopped has no second half of the horizon: no RMS (not that of a part)
        "rms_position_error_second_half_m": _f(rms_half) if res.status == "ok" else None,
        "peak_position_error_m": _f(e[i]),
        "t_peak_s": _f(t[i]),
        "final_attitude_error_rad": _f(np.abs(res.z1[-1, :3]).max()),
        "peak_thrust_cmd_n": _f(res.actuators_cmd[:, :2].max()),
        "peak_thrust_n": _f(res.actuators[:, :2].max()),
        "position_limited_fraction": [float(v) for v in res.position_limited_fraction],
        "rate_limited_fraction": [float(v) for v in res.rate_limited_fraction],
        "airspeed_min_m_s": _f(res.airspeed_m_s.min()),
        "airspeed_max_m_s": _f(res.airspeed_m_s.max()),
        "max_abs_sideslip_rad": _f(np.abs(res.beta_rad).max()),
        "final_estimate_error_rel_max": _f(est.max()),
    }


def summarize(runs: Dict[Tuple[str, str], SimulationResult], seed: int) -> Dict[str, Any]:
    """``summary.json``: settings and ``cases[controller][configuration]`` metrics."""
    first = next(iter(runs.values()))
    cases: Dict[str, Dict[str, Any]] = {}
    for (c, k), r in runs.items():
        cases.setdefault(c, {"controller": STRATOSPHERE_GAINS[c].describe()})[k] = run_metrics(r)
    return {"study": "stratosphere", "t_final_s": first.t_final_s, "dt_s": first.dt_s,
            "record_every": first.record_every, "seed": seed, "configurations": list(CONFIGURATIONS),
            "cases": cases}


def _short(text: str, width: int) -> str:
    from ..cli_checks import short_status

    return short_status(text, width)


def _g(v: Any, fmt: str = ".3g") -> str:
    return "-" if v is None else format(v, fmt)


def markdown(summary: Dict[str, Any]) -> str:
    """``summary.md``: one table row per controller and configuration."""
    lines = ["# Study stratosphere", "",
             f"Scenario `stratosphere` (docs/model.md section 14), {summary['t_final_s']:g} s at dt = "
             f"{summary['dt_s']:g} s, turbulence seed {summary['seed']}. *ideal*: ideal actuators, still air; "
             "*limits*: the section 14 actuators, still air; *limits+wind*: actuators and wind.", "",
             "| controller | configuration | status | final pos. err (m) | RMS 2nd half (m) | peak (m) at (s) | "
             "final att. err (rad) | peak F_cmd (N) | F1/F2 at limit | dR/dE at limit | max abs beta (deg) |",
             "| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for c, case in summary["cases"].items():
        for k in summary["configurations"]:
            m = case.get(k)
            if m is None:
                continue
            f = m["position_limited_fraction"]
            beta = None if m["max_abs_sideslip_rad"] is None else math.degrees(m["max_abs_sideslip_rad"])
            lines.append(
                f"| {c} | {k} | {_short(m['status'], 40)} | {_g(m['final_position_error_m'])} | "
                f"{_g(m['rms_position_error_second_half_m'])} | {_g(m['peak_position_error_m'], '.4g')} at "
                f"{_g(m['t_peak_s'], '.0f')} | {_g(m['final_attitude_error_rad'])} | {_g(m['peak_thrust_cmd_n'])} | "
                f"{100 * f[0]:.0f} / {100 * f[1]:.0f} % | {100 * f[4]:.0f} / {100 * f[5]:.0f} % | {_g(beta)} |")
    lines += ["", "Gains: " + "; ".join(f"{c}: {case['controller']['label']}"
                                        for c, case in summary["cases"].items())]
    return "\n".join(lines) + "\n"


def figure_names(controllers: Sequence[str] = tuple(STRATOSPHERE_GAINS)) -> Tuple[str, ...]:
    """The files :func:`write_figures` writes (``estimates.png`` only with an adaptive one)."""
    return ("ground_track.png", "errors.png") + tuple(f"actuators_{c}.png" for c in controllers) + (
        "air_data.png", "estimates.png")


def write_figures(runs: Dict[Tuple[str, str], SimulationResult], out_dir: str, dpi: int = 110) -> List[str]:
    """The study's figures (PNG) in ``out_dir``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..plot.realism_figures import (plot_actuator_limits, plot_air_data, plot_error_norms, plot_estimate_ratios,
                                plot_ground_track)

    ctrls = list(dict.fromkeys(c for c, _ in runs))
    full = {c: runs[(c, "limits+wind")] for c in ctrls if (c, "limits+wind") in runs}
    files = []

    def save(fig, name):
        path = os.path.join(out_dir, name)
        fig.savefig(path, dpi=dpi)
        plt.close(fig)
        files.append(path)

    fig = plot_ground_track(full)
    fig.axes[0].set_title("path over the ground, limits + wind", fontsize="medium")
    save(fig, "ground_track.png")
    fig, axs = plt.subplots(2, len(CONFIGURATIONS), figsize=(5.0 * len(CONFIGURATIONS), 6.5), sharex=True,
                            sharey="row", layout="constrained", squeeze=False)
    for j, k in enumerate(CONFIGURATIONS):
        plot_error_norms({c: runs[(c, k)] for c in ctrls if (c, k) in runs},
                         ax=axs[:, j], title=k)
    save(fig, "errors.png")
    for c in ctrls:
        if (c, "limits+wind") in runs:
            save(plot_actuator_limits(runs[(c, "limits+wind")]), f"actuators_{c}.png")
    save(plot_air_data(full), "air_data.png")
    adaptive = {n: r for n, r in full.items() if r.scenario is not None and r.scenario.controller.estimates_theta}
    if adaptive:
        save(plot_estimate_ratios(adaptive), "estimates.png")
    return files


def run_stratosphere_study(out_dir: str, t_final_s: float = DEFAULT_T_FINAL_S, dt_s: float = DEFAULT_DT_S,
                           seed: int = 0, controllers: Sequence[str] = tuple(STRATOSPHERE_GAINS),
                           figures: bool = True, threads: Optional[int] = None) -> Dict[str, Any]:
    """Run the study and write ``summary.json``, ``summary.md`` and (``figures``) the PNGs to
    ``out_dir`` (created if missing). Returns the summary with ``files``."""
    runs = run_runs(t_final_s, dt_s, seed, controllers, threads=threads)
    os.makedirs(out_dir, exist_ok=True)
    summary = summarize(runs, seed)
    files = [os.path.join(out_dir, n) for n in ("summary.json", "summary.md")]
    if figures:
        files += write_figures(runs, out_dir)
    summary["files"] = [os.path.basename(f) for f in files]
    with open(files[0], "w") as f:
        json.dump(summary, f, indent=2)
    with open(files[1], "w") as f:
        f.write(markdown(summary))
    return summary
