"""Convergence of the "stratosphere" scenario without event location (issue 22's baseline).

The I&I controller of :data:`stratotrack.STRATOSPHERE_GAINS`, limits + wind (turbulence seed
``--seed``), 1800 s: the run-max position deviation from RK4 at dt = 2.5e-3 s for RK4 at
dt = 0.005, 0.01, 0.02 s and for the adaptive Tsitouras 5(4) integrator at rtol 1e-4, 1e-6,
1e-7, over 0-100 s, 600-1800 s and the whole run, with each run's wall time and, for the
adaptive runs, the step statistics. Every run is recorded every 0.5 s (the same instants for
every integrator: a multiple of every step, and the adaptive integrator's dense output).

Clamps, rate limits, the vectoring's branch flip and ``adapt_when_saturated`` are switches
of the right-hand side inside a step: without event location the answers depend on the step
(docs/realism.md, "Step size with limits"). This table is the "before events" baseline of
docs/notes/realism-history.md. A last row gives the conditioning: RK4 at dt = 0.02 s from
an initial state 1 ulp away (the east position), against the unperturbed dt = 0.02 s run.
``--first-edition`` runs the preset before the amendments of docs/model.md 11.1 and 14 (a
point hull, ``hull_length_m = 0``, and the paper's ``thetahat(0)``). One run per setting,
one thread (wall times on a shared machine are indicative only).

Usage::

    python benches/convergence_study.py [--t-final 1800] [--seed 0] [--controller ii] [--first-edition]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import numpy as np

import stratotrack as st

REFERENCE_DT_S = 2.5e-3
RK4_DT_S = (0.005, 0.01, 0.02)
RTOLS = (1e-4, 1e-6, 1e-7)
RECORD_DT_S = 0.5
WINDOWS_S = ((0.0, 100.0), (600.0, 1800.0), (0.0, float("inf")))


def _run(scn: st.Scenario, t_final_s: float, **kw):
    t0 = time.perf_counter()
    try:
        res = st.Simulator(scn).run(t_final_s=t_final_s, **kw)
    except st.SimulationError as e:  # a failed run keeps its samples
        res = e.partial
    return res, time.perf_counter() - t0


def _deviation(res, ref) -> list:
    n = min(len(res.t), len(ref.t))
    if not np.array_equal(res.t[:n], ref.t[:n]):
        raise RuntimeError("the records are not at the same instants")
    d = np.linalg.norm(res.x[:n, 3:] - ref.x[:n, 3:], axis=1)
    t = ref.t[:n]
    out = []
    for lo, hi in WINDOWS_S:
        k = (t >= lo) & (t <= hi)
        out.append(f"{d[k].max():.2g}" if k.any() else "-")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-final", type=float, default=1800.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--controller", default="ii", choices=tuple(st.STRATOSPHERE_GAINS))
    ap.add_argument("--first-edition", action="store_true", help="the preset before the amendments")
    args = ap.parse_args()
    scn = st.stratosphere_scenario(args.controller, seed=args.seed)
    if args.first_edition:
        turb = dataclasses.replace(scn.wind.turbulence, hull_length_m=0.0)
        scn = dataclasses.replace(scn, wind=dataclasses.replace(scn.wind, turbulence=turb), theta_hat0=st.PAPER_THETA_HAT0)
    every = lambda dt: int(round(RECORD_DT_S / dt))  # noqa: E731
    ref, t_ref = _run(scn, args.t_final, dt_s=REFERENCE_DT_S, record_every=every(REFERENCE_DT_S))
    edition = "first edition" if args.first_edition else "amended"
    print(f"stratosphere-{args.controller} ({edition}), seed {args.seed}, {args.t_final:g} s; reference: RK4 "
          f"dt = {REFERENCE_DT_S:g} s ({t_ref:.1f} s wall, status {ref.status})")
    print()
    print("| integrator | status | 0-100 s (m) | 600-1800 s (m) | whole run (m) | wall (s) | steps (accepted / rejected) | rhs evaluations |")
    print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    runs = {}
    for dt in RK4_DT_S:
        res, wall = _run(scn, args.t_final, dt_s=dt, record_every=every(dt))
        runs[dt] = res
        n = int(round(args.t_final / dt))
        cols = " | ".join(_deviation(res, ref))
        print(f"| RK4, dt = {dt:g} s | {res.status[:30]} | {cols} | {wall:.2f} | {n} / 0 | {4 * n} |")
    for rtol in RTOLS:
        res, wall = _run(scn, args.t_final, integrator=st.Adaptive(rtol=rtol, record_dt_s=RECORD_DT_S))
        s = res.step_stats
        cols = " | ".join(_deviation(res, ref))
        print(f"| adaptive, rtol = {rtol:g} | {res.status[:30]} | {cols} | {wall:.2f} | "
              f"{s['accepted']} / {s['rejected']} | {s['rhs_evals']} |")
    z = list(scn.initial.zeta_m)
    z[1] = math.nextafter(z[1], math.inf)
    moved = dataclasses.replace(scn, initial=dataclasses.replace(scn.initial, zeta_m=tuple(z)))
    res, wall = _run(moved, args.t_final, dt_s=0.02, record_every=every(0.02))
    cols = " | ".join(_deviation(res, runs[0.02]))
    print(f"| RK4, dt = 0.02 s, y_e(0) + 1 ulp, against dt = 0.02 s | {res.status[:30]} | {cols} | {wall:.2f} | - | - |")


if __name__ == "__main__":
    main()
