"""Study files (TOML): a base scenario, a sweep or a Monte-Carlo spec, run settings, outputs.

::

    name = "gain-sweep"
    scenario_file = "helix.toml"     # or an inline [scenario] table (same keys as a scenario file)

    [run]
    t_final_s = 50.0
    dt_s = 0.001
    record_every = 100
    chunk_size = 8                   # runs per Dask task

    [sweep]                          # and/or [monte_carlo]: n = 100, seed = 1, [monte_carlo.spread]
    "controller.k_p" = [1.0, 2.0, 3.0]
    "plant.mass_kg" = [5.0e4, 5.6e4, 6.2e4]

    [controllers.ii]                 # optional: named controllers, a `controller` dimension
    kind = "ii"
    [controllers.pid]
    kind = "pid"

    [metrics]                        # optional: bands and energy horizon
    position_band_m = 1.0

    [outputs]
    dataset = "study.nc"             # .nc (netCDF, h5netcdf) or .zarr
    traces_every = 0                 # > 0: also write thinned traces to `traces`
    traces = "traces.nc"
    plots = true

A study has at least one of ``[controllers]``, ``[sweep]`` and ``[monte_carlo]``. With
``[monte_carlo]`` alone it is one ``run`` dimension of plant draws; combined with the others,
the grid ``controller x swept paths x variant`` in which every point flies the same variants
(:mod:`stratotrack.study.grid`). ``monte_carlo.turbulence_seed_start = 1`` gives variant ``i``
the turbulence seed ``1 + i`` as well. Swept paths are checked against the base scenario (a
swept ``controller.*`` path against the base's controller).

Every key is checked (unknown keys and wrong types are errors naming the key and its line);
``scenario_file`` is relative to the study file. ``Study.to_toml()`` writes the file back
(exact round trip, the scenario inline).
"""

from __future__ import annotations

import dataclasses
import os
import re
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from ..run.args import check_run_args
from ..run.batch import DEFAULT_SPREAD, MAX_MONTE_CARLO_N, monte_carlo
from ..errors import ConfigurationError
from ..config.scenario import Controller, Scenario
from ..config import toml_writer as tomlw
from ..config.codec import config_error, from_data, to_data
from ..config.toml_files import (read_text, with_source, key_locator, load_scenario, parse_toml, scenario_data,
                                 scenario_from_data)
from .metrics import MetricSettings
from .grid import GridPoints, turbulence_seed, with_turbulence_seed
from .plan import StudyPlan, check_axes, run_study, runs, sweep
from .runner import DEFAULT_CHUNK_SIZE

__all__ = ["Study", "RunSettings", "MonteCarloSpec", "Outputs", "load_study", "loads_study",
           "load_scenario_with_run"]


@dataclass(frozen=True)
class RunSettings:
    """How every run of the study is simulated (see :meth:`Simulator.run`)."""

    t_final_s: float = 100.0
    dt_s: float = 1e-3
    record_every: int = 100
    chunk_size: int = DEFAULT_CHUNK_SIZE

    def __post_init__(self):
        # the simulator's own rules, when the file is read (not after a first chunk has run)
        t_final_s, dt_s, record_every = check_run_args(self.t_final_s, self.dt_s, self.record_every)
        object.__setattr__(self, "t_final_s", t_final_s)
        object.__setattr__(self, "dt_s", dt_s)
        object.__setattr__(self, "record_every", record_every)
        if isinstance(self.chunk_size, bool) or not isinstance(self.chunk_size, int) or self.chunk_size < 1:
            raise config_error("chunk_size", self.chunk_size, "must be an integer >= 1 (runs per Dask task)")


@dataclass(frozen=True)
class MonteCarloSpec:
    """``n`` plant draws (:func:`stratotrack.monte_carlo`): relative standard deviations
    ``spread`` by plant field name. ``turbulence_seed_start``: draw ``i`` also gets the
    turbulence seed ``turbulence_seed_start + i`` (``None``: the base scenario's seed)."""

    n: int = 100
    seed: Optional[int] = None
    spread: Dict[str, float] = field(default_factory=lambda: dict(DEFAULT_SPREAD))
    turbulence_seed_start: Optional[int] = None

    def __post_init__(self):
        if isinstance(self.n, bool) or not isinstance(self.n, int) or not 0 <= self.n <= MAX_MONTE_CARLO_N:
            raise config_error("n", self.n, f"must be an integer in [0, {MAX_MONTE_CARLO_N}] (runs of the study; "
                                            "split larger studies into several files with different seeds)")
        s = self.turbulence_seed_start
        if s is not None and (isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < 2 ** 63 - self.n):
            raise config_error("monte_carlo.turbulence_seed_start", s,
                               "must be an integer >= 0 (variant i gets the turbulence seed start + i)")

    def variants(self, base: Scenario) -> List[Scenario]:
        """The ``n`` variants of ``base``: plant drawn, turbulence seed set."""
        scns = monte_carlo(base, self.n, seed=self.seed, spread=dict(self.spread))
        s0 = self.turbulence_seed_start
        return [with_turbulence_seed(s, None if s0 is None else s0 + i) for i, s in enumerate(scns)]


