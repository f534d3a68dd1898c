"""Where the LQR baseline's linear design stops holding (docs/comparison.md, "LQR baseline"):
one design (``st.lqr_design`` at 8 m/s, the stratosphere scenario's airship, nominal air
density), flown on a straight level path at 20 km from

* initial heading errors of 10-180 degrees,
* initial cross-track position errors of 50 m to 5 km,
* a plant whose air density differs from the design's by a factor 0.5-2 (small initial error),

with and without integral action, with ideal actuators and with the stratosphere scenario's actuators (10 kN, +-20 deg, lags and
rate limits), still air, RK4 at dt = 0.05 s for 3000 s. Per run: status, final position error,
peak position error, time after which the error stays within 1 m, and for the density the
slowest eigenvalue of the nonlinear closed loop linearised at its trim (central differences of
``st.model.closed_loop_rhs``; for a changed density the loop's equilibrium moves, found by
running to rest).

Usage::

    python benches/lqr_limits.py [--threads N]
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math
from typing import List, Optional

import numpy as np

import stratotrack as st
from stratotrack.results.metrics import band_entry_time

SPEED_M_S = 8.0
T_FINAL_S = 3000.0
DT_S = 0.05
RECORD_EVERY = 20
PLANT = st.AirshipParams(x_g_m=0.0)
ACTUATORS = st.stratosphere_scenario("ii").actuators


def base(actuators: Optional[st.Actuators]) -> st.Scenario:
    path = st.Line(start_m=(0.0, 0.0, -2.0e4), velocity_m_s=(SPEED_M_S, 0.0, 0.0))
    return st.Scenario(plant=PLANT, trajectory=path, attitude_mode="level", actuators=actuators, name="lqr-limits")


def started(scn: st.Scenario, d: st.design.LqrDesign, dpsi_rad: float = 0.0, dy_m: float = 0.0,
            plant: Optional[st.AirshipParams] = None) -> st.Scenario:
    g = d.trim.x[:3]
    init = st.InitialState(gamma_rad=(g[0], g[1], g[2] + dpsi_rad), zeta_m=(0.0, dy_m, -2.0e4),
                           upsilon_m_s=tuple(d.trim.y[3:]))
    return dataclasses.replace(scn, controller=d.controller, initial=init, plant=plant or scn.plant)


def row(label: str, r: st.SimulationResult) -> str:
    e = np.linalg.norm(r.z1[:, 3:], axis=1)
    ok = r.success and abs(r.t[-1] - T_FINAL_S) < 1e-6
    tb = band_entry_time(r.t, e, 1.0) if ok else None
    status = "ok" if r.success else r.status.split(":")[0][:40]
    return (f"| {label} | {status} | {e[-1]:.3g} | {e.max():.3g} | {'-' if tb is None else f'{tb:.0f}'} | "
            f"{np.degrees(np.abs(r.z1[:, 2]).max()):.0f} |")


def slowest_eigenvalue(scn: st.Scenario, r: st.SimulationResult) -> float:
    """The slowest eigenvalue's real part (1/s) of the loop linearised at the run's final state
    (without integral action: without the controller's integrals, pure integrators that then
    feed nothing back)."""
    states = st.Simulator(scn).states(T_FINAL_S, DT_S)
    s0, t0 = states[-1], T_FINAL_S
    n = s0.size
    h = np.array([1e-6] * 3 + [1e-3] * 3 + [1e-7] * 3 + [1e-5] * 3 + [1e-3] * (n - 12))
    jac = np.empty((n, n))
    for j in range(n):
        dv = np.zeros(n)
        dv[j] = h[j]
        jac[:, j] = (st.model.closed_loop_rhs(scn, t0, s0 + dv) - st.model.closed_loop_rhs(scn, t0, s0 - dv)) / (2 * h[j])
    if not np.any(np.array(scn.controller.k_i)):  # the integrals feed nothing back: leave them out
        keep = [i for i in range(n) if not 12 <= i < 18]
        jac = jac[np.ix_(keep, keep)]
    return float(np.linalg.eigvals(jac).real.max())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args()
    head = ("| case | status | final pos. err (m) | peak pos. err (m) | within 1 m from (s) | peak heading err (deg) |\n"
            "| --- | --- | ---: | ---: | ---: | ---: |")
    for (act_name, act), integral in itertools.product((("ideal actuators", None), ("stratosphere actuators", ACTUATORS)),
                                                     (True, False)):
        scn = base(act)
        d = st.lqr_synthesis(scn, integral=integral)
        print(f"\n### {act_name}, {'with' if integral else 'without'} integral action; "
              f"design eigenvalues: slowest Re = {d.eigenvalues.real.max():.4f} /s\n")
        print(head)
        cases: List[tuple] = []
        for deg in (10, 30, 60, 90, 120, 150, 179):
            cases.append((f"heading error {deg} deg", started(scn, d, dpsi_rad=math.radians(deg))))
        for dy in (50.0, 200.0, 1000.0, 5000.0):
            cases.append((f"cross-track error {dy:g} m", started(scn, d, dy_m=dy)))
        for f in (0.5, 0.8, 1.25, 2.0):
            p = dataclasses.replace(PLANT, rho_kg_m3=PLANT.rho_kg_m3 * f)
            cases.append((f"air density x {f:g} (20 m off)", started(scn, d, dy_m=20.0, plant=p)))
        runs = st.run_batch([c for _, c in cases], T_FINAL_S, DT_S, RECORD_EVERY, threads=args.threads)
        for (label, c), r in zip(cases, runs):
            line = row(label, r)
            if label.startswith("air density") and r.success:
                line += f" slowest Re {slowest_eigenvalue(c, r):.2e} /s |"
            print(line)


if __name__ == "__main__":
    main()
