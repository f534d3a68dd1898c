"""Stepping and sampled-data control: what a stepped run and a sampled controller cost.

    python benches/stepping.py [--repeats 5] [--t-final 1800]

Prints, best of ``--repeats`` of the process's CPU time (``time.process_time``: on a shared
machine the wall time measures the other processes; variants alternate inside each repeat, so
a change of machine load hits them alike):
* the per-``advance`` overhead: a run advanced one step per call against the same run in one
  ``Simulator.run`` (the difference per call, in microseconds), for the paper's I&I loop and
  for an external controller (``st.External``: the command written at each call);
* the 1800 s stratosphere run (dt = 0.02 s) with the built-in PID sampled at 10 Hz against the
  same run with continuous PID: wall times and their ratio.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

import stratotrack as st


def per_advance(scn, n: int, dt: float, command) -> float:
    """Wall time of n single-step advances (s)."""
    run = st.Simulator(scn).start(dt_s=dt, record_every=n)
    t0 = time.process_time()
    for k in range(1, n + 1):
        run.advance(k * dt, command)
    return time.process_time() - t0


def one_run(scn, t_final: float, dt: float, every: int) -> float:
    t0 = time.process_time()
    st.Simulator(scn).run(t_final_s=t_final, dt_s=dt, record_every=every)
    return time.process_time() - t0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--t-final", type=float, default=1800.0)
    a = ap.parse_args()
    n, dt = 4_000, 0.001
    ii = st.paper_scenario("ii")
    ext = dataclasses.replace(ii, controller=st.External(output="u", initial=(1e6, 1e6, 0, 0, 0, 0)))
    cmd = np.array([1e6, 1e6, 0, 0, 0, 0.0])
    best = {k: float("inf") for k in ("ii_steps", "ii_run", "ext_steps", "ext_run", "pid_cont", "pid_10hz")}
    pid = st.stratosphere_scenario("pid")
    pid10 = dataclasses.replace(pid, sample_period_s=0.1)
    for _ in range(a.repeats):
        best["ii_steps"] = min(best["ii_steps"], per_advance(ii, n, dt, None))
        best["ii_run"] = min(best["ii_run"], one_run(ii, n * dt, dt, n))
        best["ext_steps"] = min(best["ext_steps"], per_advance(ext, n, dt, cmd))
        best["ext_run"] = min(best["ext_run"], one_run(ext, n * dt, dt, n))
        best["pid_cont"] = min(best["pid_cont"], one_run(pid, a.t_final, 0.02, 50))
        best["pid_10hz"] = min(best["pid_10hz"], one_run(pid10, a.t_final, 0.02, 50))
    for name, steps, whole in (("I&I (paper)", "ii_steps", "ii_run"), ("External (paper)", "ext_steps", "ext_run")):
        over = (best[steps] - best[whole]) / n * 1e6
        print(f"{name:18s} one step per advance {best[steps] / n * 1e6:7.2f} us/step, one run {best[whole] / n * 1e6:7.2f} "
              f"us/step: overhead {over:6.2f} us per advance")
    print(f"stratosphere PID {a.t_final:.0f} s, dt 0.02: continuous {best['pid_cont']:.3f} s, sampled 10 Hz "
          f"{best['pid_10hz']:.3f} s, ratio {best['pid_10hz'] / best['pid_cont']:.3f}")


if __name__ == "__main__":
    main()
