"""Run the study file ``examples/study.toml`` (16 Monte-Carlo variants of the paper scenario,
gain set B) from Python. The same file runs from the command line:

    stratotrack study examples/study.toml --out study-results

    python examples/toml_study.py                       # the file's 100 s
    STRATOTRACK_EXAMPLE_T_FINAL=2 python examples/toml_study.py

Writes ``study.nc`` (the dataset the file names), ``study.csv`` and ``study.toml`` (the study
as it ran, scenario inline) to the output folder. Needs ``pip install "stratotrack[scale,pandas]"``.
"""

import dataclasses
import os
import pathlib
import tempfile

import stratotrack as st

OUT = pathlib.Path(os.environ.get("STRATOTRACK_EXAMPLE_OUT") or tempfile.mkdtemp(prefix="stratotrack-"))
OUT.mkdir(parents=True, exist_ok=True)

study = st.load_study(pathlib.Path(__file__).with_name("study.toml"))  # strict: a wrong key names its line
if "STRATOTRACK_EXAMPLE_T_FINAL" in os.environ:  # a shorter horizon than the file's
    study = dataclasses.replace(study, run=dataclasses.replace(study.run, t_final_s=float(os.environ["STRATOTRACK_EXAMPLE_T_FINAL"])))
print(f"{study.name}: {study.monte_carlo.n} runs of {study.run.t_final_s:g} s, spread {study.monte_carlo.spread}")

ds = study.execute()  # or study.execute(client=dask_client) on a cluster
ds.to_netcdf(OUT / study.outputs.dataset, engine="h5netcdf")
ds.drop_dims("actuator").to_dataframe().to_csv(OUT / "study.csv")  # one row per run
(OUT / "study.toml").write_text(study.to_toml())

print(ds.drop_dims("actuator").to_dataframe()[["plant.mass_kg", "final_position_error_m", "band_entry_time_s"]].describe().T)
print(f"{int(ds.success.sum())} of {ds.success.size} runs completed; wrote {OUT}")
