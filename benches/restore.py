"""The cost of ``Run.restore(snapshot)`` against the run's time (docs/stepping.md).

    python benches/restore.py [--rounds 5]

A stepped run of the stratosphere scenario (wind and Dryden turbulence, dt = 0.02 s, one
recorded sample per 1000 steps so that the record stays small) is advanced to each time of
``--times`` and snapshotted there; each snapshot is then restored ``--repeats`` times onto a
fresh run, alternating the times round by round, and the best CPU time per restore
(``time.process_time``) is printed. Restoring seeks the turbulence stepper
(``TurbulenceStepper::seek2``): the cost should not grow with the time. The record's share
(it grows with the samples recorded) is the same few samples at every time here.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import stratotrack as st


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=200)
    ap.add_argument("--times", type=float, nargs="+", default=[20.0, 200.0, 2000.0, 20000.0])
    args = ap.parse_args()
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs")
    scn = st.stratosphere_scenario("pid")
    dt, every = 0.02, 1000
    snaps = {}
    for t in args.times:
        # the same number of recorded samples at every time: start 20 s before it
        run = st.Simulator(scn).start(t0_s=t - 20.0, dt_s=dt, record_every=every)
        run.advance(t)
        snaps[t] = run.snapshot()
    target = st.Simulator(scn).start(dt_s=dt, record_every=every)
    best = {t: float("inf") for t in args.times}
    for _ in range(args.rounds):
        for t, snap in snaps.items():
            start = time.process_time()
            for _ in range(args.repeats):
                target.restore(snap)
            best[t] = min(best[t], (time.process_time() - start) / args.repeats)
    for t in args.times:
        print(f"restore at t = {t:8g} s ({round(t / dt):8d} steps): {best[t] * 1e6:8.1f} us")


if __name__ == "__main__":
    main()
