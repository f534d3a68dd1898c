"""The stratosphere scenario (1800 s, I&I, actuators + wind + turbulence) under the adaptive
integrator with its switches located (docs/events-adaptive.md): run-max position deviation
from a converged reference (the adaptive run at `--ref-rtol`, default 1e-10, checked against 10x that),
the cheapest rtol within 1 cm, and its time against RK4 at dt = 0.02 s (alternated, best of
`--rounds`). `python benches/stratosphere_events.py [--t 1800] [--rounds 3]`."""

import argparse
import time

import numpy as np

import stratotrack as st


def max_pos_m(a, b):
    return float(np.max(np.linalg.norm(a.x[:, 3:6] - b.x[:, 3:6], axis=1)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--t", type=float, default=1800.0)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--ref-rtol", type=float, default=1e-10)
    a = ap.parse_args()
    sim = st.Simulator(st.stratosphere_scenario("ii", seed=3))
    T, rec = a.t, 0.5

    def adaptive(rtol):
        return sim.run(t_final_s=T, integrator=st.Adaptive(rtol=rtol, record_dt_s=rec))

    ref = adaptive(a.ref_rtol)
    check = adaptive(10 * a.ref_rtol)
    print(f"reference rtol {a.ref_rtol:.0e}: {ref.step_stats}; against rtol {10 * a.ref_rtol:.0e}: {max_pos_m(check, ref):.2e} m", flush=True)
    rk4 = sim.run(t_final_s=T, dt_s=0.02, record_every=25)
    print(f"RK4 dt = 0.02 s: {max_pos_m(rk4, ref):.3e} m", flush=True)
    cheapest = None
    for rtol in (1e-4, 1e-5, 1e-6, 1e-7, 1e-8):
        r = adaptive(rtol)
        e = max_pos_m(r, ref)
        print(f"adaptive rtol {rtol:.0e}: {e:.3e} m, {r.step_stats}", flush=True)
        if cheapest is None and e <= 0.01:
            cheapest = rtol
    if cheapest is None:
        print("no rtol within 1 cm")
        return
    tr, ta = [], []
    for _ in range(a.rounds):
        t0 = time.process_time()
        sim.run(t_final_s=T, dt_s=0.02, record_every=25)
        tr.append(time.process_time() - t0)
        t0 = time.process_time()
        adaptive(cheapest)
        ta.append(time.process_time() - t0)
    print(f"cheapest rtol within 1 cm: {cheapest:.0e}: {min(ta):.3f} s CPU against RK4 dt = 0.02 s {min(tr):.3f} s "
          f"(ratio {min(ta) / min(tr):.2f}, best of {a.rounds} alternated)")


if __name__ == "__main__":
    main()
