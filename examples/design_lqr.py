"""Design your own controller: trim the airship, linearise it, design an LQR tracking law on the
linear model, check the closed loop's eigenvalues, and fly it (docs/design-your-own-controller.md).

    python examples/design_lqr.py                          # 1500 s at dt = 0.05 s
    STRATOTRACK_EXAMPLE_T_FINAL=20 python examples/design_lqr.py

Writes ``design_lqr.csv`` (the design's slowest eigenvalues and the run's errors) and
``design_lqr.png`` (position and heading errors over time) to the output folder.
"""

import csv
import dataclasses
import math
import os
import pathlib
import tempfile

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import stratotrack as st  # noqa: E402

T_FINAL_S = float(os.environ.get("STRATOTRACK_EXAMPLE_T_FINAL", "1500"))
OUT = pathlib.Path(os.environ.get("STRATOTRACK_EXAMPLE_OUT") or tempfile.mkdtemp(prefix="stratotrack-"))
OUT.mkdir(parents=True, exist_ok=True)

# 1. The task: a straight level path at 8 m/s and 20 km, heading 40 deg, with the actuators of
#    the stratosphere scenario (10 kN propellers, +-20 deg surfaces, lags and rate limits).
heading = math.radians(40.0)
path = st.Line(start_m=(0.0, 0.0, -20000.0), velocity_m_s=(8.0 * math.cos(heading), 8.0 * math.sin(heading), 0.0))
base = st.Scenario(plant=st.AirshipParams(x_g_m=0.0), trajectory=path, attitude_mode="level",
                   actuators=st.stratosphere_scenario("ii").actuators, name="design-lqr")

# 2. Trim, linearise and solve the Riccati equation (Bryson's-rule weights; the actuator limits
#    set R). lqr_synthesis returns the model with the controller; lqr_design only the controller.
design = st.lqr_synthesis(base)
print(f"trim: pitch {math.degrees(design.trim.x[1]):.2f} deg, u = {np.round(design.trim.u, 1)} (residual {design.trim.residual:.1e})")
slowest = sorted(design.eigenvalues, key=lambda lam: lam.real)[-4:]
print("slowest closed-loop eigenvalues (1/s):", ", ".join(f"{lam:.4f}" for lam in slowest))

# 3. Fly it: start 30 m off the path, 10 deg off its heading.
g0 = design.trim.x[:3]
start = st.InitialState(gamma_rad=(g0[0], g0[1], heading + math.radians(10.0)), zeta_m=(20.0, -25.0, -20005.0),
                        upsilon_m_s=tuple(design.trim.y[3:]))
scn = dataclasses.replace(base, controller=design.controller, initial=start)
res = st.Simulator(scn).run(t_final_s=T_FINAL_S, dt_s=0.05, record_every=20)
err = np.linalg.norm(res.z1[:, 3:], axis=1)
print(f"{res.status}: position error {err[0]:.1f} m -> {err[-1]:.3g} m, heading error {abs(res.z1[-1, 2]):.2e} rad")

with open(OUT / "design_lqr.csv", "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["quantity", "value"])
    for i, lam in enumerate(slowest):
        w.writerow([f"eigenvalue_{i}_real_per_s", f"{lam.real:.6g}"])
    w.writerow(["status", res.status])
    w.writerow(["t_end_s", f"{res.t[-1]:.6g}"])
    w.writerow(["initial_position_error_m", f"{err[0]:.6g}"])
    w.writerow(["final_position_error_m", f"{err[-1]:.6g}"])
    w.writerow(["final_heading_error_rad", f"{abs(res.z1[-1, 2]):.6g}"])

fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
a1.semilogy(res.t, np.maximum(err, 1e-6))
a1.set_ylabel("position error (m)")
a2.plot(res.t, np.degrees(res.z1[:, 2]))
a2.set_ylabel("heading error (deg)")
a2.set_xlabel("t (s)")
fig.suptitle("LQR on a straight level path")
fig.tight_layout()
fig.savefig(OUT / "design_lqr.png", dpi=110)
print(f"wrote {OUT}")
