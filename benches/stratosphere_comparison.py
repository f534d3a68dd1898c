"""I&I against the certainty-equivalence baseline and the PID on the "stratosphere" scenario
(docs/model.md section 14; docs/comparison.md, "On the stratosphere scenario"), each with its
gains of :data:`stratotrack.STRATOSPHERE_GAINS`, limits + wind, 1800 s at dt = 0.02 s:

* nominal run (nominal plant, turbulence seed 0): time after which the position error stays
  within 100 m, final errors, RMS over 600-1800 s, energy ``E = int_0^T |u|^2 dt`` over the
  whole run, peak ``|u|`` and commanded thrust, steps at the thrust limit, final estimate
  errors (relative, of the parameters with a nonzero true value);
* Monte-Carlo: ``--mc`` variants (plant drawn by :func:`stratotrack.monte_carlo`, turbulence
  seed 1..N, the same variants for every controller): success (the run completes and the error
  stays below 500 m over 600-1800 s), RMS over 600-1800 s (median, worst), worst peak.

Usage::

    python benches/stratosphere_comparison.py [--mc 200] [--threads N]
        [--integrator rk4 --dt 0.02 | --integrator adaptive --rtol 1e-6]

(the integrator options of ``benches/stratosphere_tuning.py``; default RK4 at 0.02 s).
"""

from __future__ import annotations

import argparse
import os
import sys

import numpy as np

import stratotrack as st
from stratotrack.experiments.paper import band_entry_time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stratosphere_tuning import (T_FINAL_S, WINDOW_S, add_integrator_args, mc_scenarios, metrics, run,  # noqa: E402
                                 set_integrator)

NAMES = {"ii": "I&I", "ce": "CE", "pid": "PID (acceleration)"}
BAND_M = 100.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mc", type=int, default=200)
    ap.add_argument("--threads", type=int, default=None)
    add_integrator_args(ap)
    args = ap.parse_args()
    set_integrator(args)
    ctrls = list(st.STRATOSPHERE_GAINS)
    nominal = run([st.stratosphere_scenario(c) for c in ctrls], T_FINAL_S, args.threads)
    print("| controller | within 100 m from (s) | final pos. err (m) | final att. err (rad) | RMS 600-1800 s (m) | "
          "E (whole run) | peak abs u | peak F_cmd (N) | steps at thrust limit | final estimate error (max rel.) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for c, r in zip(ctrls, nominal):
        m = metrics(r, WINDOW_S, T_FINAL_S)
        e = np.linalg.norm(r.z1[:, 3:], axis=1)
        tb = band_entry_time(r.t, e, BAND_M)
        nz = r.theta_true != 0.0
        est = np.abs(r.theta_est[-1, nz] / r.theta_true[nz] - 1.0).max()
        print(f"| {NAMES[c]} | {'-' if tb is None else f'{tb:.0f}'} | {m['final_m']:.3g} | "
              f"{np.abs(r.z1[-1, :3]).max():.3g} | {m['rms_m']:.3g} | {r.energy(T_FINAL_S):.3g} | "
              f"{np.abs(r.u).max():.3g} | {m['peak_thrust_cmd_n']:.3g} | {100 * m['thrust_limited_frac']:.0f} % | "
              f"{est:.3g} |")
    print(f"\nMonte-Carlo, {args.mc} variants (plant and turbulence seed):\n")
    print("| controller | success | RMS 600-1800 s median (m) | RMS worst (m) | worst error after 600 s (m) | "
          "worst peak (m) |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    for c in ctrls:
        res = run(mc_scenarios(c, st.STRATOSPHERE_GAINS[c], args.mc), T_FINAL_S, args.threads)
        ms = [metrics(r, WINDOW_S, T_FINAL_S) for r in res]
        rms = np.array([m["rms_m"] for m in ms])
        ok = sum(m["admissible"] for m in ms)
        print(f"| {NAMES[c]} | {ok}/{args.mc} | {np.nanmedian(rms):.3g} | {np.nanmax(rms):.3g} | "
              f"{np.nanmax([m['max_late_m'] for m in ms]):.3g} | {np.nanmax([m['peak_m'] for m in ms]):.4g} |")


if __name__ == "__main__":
    main()
