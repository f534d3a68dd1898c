"""A flyable airship: the "stratosphere" scenario (a 3 km circle at 20 km, 8 m/s) with real
actuators (thrust, vectoring and control-surface limits, lags, rate limits) and wind (3 m/s
mean, shear, Dryden turbulence), flown by the I&I controller with its tuned gains.

    python examples/realism.py                          # 1800 s at dt = 0.02 s
    STRATOTRACK_EXAMPLE_T_FINAL=20 python examples/realism.py

Writes ``actuators.png`` (each channel commanded and applied; F in N, angles in rad), ``overview.png`` and
``realism.csv`` (the fraction of steps each channel spent at its limit, ideal and real) to the
output folder.
"""

import csv
import os
import pathlib
import tempfile

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402

import stratotrack as st  # noqa: E402

T_FINAL_S = float(os.environ.get("STRATOTRACK_EXAMPLE_T_FINAL", "1800"))
OUT = pathlib.Path(os.environ.get("STRATOTRACK_EXAMPLE_OUT") or tempfile.mkdtemp(prefix="stratotrack-"))
OUT.mkdir(parents=True, exist_ok=True)

# the preset: actuators and wind on; wind=False / actuators=False switch either off
real = st.stratosphere_scenario("ii", seed=0)
print(f"actuators: {real.actuators}")
print(f"wind: mean {real.wind.mean_m_s} m/s, shear {real.wind.shear_per_m} 1/s, turbulence {real.wind.turbulence}")
ideal = st.stratosphere_scenario("ii", seed=0, wind=False, actuators=False)

# RK4 at dt = 0.02 s is accurate to 0.1 m with these limits (docs/realism.md, "Step size with limits")
runs = st.run_batch([ideal, real], t_final_s=T_FINAL_S, dt_s=0.02, record_every=50)
rows = []
for label, res in zip(("ideal", "real"), runs):
    s = res.summary()
    print(f"{label:5s}: {res.status}, final position error {s['final_position_error_m']:.3g} m, "
          f"max |sideslip| {abs(res.beta_rad).max():.3g} rad")
    rows.append({"configuration": label, "status": res.status, "final_position_error_m": s["final_position_error_m"],
                 **{f"at_limit_{name}": float(frac) for name, frac in zip(st.ACTUATOR_LABELS, res.position_limited_fraction)}})

res = runs[1]
res.plot().savefig(OUT / "overview.png", dpi=100)
fig, axes = plt.subplots(3, 2, figsize=(11, 8), sharex=True, layout="constrained")
for k, ax in enumerate(axes.flat):  # rows: thrusts, vectoring angles, rudder and elevator
    ax.plot(res.t, res.actuators_cmd[:, k], "--", lw=0.8, label="commanded")
    ax.plot(res.t, res.actuators[:, k], lw=1.2, label="applied")
    lo, hi = res.actuators[:, k].min(), res.actuators[:, k].max()
    pad = 0.25 * (hi - lo) or 0.1 * abs(hi) or 1.0
    ax.set_ylim(lo - pad, hi + pad)  # the commands run far beyond the limits: clip them
    ax.set_title(f"{st.ACTUATOR_LABELS[k]}: at its limit {100 * res.position_limited_fraction[k]:.0f} % of the steps",
                 fontsize="medium")
axes[0, 0].legend(fontsize="small")
for ax in axes[-1]:
    ax.set_xlabel("time t (s)")
fig.savefig(OUT / "actuators.png", dpi=100)

with open(OUT / "realism.csv", "w", newline="") as f:
    writer = csv.DictWriter(f, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
print(f"wrote {OUT}")
