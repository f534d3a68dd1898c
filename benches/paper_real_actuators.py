"""The paper's own scenario (docs/model.md section 8) under the actuators of section 14, and
with the section 14 wind: what happens to gain sets A and B, the CE baseline and the PID
(acceleration mode) when the airship has 10 kN propellers and +-20 deg surfaces.

Three configurations of each case: ``ideal`` (the paper), ``limits`` (the section 14 actuators:
limits, lags, rates) and ``limits+wind`` (also the section 14 wind: 3 m/s from the west, 2 m/s
per km of shear around 20 km, Dryden sigma 0.9 m/s, seed 0). The attitude mode stays the
paper's Frenet mode. 100 s at dt = 1e-3 s (the paper's step; its gain set A has fast modes),
recorded every 0.1 s.

Usage::

    python benches/paper_real_actuators.py [--t-final 100] [--threads N]
"""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any, Dict

import numpy as np

import stratotrack as st
from stratotrack.experiments.paper import band_entry_time

DT_S = 1e-3
RECORD_EVERY = 100
#: case -> (controller kind, I&I gain set); the PID in its acceleration mode
CASES = {"A": ("ii", "A"), "B": ("ii", "B"), "ce": ("ce", "A"), "pid": ("pid", "A")}


def scenarios() -> Dict[tuple, st.Scenario]:
    strato = st.stratosphere_scenario("ii")
    out = {}
    for name, (c, gains) in CASES.items():
        base = st.paper_scenario(c, pid_mode="acceleration", gains=gains)
        out[(name, "ideal")] = base
        out[(name, "limits")] = dataclasses.replace(base, actuators=strato.actuators, name=f"{base.name}-limits")
        out[(name, "limits+wind")] = dataclasses.replace(base, actuators=strato.actuators, wind=strato.wind,
                                                         name=f"{base.name}-limits-wind")
    return out


def metrics(r: st.SimulationResult) -> Dict[str, Any]:
    e = np.linalg.norm(r.z1[:, 3:], axis=1)
    a = np.abs(r.z1[:, :3]).max(axis=1)
    tb = band_entry_time(r.t, e, 1.0) if r.success else None
    steps = max(r.steps, 1)
    return {"status": "ok" if r.success else r.status[:50], "t_end_s": float(r.t[-1]),
            "final_pos_m": float(e[-1]), "peak_pos_m": float(e.max()), "final_att_rad": float(a[-1]),
            "t_band_1m_s": tb, "peak_F_cmd_n": float(r.actuators_cmd[:, :2].max()),
            "F_limited": float(r.position_limited_steps[:2].max() / steps),
            "surf_limited": float(r.position_limited_steps[4:].max() / steps),
            "peak_dE_cmd": float(np.abs(r.actuators_cmd[:, 5]).max()),
            "min_pitch_deg": float(np.degrees(r.x[:, 1].min()))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-final", type=float, default=100.0)
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args()
    scns = scenarios()
    res = st.run_batch(list(scns.values()), args.t_final, DT_S, RECORD_EVERY, threads=args.threads)
    print("| case | configuration | status | t end (s) | final pos. err (m) | peak (m) | final att. err (rad) | "
          "1 m band from (s) | peak F_cmd (N) | F at limit | surfaces at limit | peak abs dE_cmd | min pitch (deg) |")
    print("| --- | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for (name, conf), r in zip(scns, res):
        m = metrics(r)
        tb = "-" if m["t_band_1m_s"] is None else f"{m['t_band_1m_s']:.3g}"
        print(f"| {name} | {conf} | {m['status']} | {m['t_end_s']:.4g} | {m['final_pos_m']:.4g} | {m['peak_pos_m']:.4g} | "
              f"{m['final_att_rad']:.3g} | {tb} | {m['peak_F_cmd_n']:.3g} | {100 * m['F_limited']:.0f} % | "
              f"{100 * m['surf_limited']:.0f} % | {m['peak_dE_cmd']:.3g} | {m['min_pitch_deg']:.3g} |")


if __name__ == "__main__":
    main()
