"""Monte-Carlo over the uncertain plant: ``monte_carlo`` draws variants of the paper scenario
(mass, inertias, CG offset and air density around the controller's model), ``run_batch``
runs them in parallel (GIL released), and the per-run summaries become a pandas table.

    python examples/monte_carlo.py                      # 50 runs of 50 s
    STRATOTRACK_EXAMPLE_T_FINAL=2 STRATOTRACK_EXAMPLE_RUNS=4 python examples/monte_carlo.py

Writes ``monte_carlo.csv`` (one row per run: sampled plant, status, final errors) to the
output folder. Needs pandas (``pip install "stratotrack[pandas]"``).
"""

import os
import pathlib
import tempfile

import pandas as pd

import stratotrack as st

T_FINAL_S = float(os.environ.get("STRATOTRACK_EXAMPLE_T_FINAL", "50"))
N_RUNS = int(os.environ.get("STRATOTRACK_EXAMPLE_RUNS", "50"))
OUT = pathlib.Path(os.environ.get("STRATOTRACK_EXAMPLE_OUT") or tempfile.mkdtemp(prefix="stratotrack-"))
OUT.mkdir(parents=True, exist_ok=True)

base = st.paper_scenario("ii")
print(f"relative standard deviations of the draw: {st.DEFAULT_SPREAD}")
scenarios = st.monte_carlo(base, n=N_RUNS, seed=1)  # reproducible: the same seed, the same plants
results = st.run_batch(scenarios, t_final_s=T_FINAL_S, record_every=1000)  # a failed run is a status

table = pd.DataFrame([
    {"run": i, "mass_kg": scn.plant.mass_kg, "rho_kg_m3": scn.plant.rho_kg_m3, **res.summary()}
    for i, (scn, res) in enumerate(zip(scenarios, results))
]).set_index("run")
table.to_csv(OUT / "monte_carlo.csv")

ok = table[table.status == "ok"]
print(f"{len(ok)} of {len(table)} runs completed {T_FINAL_S:g} s")
print(table[["mass_kg", "rho_kg_m3", "final_position_error_m"]].describe().loc[["mean", "std", "min", "max"]])
print(f"wrote {OUT / 'monte_carlo.csv'}")
