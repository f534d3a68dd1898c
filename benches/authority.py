"""How much authority does the airship need? (docs/realism.md, "How much authority").

The study ``examples/authority.toml`` flies the stratosphere scenario (docs/model.md section 14)
with each controller (I&I, CE and PID with :data:`stratotrack.STRATOSPHERE_GAINS`, and the LQR
of ``st.lqr_design`` on the nominal preset) over a grid of the thrust limit per propeller
(``actuators.thrust_max_n``, log-spaced 5-80 kN) and the Dryden sigma (every axis, 0-2.4 m/s),
with Monte-Carlo variants at every point (plant drawn by :func:`stratotrack.monte_carlo`, seed
2026, turbulence seed 1..N: the variants of ``benches/stratosphere_tuning.py``). Everything else
is the preset (thrust lag 2 s and rate 2 kN/s, surfaces, wind mean and shear).

Criterion: a controller *holds the path to X m* at a grid point when in at least 90 % of the
variants the run completes and its RMS position error over the window (``rms_window_start_s``
to the end, after the transient) is at most X. The table gives the smallest thrust of the grid
at which it does (for X = 5 m and 20 m), and the fraction of steps at the thrust limit there
(the larger of the two propellers, whole run, median over the variants).

Commands::

    python benches/authority.py write-study [--mc 20] [--t-final 1800] [--window-start 600] [--out examples/authority.toml]
    stratotrack study examples/authority.toml --out authority-results --workers 2
    python benches/authority.py report authority-results [--img docs/img/authority.png]

    python benches/authority.py run --mc 100 --out big-results --workers 2   # a bigger run, one command
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

import stratotrack as st
from stratotrack.study.metrics import MetricSettings
from stratotrack.study.spec import MonteCarloSpec, Outputs, RunSettings, Study

THRUSTS_N = (5000.0, 7940.0, 12600.0, 20000.0, 31700.0, 50400.0, 80000.0)  # 5 kN x 2^(2k/3)
SIGMAS_M_S = (0.0, 0.9, 1.6, 2.4)  # 2.4 m/s: the 1e-5 "severe" value at 20 km
THRESHOLDS_M = (5.0, 20.0)
QUANTILE = 0.9
MC_SEED = 2026
NAMES = {"ii": "I&I", "ce": "CE", "pid": "PID (acceleration)", "lqr": "LQR"}
THRUST, SIGMA = "actuators.thrust_max_n", "wind.turbulence.sigma_m_s"
DATASET = "authority.nc"


def study(mc: int = 20, t_final_s: float = 1800.0, window_start_s: float = 600.0,
          thrusts=THRUSTS_N, sigmas=SIGMAS_M_S) -> Study:
    """The authority study: controllers x thrust limit x sigma x ``mc`` variants."""
    base = st.stratosphere_scenario("ii")
    controllers: Dict[str, Any] = {**st.STRATOSPHERE_GAINS, "lqr": st.lqr_design(base)}
    return Study(name="authority", scenario=base,
                 run=RunSettings(t_final_s=t_final_s, dt_s=0.02, record_every=50, chunk_size=4),
                 controllers=controllers, sweep={THRUST: tuple(thrusts), SIGMA: tuple(sigmas)},
                 monte_carlo=MonteCarloSpec(n=mc, seed=MC_SEED, turbulence_seed_start=1),
                 metrics=MetricSettings(rms_window_start_s=window_start_s),
                 outputs=Outputs(dataset=DATASET, plots=False))


def header(s: Study) -> str:
    n = len(s.plan())
    return (f"# How much authority does the airship need? (docs/realism.md, \"How much authority\")\n"
            f"# Written by `python benches/authority.py write-study --mc {s.monte_carlo.n} --t-final "
            f"{s.run.t_final_s:g} --window-start {s.metrics.rms_window_start_s:g}`: the stratosphere preset, "
            f"the controllers of\n# st.STRATOSPHERE_GAINS and st.lqr_design(st.stratosphere_scenario(\"ii\")) (the "
            f"[controllers.lqr] table), {n} runs.\n"
            "#     stratotrack study examples/authority.toml --out authority-results --workers 2\n"
            "#     python benches/authority.py report authority-results\n")


def write_study(path: str, s: Study) -> None:
    with open(path, "w") as f:
        f.write(header(s) + s.to_toml())


# ------------------------------------------------------------------------------ the report
def _load(folder: str):
    from stratotrack.study.io import open_dataset

    return open_dataset(os.path.join(folder, DATASET))


def holds(ds, threshold_m: float):
    """Per controller, thrust and sigma: the fraction of variants holding ``threshold_m``."""
    rms = ds["rms_position_error_window_m"]
    ok = ds["success"] & (rms <= threshold_m)  # NaN (failed run) compares False
    return ok.mean("variant")


def quantile_rms(ds):
    """The ``QUANTILE`` quantile of the window RMS over the variants (a failed run: infinite):
    the smallest value that at least ``QUANTILE`` of the variants stay within (the
    ``ceil(QUANTILE n)``-th smallest, numpy's ``inverted_cdf``), so it is <= X exactly where
    :func:`holds` gives >= ``QUANTILE`` for X."""
    rms = ds["rms_position_error_window_m"].where(ds["success"], np.inf).fillna(np.inf)
    return rms.quantile(QUANTILE, dim="variant", method="inverted_cdf")


def smallest(ds, threshold_m: float) -> Dict[Tuple[str, float], Optional[float]]:
    frac = holds(ds, threshold_m)
    out: Dict[Tuple[str, float], Optional[float]] = {}
    for c in ds["controller"].values:
        for sg in ds[SIGMA].values:
            f = frac.sel({"controller": c, SIGMA: sg}).values
            good = [F for F, v in zip(ds[THRUST].values, f) if v >= QUANTILE - 1e-12]
            out[(str(c), float(sg))] = float(min(good)) if good else None
    return out


def limit_fraction(ds):
    """Median over variants of the larger propeller's fraction of steps at its thrust limit."""
    lim = ds["position_limited_fraction"].sel(actuator=["F_1", "F_2"]).max("actuator")
    return lim.median("variant")


def report(folder: str, img: Optional[str]) -> str:
    ds = _load(folder)
    n = ds.sizes["variant"]
    lim = limit_fraction(ds)
    q = quantile_rms(ds)
    lines = [f"{int(ds['success'].size)} runs ({n} variants per point), t_final {ds.attrs['t_final_s']:g} s, "
             f"dt {ds.attrs['dt_s']:g} s, RMS window {ds.attrs['rms_window_start_s']:g}-{ds.attrs['t_final_s']:g} s; "
             f"holds = RMS <= X in >= {QUANTILE:.0%} of the variants.\n"]
    sig = [float(s) for s in ds[SIGMA].values]
    for thr in THRESHOLDS_M:
        sm = smallest(ds, thr)
        lines.append(f"Smallest thrust per propeller holding {thr:g} m RMS (kN; in brackets: steps at the thrust "
                     "limit there, median; -: no thrust of the grid):\n")
        lines.append("| controller | " + " | ".join(f"sigma {s:g} m/s" for s in sig) + " |")
        lines.append("| --- |" + " ---: |" * len(sig))
        for c in ds["controller"].values:
            cells = []
            for s in sig:
                F = sm[(str(c), s)]
                if F is None:
                    cells.append("-")
                else:
                    fr = float(lim.sel({"controller": c, SIGMA: s, THRUST: F}))
                    cells.append(f"{F / 1e3:.3g} ({100 * fr:.0f} %)")
            lines.append(f"| {NAMES.get(str(c), str(c))} | " + " | ".join(cells) + " |")
        lines.append("")
    lines.append(f"{QUANTILE:.0%} quantile of the window RMS over the variants (m; inf: more than "
                 f"{n - math.ceil(QUANTILE * n - 1e-9)} of the {n} runs stopped), and the steps at the thrust limit "
                 "(median):\n")
    thr_v = [float(F) for F in ds[THRUST].values]
    lines.append("| controller | sigma (m/s) | " + " | ".join(f"{F / 1e3:.3g} kN" for F in thr_v) + " |")
    lines.append("| --- | ---: |" + " ---: |" * len(thr_v))
    for c in ds["controller"].values:
        for s in sig:
            cells = []
            for F in thr_v:
                sel = {"controller": c, SIGMA: s, THRUST: F}
                v = float(q.sel(sel))
                cells.append(("inf" if not math.isfinite(v) else f"{v:.3g}") + f" ({100 * float(lim.sel(sel)):.0f} %)")
            lines.append(f"| {NAMES.get(str(c), str(c))} | {s:g} | " + " | ".join(cells) + " |")
    if img:
        figure(ds, q, img)
        lines.append(f"\nfigure: {img}")
    return "\n".join(lines)


def figure(ds, q, path: str) -> None:
    import matplotlib
    import matplotlib.ticker

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sig = [float(s) for s in ds[SIGMA].values]
    F = ds[THRUST].values / 1e3
    lim = limit_fraction(ds)
    fig, axes = plt.subplots(2, len(sig), figsize=(3.2 * len(sig), 6.0), sharex=True, sharey="row",
                             squeeze=False)
    for j, s in enumerate(sig):
        ax, bx = axes[0, j], axes[1, j]
        for c in ds["controller"].values:
            v = q.sel({"controller": c, SIGMA: s}).values.astype(float)
            v = np.where(np.isfinite(v), v, 1e5)
            ax.plot(F, v, "o-", label=NAMES.get(str(c), str(c)), ms=3)
            bx.plot(F, 100 * lim.sel({"controller": c, SIGMA: s}).values, "o-", ms=3)
        for thr in THRESHOLDS_M:
            ax.axhline(thr, color="0.5", lw=0.8, ls="--")
        ax.set(xscale="log", yscale="log", title=f"sigma = {s:g} m/s", ylim=(0.5, 2e4))
        bx.set(xscale="log", xlabel="thrust limit per propeller (kN)", ylim=(-3, 103))
        for a in (ax, bx):
            a.xaxis.set_major_locator(matplotlib.ticker.FixedLocator([5, 10, 20, 40, 80]))
            a.xaxis.set_major_formatter(matplotlib.ticker.FixedFormatter(["5", "10", "20", "40", "80"]))
            a.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    axes[0, 0].set_ylabel(f"RMS error, {QUANTILE:.0%} of variants (m)")
    axes[1, 0].set_ylabel("steps at thrust limit (%)")
    axes[0, 0].legend(fontsize=8)
    n = ds.sizes["variant"]
    fig.suptitle(f"Authority on the stratosphere scenario: {n} variants per point, RMS over "
                 f"{ds.attrs['rms_window_start_s']:g}-{ds.attrs['t_final_s']:g} s (a failed run: off the top); below: median "
                 "fraction of steps at the thrust limit",
                 fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    for name in ("write-study", "run"):
        p = sub.add_parser(name)
        p.add_argument("--mc", type=int, default=20, help="Monte-Carlo variants per grid point")
        p.add_argument("--t-final", type=float, default=1800.0, help="horizon (s)")
        p.add_argument("--window-start", type=float, default=600.0, help="start of the RMS window (s)")
        p.add_argument("--out", default="examples/authority.toml" if name == "write-study" else None,
                       required=name == "run", help="the study file" if name == "write-study" else "results folder")
        if name == "run":
            p.add_argument("--workers", type=int, default=2)
    p = sub.add_parser("report")
    p.add_argument("folder")
    p.add_argument("--img", default=None, help="write the figure here (docs/img/authority.png)")
    args = ap.parse_args(argv)
    if args.cmd == "report":
        print(report(args.folder, args.img))
        return 0
    s = study(args.mc, args.t_final, args.window_start)
    if args.cmd == "write-study":
        write_study(args.out, s)
        print(f"wrote {args.out}: {len(s.plan())} runs")
        return 0
    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "authority.toml")
    write_study(path, s)
    rc = subprocess.call([sys.executable, "-m", "stratotrack", "study", path, "--out", args.out,
                          "--workers", str(args.workers)])
    if rc == 0:
        print(report(args.out, os.path.join(args.out, "authority.png")))
    return rc


if __name__ == "__main__":
    sys.exit(main())
