"""Track your own path: a figure-eight (``st.Fourier``: a line plus sinusoids) and a straight
line (``st.Line``), both flown level (zero roll, body x along the path).

    python examples/own_trajectory.py                   # 320 s: one whole figure-eight
    STRATOTRACK_EXAMPLE_T_FINAL=5 python examples/own_trajectory.py

Writes ``figure_eight.png``, ``line.png`` and ``own_trajectory.csv`` (final errors of both
runs) to the output folder.
"""

import csv
import dataclasses
import os
import pathlib
import tempfile

import matplotlib

matplotlib.use("Agg")

import stratotrack as st  # noqa: E402

T_FINAL_S = float(os.environ.get("STRATOTRACK_EXAMPLE_T_FINAL", "320"))
OUT = pathlib.Path(os.environ.get("STRATOTRACK_EXAMPLE_OUT") or tempfile.mkdtemp(prefix="stratotrack-"))
OUT.mkdir(parents=True, exist_ok=True)

base = st.paper_scenario("ii")

# zeta_c(t) = offset + velocity t + sum_k a_k sin(w_k t + ph_k) e_axis_k (m, NED): 400 m north-south,
# 200 m east-west at twice the rate (one loop in 314 s), at 20 km altitude (z is down)
eight = st.Fourier(offset_m=(0.0, 0.0, -20000.0), terms=[("x", 400.0, 0.02, 0.0), ("y", 200.0, 0.04, 0.0)])
# 5 m/s north, climbing 0.5 m/s
line = st.Line(start_m=(0.0, 0.0, -20000.0), velocity_m_s=(5.0, 0.0, -0.5))

rows = []
for name, trajectory in (("figure_eight", eight), ("line", line)):
    # the paper's start (300 m south, 200 m below the path's start): the controller closes the gap
    scenario = dataclasses.replace(base, trajectory=trajectory, attitude_mode="level", name=name)
    result = st.Simulator(scenario).run(t_final_s=T_FINAL_S, dt_s=1e-3, record_every=100)
    s = result.summary()
    rows.append({"trajectory": name, "status": result.status, "t_end_s": s["t_end_s"],
                 "final_position_error_m": s["final_position_error_m"],
                 "final_attitude_error_rad": s["final_attitude_error_rad"]})
    result.plot().savefig(OUT / f"{name}.png", dpi=100)
    print(f"{name}: {result.status}, final position error {s['final_position_error_m']:.3g} m")

with open(OUT / "own_trajectory.csv", "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
print(f"wrote {OUT}")
