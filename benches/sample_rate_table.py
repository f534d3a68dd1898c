"""Tracking error against sample rate on the stratosphere scenario (docs/realism.md, "How fast
must the controller sample?").

    python benches/sample_rate_table.py [--t-final 1800]

Each built-in controller (I&I, CE, PID with the tuned stratosphere gains, physical actuators,
wind and turbulence seed 0) runs continuous and sampled at 50, 10, 5, 2, 1, 0.5 and 0.2 Hz
(dt = 0.02 s); prints the RMS and the largest position error over 600 s .. t_final, or the
failure, as a Markdown table.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

import stratotrack as st

PERIODS = (None, 0.02, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--t-final", type=float, default=1800.0)
    a = ap.parse_args()
    rows = []
    for ts in PERIODS:
        row = ["continuous" if ts is None else f"{1 / ts:g} Hz ({ts:g} s)"]
        for c in ("ii", "ce", "pid"):
            scn = dataclasses.replace(st.stratosphere_scenario(c), sample_period_s=ts)
            try:
                r = st.Simulator(scn).run(t_final_s=a.t_final, dt_s=0.02, record_every=50)
                late = r.t >= 600.0
                e = np.linalg.norm(r.z1[late, 3:], axis=1)
                row.append(f"{np.sqrt(np.mean(e**2)):.2f} / {e.max():.2f}")
            except st.SimulationError as err:
                row.append(f"fails at {err.partial.t[-1]:.0f} s" if err.partial is not None else "fails")
        rows.append(row)
    print("| sample rate | I&I RMS / max (m) | CE RMS / max (m) | PID RMS / max (m) |")
    print("|---|---|---|---|")
    for row in rows:
        print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
