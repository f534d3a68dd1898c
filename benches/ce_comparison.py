"""I&I gain set A against the certainty-equivalence (Slotine-Li) baseline and the PID
(``acceleration`` mode) on the paper scenario, at the operating point chosen by
``benches/ce_tuning.py`` (docs/model.md section 13). Prints the markdown tables of ``docs/comparison.md``
and writes its figures to ``docs/img/``.

* nominal run: 100 s, dt = 1e-3 s, recorded every 0.01 s: band entry (1 m and 0.01 rad
  together), final errors, E = int_0^10 |u|^2 dt and of tau, peak |u|, peak thrusts F_1, F_2,
  the largest relative estimate error over the eight parameters at chosen times;
* CE (tuned): the preset ``paper_scenario("ce")`` (inertial K, lambda = 1.5/s, k_s = 2/s,
  gamma = 1e-12/J); CE (diagonal K): the scaling of docs/model.md section 13 at the point the protocol picks when the
  roll constraint is dropped (lambda = 1/s, k_s = 2/s, gamma = 1e-10/J);
* Monte-Carlo: ``st.monte_carlo(base, 200, seed=2026)`` for each controller (the plants are the
  same 200 draws for all: same seed, same spread), 100 s, recorded every 0.1 s: success
  rate (run completes and ends inside the band), RMS position error over 20-100 s (after the
  transient), worst case over the runs.

Usage::

    python benches/ce_comparison.py [--img docs/img] [--mc 200]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import time
from typing import Dict, List

import numpy as np

import stratotrack as st
from stratotrack.experiments.paper import band_entry_time

CASES = {
    "I&I A": lambda: st.paper_scenario("ii"),
    "CE (tuned)": lambda: st.paper_scenario("ce"),
    # the diagonal K of docs/model.md section 13 at its protocol point without the roll constraint
    "CE (diagonal K)": lambda: dataclasses.replace(
        st.paper_scenario("ce"), controller=st.CEGains(1.0, 2.0, 1e-10, "diagonal"), name="ce-diagonal"),
    "PID (acceleration)": lambda: st.paper_scenario("pid", pid_mode="acceleration"),
}
TIMES_S = (1.0, 5.0, 10.0, 20.0, 50.0, 100.0)
TRANSIENT_S = 20.0


def pos_err(r: st.SimulationResult) -> np.ndarray:
    return np.linalg.norm(r.z1[:, 3:], axis=1)


def att_err(r: st.SimulationResult) -> np.ndarray:
    return np.abs(r.z1[:, :3]).max(axis=1)


def est_err(r: st.SimulationResult) -> np.ndarray:
    """Largest relative estimate error over the eight parameters (n,)."""
    th = np.asarray(r.theta_true)
    return np.abs(r.theta_est / th - 1.0).max(axis=1)


def band_both(r: st.SimulationResult):
    if not r.success:
        return None
    tp, ta = band_entry_time(r.t, pos_err(r), 1.0), band_entry_time(r.t, att_err(r), 0.01)
    return None if tp is None or ta is None else max(tp, ta)


def fmt(v, d=3) -> str:
    if v is None or (isinstance(v, float) and not np.isfinite(v)):
        return "—"
    return f"{v:.{d}g}" if abs(v) >= 1e-2 and abs(v) < 1e5 else f"{v:.{d - 1}e}"


def nominal(img: str) -> Dict[str, st.SimulationResult]:
    scns = [f() for f in CASES.values()]
    start = time.perf_counter()
    runs = dict(zip(CASES, st.run_batch(scns, t_final_s=100.0, dt_s=1e-3, record_every=10)))
    print(f"<!-- nominal runs: {time.perf_counter() - start:.1f} s -->\n")
    names = list(runs)
    print("| | " + " | ".join(names) + " |")
    print("|---|" + "---:|" * len(names))

    def row(label, f):
        print(f"| {label} | " + " | ".join(f(runs[n]) for n in names) + " |")

    row("inside 1 m and 0.01 rad from (s)", lambda r: fmt(band_both(r)))
    row("final position error (m)", lambda r: fmt(pos_err(r)[-1]))
    row("final attitude error (rad)", lambda r: fmt(att_err(r)[-1]))
    row("E of u over 0-10 s", lambda r: fmt(r.energy(10.0, "u"), 4))
    row("E of tau (raw output) over 0-10 s", lambda r: fmt(r.energy(10.0, "tau"), 4))
    row("peak \\|u\\|", lambda r: fmt(np.linalg.norm(r.u, axis=1).max()))
    row("peak thrust F_1 (N)", lambda r: fmt(np.abs(r.actuators[:, 0]).max()))
    row("peak thrust F_2 (N)", lambda r: fmt(np.abs(r.actuators[:, 1]).max()))
    row("peak \\|tau\\|", lambda r: fmt(np.linalg.norm(r.tau, axis=1).max()))
    row("peak roll \\|phi\\| (rad)", lambda r: fmt(np.abs(r.x[:, 0]).max()))
    row("peak pitch \\|theta\\| (rad)", lambda r: fmt(np.abs(r.x[:, 1]).max()))
    row("peak roll rate \\|p\\| (rad/s)", lambda r: fmt(np.abs(r.y[:, 0]).max()))
    for tt in TIMES_S:
        row(f"max relative estimate error at {tt:g} s",
            lambda r, tt=tt: fmt(est_err(r)[int(np.argmin(np.abs(r.t - tt)))]))
    print()
    print("Final relative estimate error per parameter:\n")
    print("| parameter | " + " | ".join(names) + " |")
    print("|---|" + "---:|" * len(names))
    for j, lab in enumerate(st.THETA_LABELS):
        th = runs[names[0]].theta_true[j]
        print(f"| theta_{j + 1} = {lab} | " + " | ".join(fmt(runs[n].theta_est[-1, j] / th - 1) for n in names) + " |")
    print()
    figures(runs, img)
    return runs


def figures(runs: Dict[str, st.SimulationResult], img: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(img, exist_ok=True)
    from stratotrack.plot.figures import plot_comparison

    fig = plot_comparison({"ii-A": runs["I&I A"], "ce": runs["CE (tuned)"],
                           "ce-diagonal": runs["CE (diagonal K)"], "pid-acceleration": runs["PID (acceleration)"]})
    fig.savefig(os.path.join(img, "comparison_ce.png"), dpi=100)
    plt.close(fig)
    fig, axs = plt.subplots(2, 4, figsize=(13, 6), sharex=True, layout="constrained")
    styles = {"I&I A": dict(color="C0", lw=1.5), "CE (tuned)": dict(color="C9", lw=1.5, ls="-."),
              "CE (diagonal K)": dict(color="C8", lw=1.2, ls="--"),
              "PID (acceleration)": dict(color="C3", lw=1.0, ls=":")}
    for j, a in enumerate(axs.ravel()):
        for n, r in runs.items():
            a.plot(r.t, 100.0 * (r.theta_est[:, j] / r.theta_true[j] - 1.0), label=n, **styles[n])
        a.axhline(0.0, color="0.4", lw=0.8)
        a.set_title(f"theta_{j + 1} = {st.THETA_LABELS[j]}", fontsize="small")
        a.set_xscale("symlog", linthresh=1.0)
        a.grid(True, alpha=0.3)
    for a in axs[1]:
        a.set_xlabel("time t (s)")
    for a in axs[:, 0]:
        a.set_ylabel("estimate error (% of theta)")
    axs[0, 0].legend(fontsize="small")
    fig.suptitle("Parameter estimates: I&I thetahat + kappa, CE thetahat, PID nominal thetahat(0)", fontsize="medium")
    fig.savefig(os.path.join(img, "estimates_ce.png"), dpi=100)
    plt.close(fig)


def monte_carlo(n: int, img: str) -> None:
    names = list(CASES)
    stats: Dict[str, Dict[str, float]] = {}
    rms_all: Dict[str, np.ndarray] = {}
    start = time.perf_counter()
    for name, f in CASES.items():
        scns = st.monte_carlo(f(), n=n, seed=2026)
        res = st.run_batch(scns, t_final_s=100.0, dt_s=1e-3, record_every=100)
        ok = [r for r in res if r.success]
        inside = [r for r in ok if pos_err(r)[-1] <= 1.0 and att_err(r)[-1] <= 0.01]
        rms: List[float] = []
        for r in ok:
            m = r.t >= TRANSIENT_S
            rms.append(float(np.sqrt(np.mean(pos_err(r)[m] ** 2))))
        rms_arr = np.array(rms)
        rms_all[name] = rms_arr
        bands = [band_both(r) for r in ok]
        stats[name] = {
            "completed": len(ok) / n,
            "success": len(inside) / n,
            "rms_median": float(np.median(rms_arr)) if len(rms_arr) else float("nan"),
            "rms_p95": float(np.percentile(rms_arr, 95)) if len(rms_arr) else float("nan"),
            "rms_worst": float(rms_arr.max()) if len(rms_arr) else float("nan"),
            "final_pos_worst": max(pos_err(r)[-1] for r in ok) if ok else float("nan"),
            "band_worst": max((b if b is not None else np.inf) for b in bands) if ok else float("nan"),
            "est_final_median": float(np.median([est_err(r)[-1] for r in ok])) if ok else float("nan"),
        }
    print(f"<!-- Monte-Carlo: {len(CASES) * n} runs in {time.perf_counter() - start:.1f} s -->\n")
    print(f"Monte-Carlo, {n} plants (st.monte_carlo seed 2026, DEFAULT_SPREAD), 100 s each:\n")
    print("| | " + " | ".join(names) + " |")
    print("|---|" + "---:|" * len(names))
    rows = [
        ("runs completed", lambda s: f"{100 * s['completed']:.1f} %"),
        ("success (ends inside 1 m and 0.01 rad)", lambda s: f"{100 * s['success']:.1f} %"),
        (f"RMS position error over {TRANSIENT_S:g}-100 s, median (m)", lambda s: fmt(s["rms_median"])),
        ("... 95th percentile (m)", lambda s: fmt(s["rms_p95"])),
        ("... worst run (m)", lambda s: fmt(s["rms_worst"])),
        ("worst final position error (m)", lambda s: fmt(s["final_pos_worst"])),
        ("latest band entry (s)", lambda s: fmt(s["band_worst"])),
        ("final max relative estimate error, median", lambda s: fmt(s["est_final_median"])),
    ]
    for label, cell in rows:
        print(f"| {label} | " + " | ".join(cell(stats[nm]) for nm in names) + " |")
    print()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4), layout="constrained")
    ax.boxplot([rms_all[nm] for nm in names], tick_labels=names, whis=(0, 100))
    ax.set_yscale("log")
    ax.set_ylabel(f"RMS position error over {TRANSIENT_S:g}-100 s (m)")
    ax.set_title(f"Monte-Carlo over {n} plants (whiskers: min-max)", fontsize="medium")
    ax.grid(True, alpha=0.3)
    fig.savefig(os.path.join(img, "monte_carlo_ce.png"), dpi=100)
    plt.close(fig)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--img", default="docs/img")
    ap.add_argument("--mc", type=int, default=200)
    args = ap.parse_args()
    nominal(args.img)
    monte_carlo(args.mc, args.img)


if __name__ == "__main__":
    main()
