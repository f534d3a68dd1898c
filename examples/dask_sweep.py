"""A gain x mass sweep on a Dask cluster: here a ``LocalCluster`` of threads in this process;
pass a ``Client`` of a real cluster (``Client("tcp://host:8786")``) to run the same plan there.
The dataset is the same bit for bit wherever it runs (``wall_time_s`` aside).

    python examples/dask_sweep.py                       # 3 x 3 runs of 100 s
    STRATOTRACK_EXAMPLE_T_FINAL=2 python examples/dask_sweep.py

Writes ``sweep.nc`` (the xarray dataset of per-run metrics on the dimensions ``controller.k_p``
x ``plant.mass_kg``) and ``sweep.csv`` (the same as a table) to the output folder. Needs
``pip install "stratotrack[scale,pandas]"``.
"""

import os
import pathlib
import tempfile

from dask.distributed import Client, LocalCluster

import stratotrack as st

T_FINAL_S = float(os.environ.get("STRATOTRACK_EXAMPLE_T_FINAL", "100"))
OUT = pathlib.Path(os.environ.get("STRATOTRACK_EXAMPLE_OUT") or tempfile.mkdtemp(prefix="stratotrack-"))
OUT.mkdir(parents=True, exist_ok=True)

base = st.paper_scenario("ii")
plan = st.sweep(base, {"controller.k_p": [1.0, 2.0, 3.0], "plant.mass_kg": [5.0e4, 5.6e4, 6.2e4]})
print(f"{len(plan)} runs on the grid {plan.shape}")

if __name__ == "__main__":  # a cluster of worker processes re-imports this file: keep the run here
    # one worker, two threads: each chunk is one run_batch with the GIL released
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        ds = plan.run(t_final_s=T_FINAL_S, record_every=100, client=client, chunk_size=3)

    print(ds["final_position_error_m"].to_pandas())  # rows k_p, columns mass
    ds.to_netcdf(OUT / "sweep.nc", engine="h5netcdf")
    ds.drop_dims("actuator").to_dataframe().to_csv(OUT / "sweep.csv")  # one row per run (the per-channel metrics left out)
    print(f"{int(ds.success.sum())} of {ds.success.size} runs completed; wrote {OUT}")
