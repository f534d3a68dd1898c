"""One-call comparison: :func:`compare` runs named entries side by side and returns their
study metrics as an :class:`xarray.Dataset` on an ``entry`` dimension, the results, and one
figure.

>>> import stratotrack as st
>>> cmp = st.compare({"I&I A": st.paper_scenario("ii"), "PID": st.PidGains()}, t_final_s=20.0)
>>> cmp.dataset["rms_position_error_m"].sel(entry="PID")
>>> fig = cmp.plot()

An entry is a :class:`~stratotrack.Scenario` (run as it is), a controller configuration
(:class:`~stratotrack.AdaptiveGains`, :class:`~stratotrack.PidGains`,
:class:`~stratotrack.CEGains`, :class:`~stratotrack.OpenLoop`: ``base`` with that controller),
or a Python controller (an object of the :class:`~stratotrack.Controller` protocol: ``base``
run with it, which needs ``base.sample_period_s``). Each entry's scenario is renamed to the
entry's name, so the results, the dataset and the figure are labelled by the names given.
The scenarios and controller configurations run in one :func:`~stratotrack.run_batch` (in
parallel, GIL released); Python controllers run one after the other in this thread. The
metrics are those of every study (:mod:`stratotrack.study.metrics`), with the same settings.
A run that fails is a status in the dataset (and a partial result), not an exception.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Dict, List, Mapping, Optional, Union

from ..config.checks import invalid as _err
from ..config.controllers import CONTROLLER_TYPES
from ..config.presets import paper_scenario
from ..config.scenario import Scenario
from ..errors import ConfigurationError, SimulationError
from ..results.result import SimulationResult
from ..run.args import DEFAULT_DT_S
from ..run.batch import run_batch
from ..run.simulator import Simulator
from .metrics import MetricSettings
from .plan import StudyPlan
from .runner import _dataset, _row

__all__ = ["compare", "Comparison"]


@dataclasses.dataclass
class Comparison:
    """What :func:`compare` returns.

    ``dataset``: the study metrics of every entry (``xarray.Dataset``, dimension ``entry``
    with the names as coordinate; ``trace_t``/``trace_x``/``trace_z1``/``trace_u`` on a
    ``time`` dimension when ``traces`` was asked). ``results``: name -> the entry's
    :class:`~stratotrack.SimulationResult` (partial for a run that failed).
    ``scenarios``: name -> the scenario that ran."""

    dataset: Any
    results: Dict[str, SimulationResult]
    scenarios: Dict[str, Scenario]

    @property
    def names(self) -> List[str]:
        """The entries' names, in the order given."""
        return list(self.results)

    def plot(self, ax=None, time_range=None, title: str = ""):
        """One Figure of every entry overlaid: tracking errors, input vector, thrust,
        deflections and control energy (:func:`stratotrack.plot.compare_figure.plot_compare`);
        the title names the entries and what they fly."""
        from ..plot.compare_figure import plot_compare

        return plot_compare(self.results, ax=ax, time_range=time_range, title=title)

    def __getitem__(self, name: str) -> SimulationResult:
        return self.results[name]

    def __repr__(self) -> str:
        ok = [n for n, r in self.results.items() if r.success]
        return f"<stratotrack.Comparison of {len(self.results)} entries {self.names!r}, {len(ok)} completed>"


def _is_python_controller(obj: Any) -> bool:
    return callable(getattr(obj, "update", None)) and callable(getattr(obj, "reset", None)) and hasattr(obj, "output")


def _entry_scenario(name: str, entry: Any, base: Scenario) -> Scenario:
    if isinstance(entry, Scenario):
        scn = entry
    elif isinstance(entry, CONTROLLER_TYPES):
        scn = dataclasses.replace(base, controller=entry)
    elif _is_python_controller(entry):
        scn = base
    else:
        raise _err(f"entries[{name!r}]", entry, "must be a stratotrack.Scenario, a controller configuration "
                                                "(AdaptiveGains, PidGains, CEGains, OpenLoop) or a Python controller "
                                                "(reset, update, output: stratotrack.Controller)")
    return scn if scn.name == name else dataclasses.replace(scn, name=name)


def compare(entries: Mapping[str, Any], t_final_s: float = 100.0, dt_s: float = DEFAULT_DT_S,
            base: Optional[Scenario] = None, traces: bool = False, record_every: int = 100,
            threads: Optional[int] = None, settings: Optional[MetricSettings] = None) -> Comparison:
    """Run every entry of ``entries`` (``{name: scenario, controller configuration or Python
    controller}``) from t = 0 to ``t_final_s`` with RK4 of ``dt_s`` seconds, recording every
    ``record_every`` steps, and return a :class:`Comparison`: the metrics dataset on the
    ``entry`` dimension, the results and :meth:`Comparison.plot`.

    ``base``: the scenario a controller entry is applied to (default: the paper's,
    :func:`~stratotrack.paper_scenario`). ``traces``: also keep every recorded sample of ``x``,
    ``z1`` and ``u`` in the dataset (``trace_*``, NaN after a failure). ``threads``: threads of
    the batch (default all cores). ``settings``: the metrics' band and energy horizon
    (:class:`~stratotrack.study.MetricSettings`). Names must be non-empty strings; bad entries
    raise :class:`~stratotrack.ConfigurationError` naming ``entries[name]``."""
    if not isinstance(entries, Mapping) or not entries:
        raise _err("entries", entries, "must be a non-empty mapping {name: scenario or controller}")
    if base is None:
        base = paper_scenario("ii")
    elif not isinstance(base, Scenario):
        raise _err("base", base, "must be a stratotrack.Scenario or None (the paper's scenario)")
    settings = MetricSettings() if settings is None else settings
    if not isinstance(settings, MetricSettings):
        raise _err("settings", settings, "must be a stratotrack.study.MetricSettings or None")
    names = list(entries)
    for n in names:
        if not isinstance(n, str) or not n:
            raise _err("entries", n, "names must be non-empty strings")
    scenarios = {n: _entry_scenario(n, entries[n], base) for n in names}
    batched = [n for n in names if not _is_python_controller(entries[n])]
    results: Dict[str, SimulationResult] = {}
    if batched:
        runs = run_batch([scenarios[n] for n in batched], t_final_s, dt_s, record_every, threads=threads)
        results.update(zip(batched, runs))
    for n in names:
        if n not in results:
            results[n] = _run_python(scenarios[n], entries[n], t_final_s, dt_s, record_every)
    ordered = {n: results[n] for n in names}
    rows: List[Optional[Dict[str, Any]]] = [_row(ordered[n], settings, 1 if traces else None) for n in names]
    planned: List[Union[Scenario, ConfigurationError]] = [scenarios[n] for n in names]
    plan = StudyPlan(base, planned, {"entry": names}, {})
    ds = _dataset(plan, rows, settings, 1 if traces else None)
    ds.attrs.update({"t_final_s": float(t_final_s), "dt_s": float(dt_s), "record_every": int(record_every),
                     **dataclasses.asdict(settings)})
    return Comparison(ds, ordered, scenarios)


def _run_python(scn: Scenario, controller: Any, t_final_s: float, dt_s: float, record_every: int) -> SimulationResult:
    """A Python controller's run; a run that fails gives its partial result (status set), as
    the batch does."""
    try:
        return Simulator(scn).run(t_final_s=t_final_s, dt_s=dt_s, record_every=record_every,
                                  controller=controller)
    except SimulationError as e:
        part = getattr(e, "partial", None) or getattr(e, "result", None)
        if isinstance(part, SimulationResult):
            return part
        raise
