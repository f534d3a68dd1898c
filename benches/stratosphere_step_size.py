"""Step size on the "stratosphere" scenario (docs/realism.md, "Step size with limits").

Each controller of :data:`stratotrack.STRATOSPHERE_GAINS`, limits + wind, 600 s, at RK4 steps
0.08, 0.04, 0.02, 0.01 and 0.005 s, recorded every 0.32 s (the same instants at every step):
the largest position difference over the run and the final one against the 0.0025 s run, and
the observed order between successive steps. Clamps and rate limits are kinks in the
right-hand side, so the order drops from RK4's 4 to about 1 wherever a limit is active.

Usage::

    python benches/stratosphere_step_size.py [--t-final 600] [--threads N]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import stratotrack as st

STEPS_S = (0.08, 0.04, 0.02, 0.01, 0.005)
REFERENCE_DT_S = 0.0025
RECORD_DT_S = 0.32  # a multiple of every step


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-final", type=float, default=600.0)
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args()
    print("| controller | dt (s) | status | max position difference (m) | final difference (m) | observed order |")
    print("| --- | ---: | --- | ---: | ---: | ---: |")
    for c in st.STRATOSPHERE_GAINS:
        scn = st.stratosphere_scenario(c)
        dts = STEPS_S + (REFERENCE_DT_S,)
        res = [st.run_batch([scn], args.t_final, dt, int(round(RECORD_DT_S / dt)), threads=args.threads)[0] for dt in dts]
        ref = res[-1]
        prev = None
        for dt, r in zip(STEPS_S, res):
            if not r.success or r.n != ref.n:
                print(f"| {c} | {dt:g} | {r.status[:40]} | - | - | - |")
                prev = None
                continue
            d = np.linalg.norm(r.x[:, 3:] - ref.x[:, 3:], axis=1)
            order = "-" if prev is None or d.max() == 0 else f"{math.log2(prev / d.max()):.2f}"
            print(f"| {c} | {dt:g} | ok | {d.max():.3g} | {d[-1]:.3g} | {order} |")
            prev = d.max()


if __name__ == "__main__":
    main()
