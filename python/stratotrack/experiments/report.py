"""Text outputs of the paper reproduction: the ``summary.md`` table and ``summary.json``
(the summary dict itself is computed by :func:`stratotrack.experiments.paper.summarize`)."""

from __future__ import annotations

import json
from typing import Any, Dict, List, Optional, Tuple

from ..results.result import ACTUATOR_LABELS
from ..config.scenario import THETA_LABELS

__all__ = ["summary_markdown", "write_summary_json", "write_summary_md", "outcome"]


def outcome(c: Dict[str, Any]) -> str:
    """One word for a case: ``converges``, ``does not converge`` or ``diverged`` (the verdict
    of :func:`_verdict`, the same on the console and in ``summary.md``)."""
    if c["status"] != "ok":
        return "diverged"
    return "converges" if c["converged"] else "does not converge"


def verdict(c: Dict[str, Any]) -> str:
    if c["status"] != "ok":
        return c["status_text"]
    if c["converged"]:
        return (f"converges (inside {c['band']['position_band_m']:g} m / {c['band']['attitude_band_rad']:g} rad "
                f"from t = {c['band']['t_enter_both_s']:.4g} s)")
    return (f"does not converge by t = {c['t_end_s']:.4g} s (final position error {c['final']['position_error_m']:.3g} m, "
            f"attitude error {c['final']['attitude_error_rad']:.3g} rad)")


def _sci(v, digits: int = 3) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if v == 0:
        return "0"
    a = abs(v)
    if 1e-2 <= a < 1e4:
        return f"{v:.{digits}g}"
    return f"{v:.{digits - 1}e}"


def _time(v) -> str:
    return "not reached" if v is None else f"{v:.3g} s"


