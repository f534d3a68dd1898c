"""Figure of the adaptive integrator's step-size history on paper scenario A
(docs/img/step_size_history.png), from the CSV files written by
``cargo bench --bench time_to_accuracy`` (target/step_history_100s.csv, ..._1000s.csv).

    MPLBACKEND=Agg python benches/plot_step_history.py [--out docs/img/step_size_history.png]
"""

from __future__ import annotations

import argparse
import os

import matplotlib.pyplot as plt
import numpy as np

#: RK4's largest step meeting the 1e-6 m criterion over 0-100 s (docs/step-size.md).
RK4_DT_S = 2.5e-3


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/img/step_size_history.png")
    ap.add_argument("--dir", default="target")
    args = ap.parse_args()
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    for ax, horizon in zip(axes, (100, 1000)):
        path = os.path.join(args.dir, f"step_history_{horizon}s.csv")
        d = np.loadtxt(path, delimiter=",", skiprows=1)
        t, h = d[:, 0], d[:, 1]
        ax.semilogy(t, h, lw=1.0, label=f"Tsit5 ({len(t)} steps)")
        ax.axhline(RK4_DT_S, color="k", ls="--", lw=0.8,
                   label=f"RK4 dt = {RK4_DT_S:g} s ({int(horizon / RK4_DT_S)} steps)")
        ax.set_xlabel("t (s)")
        ax.set_ylabel("accepted step h (s)")
        ax.set_title(f"paper scenario A, 0-{horizon} s, run-max position error <= 1e-6 m")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
