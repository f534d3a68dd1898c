"""Tuning protocol of the certainty-equivalence (Slotine-Li) baseline (spec section 13).

A documented batch sweep over ``(lambda_per_s, k_s_per_s, gamma_per_j)`` on the paper
scenario (100 s, dt = 1e-3 s, recorded every 0.01 s), run with :func:`stratotrack.run_batch`:

1. reference: I&I gain set A's band-entry time ``t_A`` (first time after which the position
   error stays within 1 m *and* the attitude error within 0.01 rad up to 100 s);
2. admissible: CE runs that complete the 100 s with ``gamma_per_j > 0`` (an adaptive
   controller) and a band-entry time within 20 % of ``t_A``: ``|t_CE - t_A| <= 0.2 t_A``;
3. choice: among the admissible runs, the one with the least control energy
   ``E = int_0^10 |u|^2 dt`` (the paper's own figure of merit; choosing CE's best point on it
   makes the comparison conservative for the paper's claim that I&I is better).

Usage::

    python benches/ce_tuning.py [--csv docs/ce_tuning.csv]

Prints the admissible set and the choice; ``--csv`` writes the whole grid.
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import itertools
import math
import time
from typing import Dict, List, Optional

import numpy as np

import stratotrack as st
from stratotrack.paper import ATTITUDE_BAND_RAD, POSITION_BAND_M, band_entry_time

LAMBDAS_PER_S = (1.0, 1.5, 2.0, 2.5, 3.0, 4.0)
K_S_PER_S = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0)
GAMMAS_PER_J = (1e-13, 1e-12, 1e-11, 1e-10, 1e-9)
T_FINAL_S = 100.0
DT_S = 1e-3
RECORD_EVERY = 10
TOLERANCE = 0.2


def band_entry_both(res: st.SimulationResult) -> Optional[float]:
    """Band entry of position (1 m) and attitude (0.01 rad) together, or None."""
    if not res.success:
        return None
    pe = np.linalg.norm(res.z1[:, 3:], axis=1)
    ae = np.abs(res.z1[:, :3]).max(axis=1)
    tp = band_entry_time(res.t, pe, POSITION_BAND_M)
    ta = band_entry_time(res.t, ae, ATTITUDE_BAND_RAD)
    if tp is None or ta is None:
        return None
    return max(tp, ta)


def metrics(res: st.SimulationResult) -> Dict[str, float]:
    nan = float("nan")
    t_band = band_entry_both(res)
    ok = res.success
    return {
        "status": "ok" if ok else res.status[:60],
        "t_band_s": nan if t_band is None else t_band,
        "energy_u_10s": res.energy(10.0) if ok else nan,
        "final_position_error_m": float(np.linalg.norm(res.z1[-1, 3:])) if ok else nan,
        "final_attitude_error_rad": float(np.abs(res.z1[-1, :3]).max()) if ok else nan,
        "final_estimate_error_rel": float(np.abs(res.theta_est[-1] / np.asarray(res.theta_true) - 1).max())
        if ok else nan,
    }


def sweep(threads: Optional[int] = None) -> Dict[str, object]:
    ia = st.run_batch([st.paper_scenario("A")], T_FINAL_S, DT_S, RECORD_EVERY, threads=threads)[0]
    t_a = band_entry_both(ia)
    assert t_a is not None, "I&I gain set A must enter the band"
    base = st.paper_scenario("ce")
    grid = list(itertools.product(LAMBDAS_PER_S, K_S_PER_S, GAMMAS_PER_J))
    scns = [dataclasses.replace(base, controller=st.CEGains(lam, ks, g), name=f"ce-{lam}-{ks}-{g:g}")
            for lam, ks, g in grid]
    start = time.perf_counter()
    results = st.run_batch(scns, T_FINAL_S, DT_S, RECORD_EVERY, threads=threads)
    wall_s = time.perf_counter() - start
    rows: List[Dict[str, object]] = []
    for (lam, ks, g), res in zip(grid, results):
        m = metrics(res)
        tb = float(m["t_band_s"])  # type: ignore[arg-type]
        adm = m["status"] == "ok" and g > 0 and math.isfinite(tb) and abs(tb - t_a) <= TOLERANCE * t_a
        rows.append({"lambda_per_s": lam, "k_s_per_s": ks, "gamma_per_j": g, **m, "admissible": adm})
    admissible = [r for r in rows if r["admissible"]]
    choice = min(admissible, key=lambda r: r["energy_u_10s"]) if admissible else None
    return {"t_a_s": t_a, "energy_a_10s": ia.energy(10.0), "rows": rows, "choice": choice, "wall_s": wall_s}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", help="write the whole grid to this CSV file")
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args()
    out = sweep(args.threads)
    rows = out["rows"]
    assert isinstance(rows, list)
    print(f"I&I gain set A: band entry {out['t_a_s']:.2f} s, E(10 s) = {out['energy_a_10s']:.4g}")
    print(f"{len(rows)} CE runs in {out['wall_s']:.1f} s; admissible (|t - t_A| <= {TOLERANCE:.0%} t_A):")
    print("lambda  k_s   gamma     t_band_s  E_u(10 s)   final pos m  final est rel")
    for r in rows:
        if r["admissible"]:
            print(f"{r['lambda_per_s']:<7g} {r['k_s_per_s']:<5g} {r['gamma_per_j']:<9.0e} {r['t_band_s']:<9.2f} "
                  f"{r['energy_u_10s']:<11.4g} {r['final_position_error_m']:<12.3g} {r['final_estimate_error_rel']:.3g}")
    print("choice:", out["choice"])
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