def summary_markdown(summary: Dict[str, Any]) -> str:
    """The ``summary.md`` text: tables of the summary, cases as columns."""
    cases = summary["cases"]
    names = list(cases)
    s = summary["settings"]
    lines: List[str] = []
    w = lines.append

    def table(title: str, rows: List[Tuple[str, List[str]]], note: Optional[str] = None):
        w(f"## {title}\n")
        if note:
            w(note + "\n")
        w("| | " + " | ".join(f"`{n}`" for n in names) + " |")
        w("|---|" + "---:|" * len(names))
        for label, vals in rows:
            w(f"| {label} | " + " | ".join(vals) + " |")
        w("")

    w("# stratotrack: reproduction of the paper's simulation section\n")
    w(f"stratotrack {summary['stratotrack_version']}; paper helix scenario (docs/model.md section 8); "
      f"RK4 with dt = {s['dt_s']:g} s over 0-{s['t_final_s']:g} s, recorded every {s['record_dt_s']:g} s. "
      f"Position error = {s['position_error']}; attitude error = {s['attitude_error']}. "
      f"Band entry = {s['band_entry']}.\n")

    w("## Outcome\n")
    w("| case | controller | outcome |")
    w("|---|---|---|")
    for n in names:
        c = cases[n]
        ctl = c["controller"]
        w(f"| `{n}` | {ctl['label']} | {verdict(c)} |")
    w("")

    rows = [
        ("run ends at (s)", [f"{cases[n]['t_end_s']:.4g}" for n in names]),
        ("final position error (m)", [_sci(cases[n]["final"]["position_error_m"]) for n in names]),
        ("final attitude error (rad)", [_sci(cases[n]["final"]["attitude_error_rad"]) for n in names]),
        ("final velocity error (m/s)", [_sci(cases[n]["final"]["velocity_error_m_s"]) for n in names]),
        ("final rate error (rad/s)", [_sci(cases[n]["final"]["rate_error_rad_s"]) for n in names]),
        (f"enters {s['position_band_m']:g} m band at", [_time(cases[n]["band"]["t_enter_position_s"]) for n in names]),
        (f"enters {s['attitude_band_rad']:g} rad band at", [_time(cases[n]["band"]["t_enter_attitude_s"]) for n in names]),
        ("inside both bands from", [_time(cases[n]["band"]["t_enter_both_s"]) for n in names]),
    ]
    table("Tracking errors", rows)

    def at(n, tt, key):
        for a in cases[n]["at_times"]:
            if abs(a["t_s"] - tt) < 1e-9:
                return _sci(a[key])
        return "—"

    # times past the horizon (--t-final shorter than the chosen times) have no value in any
    # case: no row for them
    times = [tt for tt in s["times_s"] if tt <= s["t_final_s"] + 1e-9]
    rows = [(f"position error at t = {tt:g} s (m)", [at(n, tt, "position_error_m") for n in names]) for tt in times]
    rows += [(f"attitude error at t = {tt:g} s (rad)", [at(n, tt, "attitude_error_rad") for n in names]) for tt in times]
    rows = [r for r in rows if any(v != "—" for v in r[1])]
    if rows:
        table("Errors at chosen times", rows, "'—': the run had stopped before that time.")

    def e_txt(n, key):
        e = cases[n]["energy"]
        v = _sci(e[key], 4)
        return v if e["complete"] else f"{v} (0-{e['t_end_s']:.3g} s only)"

    rows = [
        (f"E of u over 0-{s['energy_t_s']:g} s", [e_txt(n, "u") for n in names]),
        (f"E of raw output tau over 0-{s['energy_t_s']:g} s", [e_txt(n, "tau") for n in names]),
        ("paper's E", [_sci(cases[n]["energy"]["paper"], 4) for n in names]),
        ("E(u) / paper", [_sci(cases[n]["energy"]["u_over_paper"]) for n in names]),
        ("E(tau) / paper", [_sci(cases[n]["energy"]["tau_over_paper"]) for n in names]),
    ]
    table("Control energy", rows,
          "E = int_0^T |s|^2 dt (trapezoid over the recorded samples). The paper prints "
          f"{summary['paper']['energy_ii']:.4g} (ii) and {summary['paper']['energy_pid']:.4g} (PID). "
          "tau is the raw controller output: the I&I controller's tau (error coordinates), the PID's u_pid.")

    rows = [("peak \\|u\\|", [_sci(cases[n]["peak"]["norm_u"]) for n in names])]
    for j in range(6):
        rows.append((f"peak \\|u{j + 1}\\|", [_sci(cases[n]["peak"]["abs_u"][j]) for n in names]))
    rows.append(("peak \\|tau\\|", [_sci(cases[n]["peak"]["norm_tau"]) for n in names]))
    for lab in ACTUATOR_LABELS:
        unit = cases[names[0]]["peak"]["actuator_units"][lab]
        rows.append((f"peak \\|{lab}\\| ({unit})", [_sci(cases[n]["peak"]["actuators"][lab]) for n in names]))
    table("Peak actuator values", rows,
          "u = [F_1 cos mu_1, F_2 cos mu_2, F_1 sin mu_1, F_2 sin mu_2, delta_R, delta_E] (docs/model.md section 3.6); "
          "thrusts in N, vectoring angles in rad, deflections as the model's dimensionless inputs.")

    rows = []
    for i, lab in enumerate(THETA_LABELS):
        rows.append((f"theta_{i + 1} = {lab}", [_sci(cases[n]["theta"][lab]["relative_error"]) for n in names]))
    table("Final estimate error per parameter", rows,
          "Relative error (thetahat + kappa - theta) / theta at the end of the run. The PID holds the "
          "nominal thetahat(0) (its column is the initial error).")

    w("## PID output modes\n")
    for mode, v in summary["pid_modes"].items():
        w(f"- `{mode}`: {v['text']}")
    w("")
    if summary["comparison"]:
        w("## Adaptive against the converging PID\n")
        w("| ii | PID | inside both bands from (ii / PID) | final position error (m) | final attitude error (rad) | ii better |")
        w("|---|---|---|---|---|---|")
        for c in summary["comparison"]:
            ta, tp = c["t_enter_band_s"]
            w(f"| `{c['ii']}` | `{c['pid']}` | {_time(ta)} / {_time(tp)} | "
              f"{_sci(c['final_position_error_m'][0])} / {_sci(c['final_position_error_m'][1])} | "
              f"{_sci(c['final_attitude_error_rad'][0])} / {_sci(c['final_attitude_error_rad'][1])} | "
              f"{'yes' if c['ii_better'] else 'no'} |")
        w("")
    else:
        w("No PID mode converged within the horizon: no ii-vs-PID comparison.\n")
    if summary.get("ce_comparison"):
        w("## ii against the certainty-equivalence baseline (ce)\n")
        w("| ii | ce | inside both bands from (ii / ce) | final position error (m) | final attitude error (rad) "
          "| E(u) over 0-10 s | peak \\|u\\| | final max relative estimate error |")
        w("|---|---|---|---|---|---|---|---|")
        for c in summary["ce_comparison"]:
            pair = [(c[k][0], c[k][1]) for k in ("final_position_error_m", "final_attitude_error_rad", "energy_u",
                                                  "peak_norm_u", "final_max_relative_estimate_error")]
            ta, tc = c["t_enter_band_s"]
            w(f"| `{c['ii']}` | `{c['ce']}` | {_time(ta)} / {_time(tc)} | "
              + " | ".join(f"{_sci(a)} / {_sci(b)}" for a, b in pair) + " |")
        w("")
    return "\n".join(lines)


def write_summary_json(summary: Dict[str, Any], path) -> None:
    with open(path, "w", encoding="utf-8") as f:
        json.dump(summary, f, indent=2, allow_nan=False)
        f.write("\n")


def write_summary_md(summary: Dict[str, Any], path) -> None:
    with open(path, "w", encoding="utf-8") as f:
        f.write(summary_markdown(summary))


#: The figures of the pipeline: file stem, plotting helper, the case it draws (a key of
#: PAPER_FIGURE_CASE or a case name; None: every case) and keyword arguments.
