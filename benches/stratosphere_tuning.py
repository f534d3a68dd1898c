"""Gains for the "stratosphere" scenario (docs/model.md section 14) by a documented batch sweep.

For each controller (I&I adaptive, certainty equivalence, PID in acceleration mode) on the
full scenario (docs/model.md section 14 actuators, mean wind + shear + Dryden turbulence), horizon
``T_FINAL_S`` = 1800 s, RK4 step ``DT_S`` = 0.02 s (docs/realism.md, "step size with limits"),
recorded every 1 s, with :func:`stratotrack.run_batch`:

1. **screen**: the whole grid at the nominal plant and turbulence seed 0;
   *admissible* ("no divergence") = the run completes and the position error stays below
   ``DIVERGED_M`` (500 m, a sixth of the circle's radius) over the judging window 600-1800 s;
   score = RMS position error over 600-1800 s (trapezoidal time average of ``|z1[3:6]|``);
2. **Monte-Carlo**: the ``TOP_K`` best admissible points are run on ``MC_N`` variants, each
   with its plant drawn by :func:`stratotrack.monte_carlo` (default spread: mass, density,
   inertias 5-10 %, CG offsets) *and* its own turbulence seed (1..MC_N);
3. **choice**: among the top points that stay admissible in every Monte-Carlo run, the one with
   the smallest *mean* RMS over the Monte-Carlo runs (the nominal RMS ranks only the
   screening; the worst case is reported next to it); points within 1 % of that mean are ties,
   won by the better nominal rank. CE: only adaptive points (``gamma > 0``) are candidates (as in
   ``benches/ce_tuning.py``); the best ``gamma = 0`` point goes through the Monte-Carlo stage
   too, and so does the choice of each adaptive controller with ``adapt_when_saturated =
   "freeze"``, for the record. The reference point (untuned oracle /
   paper gains) goes through the same Monte-Carlo stage, for the comparison.

Grids (PID acceleration mode: ``zdot2 = u_pid`` on the nominal model, so per block the error
obeys ``e''' + K_d e'' + K_p e' + K_i e = 0``; parametrised as ``K_p = wn^2``,
``K_d = 2 zeta wn``, ``K_i = ki_frac wn^3``, with one ``wn`` for position and one for attitude):

* I&I: ``k_p x k_d x k_z x delta`` (``delta >= 1/k_d`` enforced by taking ``max``);
* CE (inertial damping): ``lambda x k_s x gamma``;
* PID: ``wn_pos x wn_att x zeta x ki_frac``.

Usage::

    python benches/stratosphere_tuning.py [--csv-dir docs] [--threads N] [--mc-n 20] [--quick]
        [--integrator rk4 --dt 0.02 | --integrator adaptive --rtol 1e-6]

Writes ``stratosphere_tuning_{ii,ce,pid}.csv`` (the screening grid, one row per point) and
``stratosphere_tuning_mc.csv`` (the Monte-Carlo stage) to ``--csv-dir`` and prints the choice
per controller, the reference points (the untuned oracle / paper gains) and the improvement.
``--quick``: 600 s horizon, window 300-600 s, small grids (a smoke run, a few seconds).
``--integrator``: RK4 at ``--dt`` (default: 0.02 s, the runs of the committed tables) or the
adaptive Tsitouras 5(4) at ``--rtol`` (``st.Adaptive``); either records every 1 s. The re-tune
with the converged integrator of issue 22 is this script with the setting its convergence study
chooses, e.g. ``--integrator adaptive --rtol 1e-6 --csv-dir docs``.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import itertools
import math
import os
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

import stratotrack as st
from stratotrack.controllers import AdaptiveGains, CEGains, ControllerGains, PidGains

T_FINAL_S = 1800.0
WINDOW_S = (600.0, 1800.0)
DT_S = 0.02
RECORD_EVERY = 50  # 1 s
DIVERGED_M = 500.0
TOP_K = 5
MC_N = 20
MC_SEED = 2026
MC_TIE = 0.01

II_GRID = dict(k_p=(0.005, 0.01, 0.02, 0.05, 0.1), k_d=(0.1, 0.2, 0.4, 0.8, 1.6), k_z=(0.3, 1.0, 3.0),
               delta=(10.0, 30.0))
CE_GRID = dict(lambda_per_s=(0.01, 0.02, 0.05, 0.1, 0.2, 0.4), k_s_per_s=(0.02, 0.05, 0.1, 0.2, 0.5, 1.0),
               gamma_per_j=(0.0, 1e-14, 1e-13, 1e-12))
PID_GRID = dict(wn_pos=(0.01, 0.02, 0.05, 0.1, 0.2), wn_att=(0.01, 0.03, 0.1, 0.3), zeta=(1.0, 1.5, 2.5),
                ki_frac=(0.0, 0.1))

#: Reference points: the oracle's untuned I&I gains, the CE preset tuned on the paper scenario,
#: the paper's PID gains.
REFERENCES: Dict[str, ControllerGains] = {
    "ii": AdaptiveGains(k_p=0.02, k_d=0.4, k_z=1.0, delta=10.0),
    "ce": CEGains(),
    "pid": PidGains(mode="acceleration"),
}


def pid_gains(wn_pos: float, wn_att: float, zeta: float, ki_frac: float) -> PidGains:
    """PID acceleration-mode gains from per-block natural frequency, damping and integral share."""
    def block(wn: float) -> Tuple[float, float, float]:
        return wn * wn, ki_frac * wn ** 3, 2.0 * zeta * wn

    (pa, ia, da), (pp, ip, dp) = block(wn_att), block(wn_pos)
    return PidGains(k_p=(pa,) * 3 + (pp,) * 3, k_i=(ia,) * 3 + (ip,) * 3, k_d=(da,) * 3 + (dp,) * 3,
                    mode="acceleration")


def grid(controller: str, quick: bool = False) -> List[Tuple[Dict[str, float], ControllerGains]]:
    """The grid points of one controller: (parameters, gains)."""
    spec = {"ii": II_GRID, "ce": CE_GRID, "pid": PID_GRID}[controller]
    if quick:
        spec = {k: v[:: max(1, len(v) // 2)] for k, v in spec.items()}
    out = []
    for values in itertools.product(*spec.values()):
        p = dict(zip(spec.keys(), values))
        if controller == "ii":
            p["delta"] = max(p["delta"], 1.0 / p["k_d"])
            g: ControllerGains = AdaptiveGains(**p)
        elif controller == "ce":
            g = CEGains(p["lambda_per_s"], p["k_s_per_s"], p["gamma_per_j"], "inertial")
        else:
            g = pid_gains(**p)
        out.append((p, g))
    # delta = max(delta, 1/k_d) can make two points equal
    seen, unique = set(), []
    for p, g in out:
        if g not in seen:
            seen.add(g)
            unique.append((p, g))
    return unique


def window_rms(t: np.ndarray, e: np.ndarray, window: Sequence[float]) -> float:
    """Trapezoidal RMS of ``e`` over ``window`` (s)."""
    m = (t >= window[0]) & (t <= window[1])
    if m.sum() < 2:
        return float("nan")
    return float(math.sqrt(np.trapezoid(e[m] ** 2, t[m]) / (t[m][-1] - t[m][0])))


def metrics(res: st.SimulationResult, window: Sequence[float], t_final_s: float) -> Dict[str, Any]:
    """Score and diagnostics of one run."""
    nan = float("nan")
    e = np.linalg.norm(res.z1[:, 3:], axis=1)
    ok = res.success and res.n > 1 and abs(res.t[-1] - t_final_s) < 1e-6
    m = (res.t >= window[0]) & (res.t <= window[1])
    max_late = float(e[m].max()) if ok and m.any() else nan
    i_peak = int(np.argmax(e)) if res.n else 0
    steps = max(res.steps, 1)
    return {
        "status": "ok" if res.success else res.status[:60],
        "rms_m": window_rms(res.t, e, window) if ok else nan,
        "max_late_m": max_late,
        "final_m": float(e[-1]) if ok else nan,
        "peak_m": float(e[i_peak]) if res.n else nan,
        "t_peak_s": float(res.t[i_peak]) if res.n else nan,
        "thrust_limited_frac": float(res.position_limited_steps[:2].max() / steps),
        "surface_limited_frac": float(res.position_limited_steps[4:].max() / steps),
        "peak_thrust_cmd_n": float(res.actuators_cmd[:, :2].max()) if res.n else nan,
        "admissible": bool(ok and max_late <= DIVERGED_M),
    }


def base_scenario(controller: str, gains: ControllerGains, seed: int = 0) -> st.Scenario:
    return dataclasses.replace(st.stratosphere_scenario(controller, seed=seed), controller=gains)


def mc_scenarios(controller: str, gains: ControllerGains, n: int) -> List[st.Scenario]:
    """``n`` Monte-Carlo variants: plant drawn by monte_carlo, turbulence seed 1..n."""
    base = base_scenario(controller, gains)
    out = []
    for i, s in enumerate(st.monte_carlo(base, n, seed=MC_SEED)):
        turb = dataclasses.replace(s.wind.turbulence, seed=i + 1)
        out.append(dataclasses.replace(s, wind=dataclasses.replace(s.wind, turbulence=turb)))
    return out


#: The integrator of every run (``None``: RK4 at ``DT_S``, recorded every ``RECORD_EVERY`` steps);
#: set by :func:`set_integrator` from the command line.
INTEGRATOR: Optional[Any] = None
RECORD_DT_S = DT_S * RECORD_EVERY


def add_integrator_args(ap: argparse.ArgumentParser) -> None:
    """The ``--integrator``, ``--dt`` and ``--rtol`` options (shared with the comparison)."""
    ap.add_argument("--integrator", choices=["rk4", "adaptive"], default="rk4")
    ap.add_argument("--dt", type=float, default=DT_S, help=f"RK4 step in s (default {DT_S})")
    ap.add_argument("--rtol", type=float, default=1e-6, help="adaptive: relative tolerance (default 1e-6)")


def set_integrator(args: argparse.Namespace) -> None:
    """Use the integrator the options name in every :func:`run` (RK4 at 0.02 s: the former runs, bit for bit)."""
    global INTEGRATOR
    if args.integrator == "adaptive":
        INTEGRATOR = st.Adaptive(rtol=args.rtol, record_dt_s=RECORD_DT_S)
    elif args.dt != DT_S:
        if abs(RECORD_DT_S / args.dt - round(RECORD_DT_S / args.dt)) > 1e-9:
            raise SystemExit(f"--dt {args.dt}: must divide the record interval {RECORD_DT_S} s")
        INTEGRATOR = st.RK4(dt_s=args.dt)
    else:
        INTEGRATOR = None


def run(scns: List[st.Scenario], t_final_s: float, threads: Optional[int]) -> List[st.SimulationResult]:
    if isinstance(INTEGRATOR, st.RK4):
        every = int(round(RECORD_DT_S / INTEGRATOR.dt_s))
        return st.run_batch(scns, t_final_s, INTEGRATOR.dt_s, every, threads=threads, integrator=INTEGRATOR)
    return st.run_batch(scns, t_final_s, DT_S, RECORD_EVERY, threads=threads, integrator=INTEGRATOR)


def tune(controller: str, t_final_s: float, window: Sequence[float], mc_n: int, threads: Optional[int],
         quick: bool) -> Dict[str, Any]:
    points = grid(controller, quick)
    start = time.perf_counter()
    results = run([base_scenario(controller, g) for _, g in points], t_final_s, threads)
    rows = [{"controller": controller, **p, **metrics(r, window, t_final_s)} for (p, _), r in zip(points, results)]
    ref = metrics(run([base_scenario(controller, REFERENCES[controller])], t_final_s, threads)[0], window, t_final_s)
    # CE: only adaptive points (gamma > 0) go on, as in benches/ce_tuning.py; the best gamma = 0
    # point is reported next to the choice
    adaptive = [controller != "ce" or p["gamma_per_j"] > 0.0 for p, _ in points]
    order = sorted((i for i, r in enumerate(rows) if r["admissible"] and adaptive[i]), key=lambda i: rows[i]["rms_m"])
    mc_rows: List[Dict[str, Any]] = []
    best: Optional[Dict[str, Any]] = None
    ref_mc = mc_stage(controller, "reference", {}, REFERENCES[controller], ref["rms_m"], mc_n, t_final_s, window,
                      threads)
    ok = []
    for rank, i in enumerate(order[:TOP_K]):
        p, g = points[i]
        entry = mc_stage(controller, rank, p, g, rows[i]["rms_m"], mc_n, t_final_s, window, threads)
        mc_rows.append(entry)
        if entry["mc_admissible"] == mc_n:
            ok.append({**entry, "gains": g, "nominal": rows[i]})
    if ok:  # smallest MC mean RMS; within MC_TIE of it, the better nominal rank wins
        least = min(e["mc_rms_mean_m"] for e in ok)
        best = next(e for e in ok if e["mc_rms_mean_m"] <= (1.0 + MC_TIE) * least)
    extra = []
    if controller == "ce":
        fixed = sorted((i for i, r in enumerate(rows) if r["admissible"] and not adaptive[i]), key=lambda i: rows[i]["rms_m"])
        if fixed:
            p, g = points[fixed[0]]
            extra.append(mc_stage(controller, "best gamma = 0", p, g, rows[fixed[0]]["rms_m"], mc_n, t_final_s, window,
                                  threads))
    if best is not None and controller in ("ii", "ce"):
        # the same gains with the adaptation frozen while any channel is at a limit (docs/model.md section 10)
        extra.append(mc_stage(controller, "choice, adapt_when_saturated = freeze", {}, best["gains"], float("nan"), mc_n,
                              t_final_s, window, threads, freeze=True))
    mc_rows += extra
    return {"rows": rows, "mc_rows": [ref_mc] + mc_rows, "choice": best, "reference": ref, "reference_mc": ref_mc,
            "wall_s": time.perf_counter() - start}


def mc_stage(controller: str, rank: Any, p: Dict[str, float], g: ControllerGains, nominal_rms_m: float, mc_n: int,
             t_final_s: float, window: Sequence[float], threads: Optional[int], freeze: bool = False) -> Dict[str, Any]:
    """The Monte-Carlo stage of one grid point: admissible runs, mean / worst RMS, worst peaks."""
    scns = mc_scenarios(controller, g, mc_n)
    if freeze:
        scns = [dataclasses.replace(s, actuators=dataclasses.replace(s.actuators, adapt_when_saturated="freeze"))
                for s in scns]
    ms = [metrics(r, window, t_final_s) for r in run(scns, t_final_s, threads)]
    rms = np.array([m["rms_m"] for m in ms])
    fin = np.isfinite(rms).any()
    return {"controller": controller, "rank": rank, "gains": g.label(), **{f"p_{k}": v for k, v in p.items()},
            "nominal_rms_m": nominal_rms_m, "mc_runs": mc_n,
            "mc_admissible": int(sum(m["admissible"] for m in ms)),
            "mc_rms_mean_m": float(np.nanmean(rms)) if fin else float("nan"),
            "mc_rms_worst_m": float(np.nanmax(rms)) if fin else float("nan"),
            "mc_max_late_worst_m": float(np.nanmax([m["max_late_m"] for m in ms])) if fin else float("nan"),
            "mc_peak_worst_m": float(np.nanmax([m["peak_m"] for m in ms])),
            "mc_thrust_limited_mean": float(np.mean([m["thrust_limited_frac"] for m in ms]))}


def write_csv(path: str, rows: List[Dict[str, Any]]) -> None:
    keys: List[str] = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv-dir", help="write the grids here (docs/ for the committed ones)")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--mc-n", type=int, default=MC_N)
    ap.add_argument("--controllers", nargs="+", default=["ii", "ce", "pid"], choices=["ii", "ce", "pid"])
    ap.add_argument("--quick", action="store_true", help="600 s, window 300-600 s, coarse grids")
    add_integrator_args(ap)
    args = ap.parse_args()
    set_integrator(args)
    t_final_s, window = (600.0, (300.0, 600.0)) if args.quick else (T_FINAL_S, WINDOW_S)
    all_mc: List[Dict[str, Any]] = []
    for c in args.controllers:
        out = tune(c, t_final_s, window, args.mc_n, args.threads, args.quick)
        rows, ref, ch = out["rows"], out["reference"], out["choice"]
        n_adm = sum(r["admissible"] for r in rows)
        print(f"\n== {c}: {len(rows)} grid points, {n_adm} admissible, {out['wall_s']:.1f} s wall")
        print(f"reference {REFERENCES[c].label()}: RMS {ref['rms_m']:.3g} m over {window}, final "
              f"{ref['final_m']:.3g} m, peak {ref['peak_m']:.4g} m at {ref['t_peak_s']:.0f} s, thrust limited "
              f"{ref['thrust_limited_frac']:.1%}, admissible {ref['admissible']}")
        for m in out["mc_rows"]:
            print("  MC", {k: (f"{v:.4g}" if isinstance(v, float) else v) for k, v in m.items()})
        if ch is None:
            print("no point is admissible in every Monte-Carlo run")
        else:
            n = ch["nominal"]
            print(f"choice: {ch['gains']!r}\n  nominal RMS {n['rms_m']:.3g} m, final {n['final_m']:.3g} m, peak "
                  f"{n['peak_m']:.4g} m at {n['t_peak_s']:.0f} s, thrust limited {n['thrust_limited_frac']:.1%}; MC "
                  f"worst RMS {ch['mc_rms_worst_m']:.3g} m, mean {ch['mc_rms_mean_m']:.3g} m")
            rm = out["reference_mc"]
            if math.isfinite(ref["rms_m"]):
                print(f"  improvement on the reference: nominal RMS {ref['rms_m'] / n['rms_m']:.3g}x, MC mean RMS "
                      f"{rm['mc_rms_mean_m'] / ch['mc_rms_mean_m']:.3g}x (reference MC: {rm['mc_admissible']}/{args.mc_n} "
                      f"admissible, mean RMS {rm['mc_rms_mean_m']:.3g} m, worst {rm['mc_rms_worst_m']:.3g} m)")
        all_mc += out["mc_rows"]
        if args.csv_dir:
            write_csv(os.path.join(args.csv_dir, f"stratosphere_tuning_{c}.csv"), rows)
    if args.csv_dir and all_mc:
        write_csv(os.path.join(args.csv_dir, "stratosphere_tuning_mc.csv"), all_mc)


if __name__ == "__main__":
    main()