_FORMATS = (".nc", ".zarr")


@dataclass(frozen=True)
class Outputs:
    """What ``stratotrack study`` writes into its output folder."""

    dataset: str = "study.nc"
    traces: str = "traces.nc"
    traces_every: int = 0
    plots: bool = True

    def __post_init__(self):
        for key in ("dataset", "traces"):
            name = getattr(self, key)
            if not name or os.path.basename(name) != name or not name.endswith(_FORMATS):
                raise config_error(f"outputs.{key}", name, f"must be a file name ending in one of {_FORMATS}")
        if not isinstance(self.plots, (bool, np.bool_)):
            raise config_error("outputs.plots", self.plots, "must be true or false")
        object.__setattr__(self, "plots", bool(self.plots))
        if self.traces_every < 0:
            raise config_error("outputs.traces_every", self.traces_every, "must be >= 0 (0: no traces)")


@dataclass(frozen=True)
class Study:
    """A complete study: at least one of ``controllers`` (``{label: controller}``), ``sweep``
    (``{path: values}``) and ``monte_carlo`` (see the module documentation)."""

    name: str = "study"
    scenario: Scenario = field(default_factory=Scenario)
    scenario_file: Optional[str] = None
    run: RunSettings = field(default_factory=RunSettings)
    sweep: Optional[Dict[str, Tuple[Any, ...]]] = None
    monte_carlo: Optional[MonteCarloSpec] = None
    controllers: Optional[Dict[str, Controller]] = None
    metrics: MetricSettings = field(default_factory=MetricSettings)
    outputs: Outputs = field(default_factory=Outputs)

    def __post_init__(self):
        if self.sweep is None and self.monte_carlo is None and self.controllers is None:
            raise config_error("sweep", self.sweep, "a study has at least one of [controllers], [sweep] and "
                                                    "[monte_carlo]")
        if self.controllers is not None:
            self._check_controllers()
        if self.monte_carlo is not None and self.monte_carlo.turbulence_seed_start is not None:
            if turbulence_seed(self.scenario) is None:
                raise config_error("monte_carlo.turbulence_seed_start", self.monte_carlo.turbulence_seed_start,
                                   "needs a seeded turbulence in the scenario ([scenario.wind.turbulence], e.g. "
                                   'kind = "dryden")')
        if self.monte_carlo is not None:  # checks the spread's keys and values (no draw)
            try:
                monte_carlo(self.scenario, 0, seed=self.monte_carlo.seed, spread=dict(self.monte_carlo.spread))
            except ConfigurationError as e:
                bad = [k for k in self.monte_carlo.spread if repr(k) in str(e)]
                key = f"monte_carlo.spread.{bad[0]}" if bad else "monte_carlo.spread"
                raise config_error(key, self.monte_carlo.spread.get(bad[0]) if bad else self.monte_carlo.spread,
                                   str(e)) from None
        if self.sweep is not None:
            object.__setattr__(self, "sweep", {k: tuple(v) for k, v in dict(self.sweep).items()})
            check_axes(self.scenario, self.sweep)  # the paths and the values' types

    def _check_controllers(self) -> None:
        ctrls = self.controllers
        if not isinstance(ctrls, dict) or not ctrls:
            raise config_error("controllers", ctrls, "must be a non-empty table {label: controller table}")
        for label, c in ctrls.items():
            if not isinstance(label, str) or not label:
                raise config_error("controllers", label, "labels must be non-empty strings")
            try:
                dataclasses.replace(self.scenario, controller=c)
            except ConfigurationError as e:
                raise config_error(f"controllers.{label}", c, str(getattr(e, "reason", None) or e)) from None
        object.__setattr__(self, "controllers", dict(ctrls))

    def plan(self) -> StudyPlan:
        """The runs of the study."""
        mc = self.monte_carlo
        if self.controllers is None and mc is None:
            return sweep(self.scenario, dict(self.sweep or {}))
        seeded = mc is not None and mc.turbulence_seed_start is not None
        if self.controllers is None and self.sweep is None:
            assert mc is not None
            paths = [f"plant.{k}" for k in mc.spread] + (["wind.turbulence.seed"] if seeded else [])
            return runs(mc.variants(self.scenario), coords=paths, base=self.scenario)
        leaves, dims = check_axes(self.scenario, dict(self.sweep)) if self.sweep is not None else ([], {})
        variants = None if mc is None else mc.variants(self.scenario)
        points = GridPoints(self.scenario, self.controllers, leaves, dims,
                            None if variants is None else [(s.plant, turbulence_seed(s) if seeded else None)
                                                           for s in variants])
        coords: Dict[str, List[Any]] = {}
        if mc is not None and variants is not None:
            coords = {f"plant.{k}": [getattr(s.plant, k) for s in variants] for k in mc.spread}
            if seeded:
                coords["wind.turbulence.seed"] = [turbulence_seed(s) for s in variants]
        return StudyPlan(self.scenario, points, points.dims, coords, coord_dim="variant")

    def execute(self, client=None, progress=False):
        """Run the study (:func:`stratotrack.run_study`) and return its dataset."""
        r = self.run
        return run_study(self.plan(), r.t_final_s, r.dt_s, r.record_every, client=client,
                         chunk_size=r.chunk_size if client is not None else None, progress=progress,
                         traces_every=self.outputs.traces_every or None, settings=self.metrics)

    def to_toml(self) -> str:
        """The study file (scenario inline; exact round trip with :func:`loads_study`)."""
        data = to_data(dataclasses.replace(self, scenario_file=None), Study)
        return tomlw.dumps(data)


