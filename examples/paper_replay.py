"""Replay the paper's simulation: the helix tracked by the I&I adaptive controller, gain set A.

    python examples/paper_replay.py                     # 100 s, the paper's horizon
    STRATOTRACK_EXAMPLE_T_FINAL=5 STRATOTRACK_EXAMPLE_OUT=out python examples/paper_replay.py

Writes ``paper_A.png`` (the overview figure: 3-D path, errors, estimates, input) and
``paper_A.csv`` (every recorded signal) to the output folder, and prints the final errors and
the paper's control-energy index.
"""

import os
import pathlib
import tempfile

import matplotlib

matplotlib.use("Agg")  # files only, no window

import stratotrack as st  # noqa: E402

T_FINAL_S = float(os.environ.get("STRATOTRACK_EXAMPLE_T_FINAL", "100"))
OUT = pathlib.Path(os.environ.get("STRATOTRACK_EXAMPLE_OUT") or tempfile.mkdtemp(prefix="stratotrack-"))
OUT.mkdir(parents=True, exist_ok=True)

scenario = st.paper_scenario("ii")  # gain set A: k_p = 3, k_d = 3, k_z = 10, delta = 100; gains="B", or "pid", "ce"
result = st.Simulator(scenario).run(t_final_s=T_FINAL_S, dt_s=1e-3, record_every=100)

summary = result.summary()
print(f"{result.name}: {result.status}, {result.n} samples up to t = {result.t[-1]:g} s")
print(f"final position error {summary['final_position_error_m']:.3g} m, "
      f"attitude error {summary['final_attitude_error_rad']:.3g} rad")
print(f"control energy over the first {min(10.0, T_FINAL_S):g} s: {result.energy(t_end_s=min(10.0, T_FINAL_S)):.3g} N^2 s")

result.plot().savefig(OUT / "paper_A.png", dpi=100)
result.to_csv(OUT / "paper_A.csv")
print(f"wrote {OUT / 'paper_A.png'} and {OUT / 'paper_A.csv'}")
