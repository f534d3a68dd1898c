"""I&I vs CE vs PID vs LQR on the paper scenario and the stratosphere scenario
(docs/comparison.md, "LQR baseline"). The LQR is designed by ``st.lqr_design`` on each
scenario's nominal airship (trim at the reference's speed, Bryson weights):

* paper scenario (ideal actuators, 100 s at dt = 1e-3 s): the paper's gain set A, the tuned CE,
  the PID in acceleration mode (the paper's cases of ``stratotrack.experiments.paper``) and the
  LQR with ``u_max`` = 1e6 N per thrust channel (the default 10 kN leaves it 200 m off at
  100 s; 1e8 N stops the run on the roll-rate limit within 0.01 s) and ten times the default
  integral weight (``e_max`` 1 rad s, 200 m s: nothing saturates here, and the straight-flight
  trim misses the helix's feed-forward, which only the integrals remove);
  time inside 1 m and 0.01 rad (the attitude error taken against the trimmed attitude for the
  LQR, which holds its trim pitch ``gamma_0`` by design), final errors, E of u over 0-10 s,
  peak |u|;
* stratosphere scenario (1800 s at dt = 0.02 s) in the study's three configurations (ideal;
  limits; limits + wind), metrics of ``benches/stratosphere_tuning.py``; and ``--mc`` Monte-Carlo
  variants with limits + wind (``stratosphere_tuning.mc_scenarios``: plant drawn, turbulence seed
  1..N; the LQR keeps its nominal design).

Usage::

    python benches/lqr_comparison.py [--mc 20] [--threads N]
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys

import numpy as np

import stratotrack as st
from stratotrack.experiments.paper import CASES, run_case
from stratotrack.experiments.stratosphere_study import CONFIGURATIONS
from stratotrack.results.metrics import band_entry_time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from stratosphere_tuning import DT_S, RECORD_EVERY, T_FINAL_S, WINDOW_S, mc_scenarios, metrics  # noqa: E402

PAPER_CASES = {"I&I A": "ii-A", "CE (tuned)": "ce", "PID (acceleration)": "pid-acceleration"}
PAPER_U_MAX_N = 1.0e6
NAMES = {"ii": "I&I", "ce": "CE", "pid": "PID (acceleration)", "lqr": "LQR"}


def paper_trim(scn: st.Scenario) -> st.TrimResult:
    """Level flight at the helix's speed at the angle of attack that needs no elevator (at zero
    angle of attack the paper's airship, centre of gravity 5 m ahead, needs -13 rad)."""
    from scipy.optimize import brentq

    speed = float(np.hypot(scn.trajectory.radius_m * scn.trajectory.rate_rad_s, scn.trajectory.climb_m_s))

    def at(alpha: float) -> st.TrimResult:
        return st.trim(scn.plant, st.LevelFlight(speed), alpha_rad=alpha)

    return at(brentq(lambda a: at(a).u[5], -0.8, 0.0, xtol=1e-12))


def paper_lqr() -> st.Scenario:
    scn = st.paper_scenario("ii")
    r = 1.0 / np.array([PAPER_U_MAX_N] * 4 + [np.radians(20.0)] * 2) ** 2
    q_i = 1.0 / np.array([1.0] * 3 + [200.0] * 3) ** 2
    return dataclasses.replace(scn, controller=st.lqr_design(scn, r=r, q_i=q_i, at=paper_trim(scn)), name="lqr")


def paper_table() -> None:
    print("Paper scenario, 100 s, dt = 1e-3 s:\n")
    print("| controller | inside 1 m and 0.01 rad from (s) | final pos. err (m) | final att. err (rad) | "
          "E of u over 0-10 s | peak abs u |")
    print("| --- | ---: | ---: | ---: | ---: | ---: |")
    runs = {label: run_case(case, None, 100.0, 1e-3, 10) for label, case in PAPER_CASES.items()}
    runs["LQR"] = run_case("lqr", paper_lqr(), 100.0, 1e-3, 10)
    for label, run in runs.items():
        r = run.result
        pe = np.linalg.norm(r.z1[:, 3:], axis=1)
        g0 = np.array(getattr(r.scenario.controller, "gamma_0", (0.0, 0.0, 0.0)))
        ae = np.abs(r.z1[:, :3] - g0).max(axis=1)
        tp, ta = band_entry_time(r.t, pe, 1.0), band_entry_time(r.t, ae, 0.01)
        both = None if run.error is not None or tp is None or ta is None else max(tp, ta)
        print(f"| {label} | {'-' if both is None else f'{both:.3g}'} | {pe[-1]:.3g} | {ae[-1]:.3g} | "
              f"{r.energy(10.0):.4g} | {np.abs(r.u).max():.3g} |" + ("" if run.error is None else f" {run.status_text}"))
    assert set(PAPER_CASES.values()) <= set(CASES)


def stratosphere_table(mc: int, threads) -> None:
    lqr = st.lqr_design(st.stratosphere_scenario("ii"))
    ctrls = {**st.STRATOSPHERE_GAINS, "lqr": lqr}
    keys, scns = [], []
    for c, gains in ctrls.items():
        for k, (wind, act) in CONFIGURATIONS.items():
            keys.append((c, k))
            scns.append(dataclasses.replace(st.stratosphere_scenario("ii", wind=wind, actuators=act), controller=gains))
    runs = st.run_batch(scns, T_FINAL_S, DT_S, RECORD_EVERY, threads=threads)
    print("\nStratosphere scenario, 1800 s, dt = 0.02 s (RMS over 600-1800 s):\n")
    print("| controller | configuration | status | RMS (m) | final pos. err (m) | peak pos. err (m) | "
          "peak F_cmd (N) | steps at thrust limit | steps at a surface limit |")
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
    for (c, k), r in zip(keys, runs):
        m = metrics(r, WINDOW_S, T_FINAL_S)
        print(f"| {NAMES[c]} | {k} | {m['status'][:30]} | {m['rms_m']:.3g} | {m['final_m']:.3g} | {m['peak_m']:.3g} | "
              f"{m['peak_thrust_cmd_n']:.3g} | {100 * m['thrust_limited_frac']:.0f} % | "
              f"{100 * m['surface_limited_frac']:.0f} % |")
    if mc <= 0:
        return
    print(f"\nMonte-Carlo, {mc} variants (plant and turbulence seed), limits + wind:\n")
    print("| controller | success | RMS median (m) | RMS worst (m) | worst error after 600 s (m) |")
    print("| --- | ---: | ---: | ---: | ---: |")
    for c, gains in ctrls.items():
        rs = st.run_batch(mc_scenarios("ii", gains, mc), T_FINAL_S, DT_S, RECORD_EVERY, threads=threads)
        ms = [metrics(r, WINDOW_S, T_FINAL_S) for r in rs]
        ok = [m for m in ms if m["admissible"]]
        rms = np.array([m["rms_m"] for m in ok]) if ok else np.array([np.nan])
        late = max((m["max_late_m"] for m in ms if np.isfinite(m["max_late_m"])), default=np.nan)
        print(f"| {NAMES[c]} | {len(ok)}/{mc} | {np.median(rms):.3g} | {rms.max():.3g} | {late:.3g} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--mc", type=int, default=20)
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args()
    paper_table()
    stratosphere_table(args.mc, args.threads)


if __name__ == "__main__":
    main()