def loads_study(text: str, source: str = "<string>", base_dir: Optional[str] = None) -> Study:
    """A :class:`Study` from TOML text; ``scenario_file`` is read relative to ``base_dir``."""
    data = parse_toml(text, source)
    locate = key_locator(text)

    def build() -> Study:
        if "scenario_file" not in data:
            return from_data(Study, data, "", locate)
        path = data["scenario_file"]
        if "scenario" in data:
            raise config_error("scenario_file", path, "give either scenario_file or a [scenario] table, not both",
                               locate("scenario_file"))
        if not isinstance(path, str):
            raise config_error("scenario_file", path, "must be a string (a path)", locate("scenario_file"))
        scn = load_scenario(os.path.join(base_dir or os.getcwd(), path))
        return from_data(Study, {**data, "scenario": scenario_data(scn)}, "", locate)

    def located() -> Study:
        try:
            return build()
        except ConfigurationError as e:
            if getattr(e, "line", None) is None and e.param:
                m = re.match(r"sweep\['(.+?)'\]", str(e.param))
                path = m.group(1) if m else str(e.param).split("[")[0]
                line = locate(f"sweep.{path}") if "sweep" in data else None
                line = line if line is not None or "." not in str(e.param) else locate(str(e.param))
                if line is not None:
                    e.line = line  # type: ignore[attr-defined]
                    e.args = (f"{e} (line {line})",) + e.args[1:]
            raise

    return with_source(located, source)


def load_study(path) -> Study:
    """Read a study file (see the module documentation)."""
    return loads_study(read_text(path), os.fspath(path), os.path.dirname(os.path.abspath(path)))


def load_scenario_with_run(path) -> Tuple[Scenario, Optional[RunSettings], Dict[str, Any]]:
    """A scenario file that may carry a ``[run]`` table (``t_final_s``, ``dt_s``,
    ``record_every``, as in a study file), for ``stratotrack run``: ``(scenario, run settings or
    None, the keys the table gave)``. Errors name the file, the key and its line."""
    source = os.fspath(path)
    text = read_text(path)
    data = parse_toml(text, source)
    locate = key_locator(text)
    run = data.pop("run", None)

    def build():
        scn = scenario_from_data(data, "", locate)
        if run is None:
            return scn, None, {}
        if not isinstance(run, dict):
            raise config_error("run", run, "must be a table ([run])", locate("run"))
        if "chunk_size" in run:
            raise config_error("run.chunk_size", run["chunk_size"], "only in a study file (runs per Dask task)",
                               locate("run.chunk_size"))
        settings = from_data(RunSettings, run, "run", locate)
        return scn, settings, dict(run)

    return with_source(build, source)
