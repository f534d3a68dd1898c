"""Tuning protocol of the certainty-equivalence (Slotine-Li) baseline (docs/model.md section 13).

A documented batch sweep over ``(lambda_per_s, k_s_per_s, gamma_per_j)`` on the paper
scenario (100 s, dt = 1e-3 s, recorded every 0.01 s), run with :func:`stratotrack.run_batch`:

1. reference: I&I gain set A's band-entry time ``t_A`` (first time after which the position
   error stays within 1 m *and* the attitude error within 0.01 rad up to 100 s);
2. admissible: CE runs that complete the 100 s with ``gamma_per_j > 0`` (an adaptive
   controller), a band-entry time within 20 % of ``t_A`` (``|t_CE - t_A| <= 0.2 t_A``) and a
   peak roll ``max |phi| <= 0.2 rad`` (twice I&I A's 0.10 rad: an airship that rolls by more
   than ~11 degrees to correct a position error is not an acceptable operating point; without
   this constraint the energy criterion picks points that roll by 1.1-2.5 rad);
3. choice: among the admissible runs, the one with the least control energy
   ``E = int_0^10 |u|^2 dt`` (the paper's own figure of merit; choosing CE's best point on it
   makes the comparison conservative for the paper's claim that I&I is better); points within
   1 % of that energy count as ties, and the tie with the largest gamma wins (the most adaptive).
   The choice without the roll constraint is printed too.

Both dampings of :class:`stratotrack.CEGains` are swept (``--damping``): the diagonal of docs/model.md section 13
``K = k_s diag(M(thetahat(0)))`` has no admissible point (it rolls by >= 1.08 rad everywhere),
the inertial ``K = k_s P^T M(thetahat(0)) P`` has (the preset ``paper_scenario("ce")``).

Usage::

    python benches/ce_tuning.py [--damping inertial|diagonal] [--csv docs/ce_tuning_inertial.csv]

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
from stratotrack.experiments.paper import ATTITUDE_BAND_RAD, POSITION_BAND_M, band_entry_time

LAMBDAS_PER_S = (1.0, 1.5, 2.0, 2.5, 3.0, 4.0)
K_S_PER_S = (1.0, 1.5, 2.0, 3.0, 4.0, 6.0)
GAMMAS_PER_J = (1e-13, 1e-12, 1e-11, 1e-10, 1e-9)
T_FINAL_S = 100.0
DT_S = 1e-3
RECORD_EVERY = 10
TOLERANCE = 0.2
MAX_ROLL_RAD = 0.2
ENERGY_TIE = 0.01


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


def metrics(res: st.SimulationResult) -> Dict[str, object]:
    nan = float("nan")
    t_band = band_entry_both(res)
    ok = res.success
    return {
        "status": "ok" if ok else res.status[:60],
        "t_band_s": nan if t_band is None else t_band,
        "energy_u_10s": res.energy(10.0) if ok else nan,
        "final_position_error_m": float(np.linalg.norm(res.z1[-1, 3:])) if ok else nan,
        "final_attitude_error_rad": float(np.abs(res.z1[-1, :3]).max()) if ok else nan,
        "peak_roll_rad": float(np.abs(res.x[:, 0]).max()),
        "final_estimate_error_rel": float(np.abs(res.theta_est[-1] / np.asarray(res.theta_true) - 1).max())
        if ok else nan,
    }


def sweep(threads: Optional[int] = None, damping: str = "inertial") -> Dict[str, object]:
    ia = st.run_batch([st.paper_scenario("ii")], T_FINAL_S, DT_S, RECORD_EVERY, threads=threads)[0]
    t_a = band_entry_both(ia)
    assert t_a is not None, "I&I gain set A must enter the band"
    base = st.paper_scenario("ce")
    grid = list(itertools.product(LAMBDAS_PER_S, K_S_PER_S, GAMMAS_PER_J))
    scns = [dataclasses.replace(base, controller=st.CEGains(lam, ks, g, damping), name=f"ce-{lam}-{ks}-{g:g}")
            for lam, ks, g in grid]
    start = time.perf_counter()
    results = st.run_batch(scns, T_FINAL_S, DT_S, RECORD_EVERY, threads=threads)
    wall_s = time.perf_counter() - start
    rows: List[Dict[str, object]] = []
    for (lam, ks, g), res in zip(grid, results):
        m = metrics(res)
        tb = float(m["t_band_s"])  # type: ignore[arg-type]
        in_time = m["status"] == "ok" and g > 0 and math.isfinite(tb) and abs(tb - t_a) <= TOLERANCE * t_a
        adm = in_time and float(m["peak_roll_rad"]) <= MAX_ROLL_RAD  # type: ignore[arg-type]
        rows.append({"damping": damping, "lambda_per_s": lam, "k_s_per_s": ks, "gamma_per_j": g, **m,
                     "in_time": in_time, "admissible": adm})
    return {"t_a_s": t_a, "energy_a_10s": ia.energy(10.0), "rows": rows, "wall_s": wall_s,
            "choice": choose([r for r in rows if r["admissible"]]),
            "choice_without_roll_constraint": choose([r for r in rows if r["in_time"]])}


def choose(rows: List[Dict[str, object]]) -> Optional[Dict[str, object]]:
    """Least E; ties (within ENERGY_TIE) go to the largest gamma."""
    if not rows:
        return None
    e_min = min(float(r["energy_u_10s"]) for r in rows)  # type: ignore[arg-type]
    ties = [r for r in rows if float(r["energy_u_10s"]) <= (1.0 + ENERGY_TIE) * e_min]  # type: ignore[arg-type]
    return max(ties, key=lambda r: float(r["gamma_per_j"]))  # type: ignore[arg-type]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--csv", help="write the whole grid to this CSV file")
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--damping", choices=st.controllers.CE_DAMPINGS, default="inertial")
    args = ap.parse_args()
    out = sweep(args.threads, args.damping)
    rows = out["rows"]
    assert isinstance(rows, list)
    print(f"I&I gain set A: band entry {out['t_a_s']:.2f} s, E(10 s) = {out['energy_a_10s']:.4g}")
    print(f"{len(rows)} CE runs in {out['wall_s']:.1f} s; within |t - t_A| <= {TOLERANCE:.0%} t_A "
          f"(* also peak roll <= {MAX_ROLL_RAD} rad):")
    print("  lambda  k_s   gamma     t_band_s  E_u(10 s)   final pos m  final est rel  peak roll rad")
    for r in rows:
        if r["in_time"]:
            mark = "* " if r["admissible"] else "  "
            print(f"{mark}{r['lambda_per_s']:<7g} {r['k_s_per_s']:<5g} {r['gamma_per_j']:<9.0e} "
                  f"{r['t_band_s']:<9.2f} {r['energy_u_10s']:<11.4g} {r['final_position_error_m']:<12.3g} "
                  f"{r['final_estimate_error_rel']:<14.3g} {r['peak_roll_rad']:.3g}")
    print("choice:", out["choice"])
    print("choice without the roll constraint:", out["choice_without_roll_constraint"])
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
