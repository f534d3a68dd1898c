"""The cost of a Python controller in the loop (``Simulator.run(..., controller=obj)``).

    python benches/python_controller.py [--rounds 3] [--quick]

Prints:

* the per-sample overhead of the Python callback with an empty controller (it returns the same
  zero command every time): the paper scenario (ideal actuators, still air) at Ts = dt = 0.01 s
  for ``--samples`` samples, against the same scenario integrated by the core alone with the
  built-in open loop (the same zero input), in microseconds per sample, and the same for the
  loop written in Python on the stepping API (the former implementation);
* where a sample's time goes at the Python boundary (the loop itself runs in Rust,
  ``_core.Run.drive``): calling the empty ``update``; a fresh ``Measurement`` per sample (what
  the loop would pay instead of reusing one: the array copied, the views made); the stepping
  API's ``Run.measure()`` + ``Run.advance`` over one step, for comparison (the former
  Python loop's two calls);
* the 1800 s stratosphere run (physical actuators, wind, turbulence; dt = 0.02 s) with a
  trivial Python controller (a constant actuator command) at 10 Hz against the same run with
  the built-in PID sampled at 10 Hz, and their ratio (the target: at most 1.5x).

Each pair is alternated ``--rounds`` times in this process and the best CPU time of each
(``time.process_time``: the machine is shared, wall time counts the other processes' load) is
kept; alternation keeps the comparison fair.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import platform
import time

import numpy as np

import stratotrack as st


class Empty:
    """The empty controller: the same zero command at every sample."""

    def __init__(self, output: str = "u"):
        self.output = output
        self._zero = np.zeros(6)

    def reset(self, scenario, t0_s):
        pass

    def update(self, t_s, measurement):
        return self._zero


class Constant(Empty):
    """A trivial controller: a constant actuator set-point (half thrust, level)."""

    def __init__(self):
        super().__init__("actuators")
        self._zero = np.array([5.0e3, 5.0e3, 0.0, 0.0, 0.0, 0.0])


def stepping_loop(scn, ctrl, t_final, dt):
    """The sample loop in Python on the stepping API (``Run.measure``, ``Run.advance``), as
    ``Simulator.run(controller=...)`` ran it before the loop moved into the core."""
    run = st.Simulator(dataclasses.replace(scn, controller=st.External(output=ctrl.output))).start(0.0, dt, 100)
    ctrl.reset(scn, 0.0)
    n = round(t_final / dt)
    for k in range(n + 1):
        run.advance(min((k + 1) * dt, t_final), ctrl.update(run.t, run.measure()))
    return run.result()


def cpu(fn) -> float:
    start = time.process_time()
    fn()
    return time.process_time() - start


def alternate(pairs, rounds):
    best = {name: float("inf") for name, _ in pairs}
    for _ in range(rounds):
        for name, fn in pairs:
            best[name] = min(best[name], cpu(fn))
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--t-final", type=float, default=1800.0)
    args = ap.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")

    dt = 0.01
    t_final = args.samples * dt
    paper = st.paper_scenario("ii")
    ext = dataclasses.replace(paper, sample_period_s=dt)
    core_only = dataclasses.replace(paper, controller=st.OpenLoop())
    best = alternate([
        ("python", lambda: st.Simulator(ext).run(t_final_s=t_final, dt_s=dt, record_every=100, controller=Empty())),
        ("core", lambda: st.Simulator(core_only).run(t_final_s=t_final, dt_s=dt, record_every=100)),
        ("stepping", lambda: stepping_loop(ext, Empty(), t_final, dt)),
    ], args.rounds)
    per_sample_us = (best["python"] - best["core"]) / args.samples * 1e6
    print(f"per-sample overhead of an empty Python controller (Ts = dt = {dt} s, {args.samples} samples): "
          f"{per_sample_us:.1f} us (run {best['python']:.3f} s vs the core alone {best['core']:.3f} s)")
    print(f"  the same loop written in Python with the stepping API (the former loop): "
          f"{(best['stepping'] - best['core']) / args.samples * 1e6:.1f} us")

    run = st.Simulator(dataclasses.replace(ext, controller=st.External(output="u"))).start(0.0, dt, 100)
    zero = np.zeros(6)
    n = min(args.samples, 5000)

    def per_call(fn) -> float:
        start = time.process_time()
        for _ in range(n):
            fn()
        return (time.process_time() - start) / n * 1e6

    k = [0]

    def adv():
        k[0] += 1
        run.advance(k[0] * dt, zero)

    ctrl, m = Empty(), run.measure()
    flat = run._core.measure()
    parts = {"the empty update(t, m) call": per_call(lambda: ctrl.update(0.0, m)),
             "a fresh Measurement (not paid)": per_call(lambda: st.Measurement._from_core(flat.copy())),
             "Run.measure() (stepping API)": per_call(run.measure),
             "Run.advance(one step, command)": per_call(adv)}
    for name, us in parts.items():
        print(f"  {name:34s} {us:7.2f} us")

    strato_pid = dataclasses.replace(st.stratosphere_scenario("pid"), sample_period_s=0.1)
    strato = st.stratosphere_scenario("pid")
    tf = args.t_final
    best = alternate([
        ("python", lambda: st.Simulator(dataclasses.replace(strato, sample_period_s=0.1)).run(
            t_final_s=tf, dt_s=0.02, record_every=50, controller=Constant())),
        ("builtin", lambda: st.Simulator(strato_pid).run(t_final_s=tf, dt_s=0.02, record_every=50)),
    ], args.rounds)
    print(f"{tf:g} s stratosphere run at 10 Hz: trivial Python controller {best['python']:.3f} s, built-in PID "
          f"sampled {best['builtin']:.3f} s, ratio {best['python'] / best['builtin']:.2f}")


if __name__ == "__main__":
    main()
