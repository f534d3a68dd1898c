"""Studies at scale: sweeps and Monte-Carlo studies as labelled datasets, locally or on Dask,
and scenario and study files (TOML). See ``docs/scaling.md``.

>>> import stratotrack as st
>>> plan = st.sweep(st.paper_scenario("ii"), {"controller.k_p": [1.0, 3.0], "plant.mass_kg": [5.0e4, 6.0e4]})
>>> ds = plan.run(t_final_s=20.0, record_every=100)              # xarray.Dataset, dims k_p x mass
>>> ds = st.run_study(st.monte_carlo(st.paper_scenario("ii"), 50, seed=1), t_final_s=20.0)
>>> ds = plan.run(t_final_s=20.0, client=dask_client)            # same dataset, on a cluster

``xarray`` (and ``dask[distributed]`` for ``client=``) come with ``pip install "stratotrack[scale]"``.
"""

from ..config.codec import kind_of, register_kind
from ..config.toml_files import load_scenario, loads_scenario, scenario_to_toml
from .metrics import Metric, MetricSettings, register_metric, registered_metrics
from .grid import GridPoints
from .plan import StudyPlan, SweepPoints, run_study, runs, sweep
from .runner import DEFAULT_CHUNK_SIZE

__all__ = [
    "sweep",
    "runs",
    "StudyPlan",
    "SweepPoints",
    "GridPoints",
    "run_study",
    "DEFAULT_CHUNK_SIZE",
    "Metric",
    "MetricSettings",
    "registered_metrics",
    "register_metric",
    "register_kind",
    "kind_of",
    "load_scenario",
    "loads_scenario",
    "scenario_to_toml",
]
