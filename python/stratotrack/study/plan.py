"""What a study runs: a :class:`StudyPlan` is a list of scenarios laid out on labelled
dimensions. :func:`sweep` builds the cartesian grid over dotted field paths (the swept values
become the dimensions of the result); :func:`runs` takes any list of scenarios (for example
from :func:`stratotrack.monte_carlo`) on one ``run`` dimension, with the parameters that vary
between them as coordinates.

A sweep's points are built lazily: ``plan.scenarios`` is a :class:`SweepPoints` sequence that
builds (and validates) the scenario of a grid point when it is asked for and keeps none, and the
study runner asks for them chunk by chunk, so the memory of a study does not grow with its grid
(only its per-run metrics do: :data:`MAX_STUDY_RUNS`).

A grid point whose configuration is invalid (a gain condition broken, a negative mass, ...) is
not an error of the study: it becomes a run with status ``ConfigurationError``. A path that does
not exist, or a value of the wrong type, is an error at once (it is a mistake in the study).
"""

from __future__ import annotations

import itertools
import math
import operator
from collections.abc import Sequence as SequenceABC
from dataclasses import dataclass, field
from typing import Any, Dict, Iterator, List, Mapping, Optional, Sequence, Union

from ..errors import ConfigurationError
from ..config.scenario import Scenario
from ..config.codec import config_error, convert
from ..config.paths import flatten, resolve, set_paths
from ..run.args import DEFAULT_DT_S
from .metrics import MetricSettings
from .runner import Progress, run_plan

__all__ = ["StudyPlan", "SweepPoints", "sweep", "runs", "check_axes", "run_study", "MAX_STUDY_RUNS"]

_SCALARS = (bool, int, float, str)
#: Most runs of one study (grid points of one :func:`sweep`, scenarios of one :func:`runs`),
#: checked before any scenario is built. A deliberate limit on what one study holds and takes,
#: not on the grid's memory (its points are built chunk by chunk, see :class:`SweepPoints`):
#: every run's metrics are held until the dataset is built (about 3 kB each with the dataset's
#: arrays: 0.3 GB at the limit) and a run of the paper case takes about 0.1 s of one core per
#: 10 s simulated (1e5 runs: about a day on a laptop). The same cap as
#: :data:`stratotrack.MAX_MONTE_CARLO_N`; split larger studies.
MAX_STUDY_RUNS = 100_000


class SweepPoints(SequenceABC):
    """The grid points of a :func:`sweep` in C order (the first path varies slowest), as a
    read-only sequence that builds the scenario of a point (or the
    :class:`ConfigurationError` of an invalid one) each time it is asked for and stores none:
    ``len(points)`` is the grid's size, ``points[i]`` one point, iteration builds them one by
    one. Equal points are built equal (the same ``set_paths`` on the same base)."""

    def __init__(self, base: Scenario, leaves: List[Any], dims: Dict[str, List[Any]]):
        self._base, self._leaves, self._dims = base, leaves, dims
        self._shape = tuple(len(v) for v in dims.values())
        self._n = math.prod(self._shape)

    def __len__(self) -> int:
        return self._n

    def _build(self, point) -> Union[Scenario, ConfigurationError]:
        label = ", ".join(f"{p}={v!r}" for p, v in zip(self._dims, point))
        changes = list(zip(self._leaves, point)) + [(["name"], f"{self._base.name}[{label}]")]
        try:
            return set_paths(self._base, changes)
        except ConfigurationError as e:
            return e

    def __getitem__(self, i):
        if isinstance(i, slice):
            return [self[j] for j in range(*i.indices(self._n))]
        k = operator.index(i)
        if k < 0:
            k += self._n
        if not 0 <= k < self._n:
            raise IndexError(f"grid point {i} out of range ({self._n} points)")
        point = []
        for size, values in zip(reversed(self._shape), reversed(list(self._dims.values()))):
            k, r = divmod(k, size)
            point.append(values[r])
        return self._build(tuple(reversed(point)))

    def __iter__(self) -> Iterator[Union[Scenario, ConfigurationError]]:
        for point in itertools.product(*self._dims.values()):
            yield self._build(point)

    def __eq__(self, other) -> bool:
        if not isinstance(other, SweepPoints):
            return NotImplemented
        return (self._base, self._leaves, self._dims) == (other._base, other._leaves, other._dims)

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"SweepPoints({self._n} points of {self._base.name!r}, built when asked for)"


@dataclass
class StudyPlan:
    """Scenarios of a study in C order over ``dims`` (``{name: values}``; empty: one ``run``
    dimension), ``coords`` (``{path: value per run}``: sampled or varying parameters). Entries of
    ``scenarios`` that are a :class:`ConfigurationError` are invalid configurations; a sweep's
    ``scenarios`` are :class:`SweepPoints` (a grid's :class:`~stratotrack.study.grid.GridPoints`),
    built when asked for."""

    base: Scenario
    scenarios: Sequence[Union[Scenario, ConfigurationError]]
    dims: Dict[str, List[Any]] = field(default_factory=dict)
    coords: Dict[str, List[Any]] = field(default_factory=dict)
    #: The dimension the ``coords`` lie along: ``"run"`` without ``dims``, ``"variant"`` (the
    #: Monte-Carlo draws) for a :class:`~stratotrack.study.grid.GridPoints` grid.
    coord_dim: str = "run"

    @property
    def shape(self):
        return tuple(len(v) for v in self.dims.values()) if self.dims else (len(self.scenarios),)

    @property
    def dim_names(self):
        return tuple(self.dims) if self.dims else ("run",)

    def __len__(self) -> int:
        return len(self.scenarios)

    def __repr__(self) -> str:
        # a sweep's points are not built to be counted (they are built when the study runs)
        n_bad = sum(1 for s in self.scenarios if not isinstance(s, Scenario)) if isinstance(self.scenarios, list) else 0
        dims = ", ".join(f"{d}: {n}" for d, n in zip(self.dim_names, self.shape))
        extra = f", coords={list(self.coords)}" if self.coords else ""
        bad = f", {n_bad} invalid" if n_bad else ""
        return f"StudyPlan(base={self.base.name!r}, {len(self.scenarios)} runs{bad}, dims={{{dims}}}{extra})"

    def run(self, **kwargs):
        """Run the study: :func:`stratotrack.run_study` with this plan."""
        return run_study(self, **kwargs)


def sweep(base: Scenario, axes: Mapping[str, Sequence[Any]]) -> StudyPlan:
    """The cartesian grid of ``base`` over ``axes`` (``{"controller.k_p": [1, 2, 3],
    "plant.mass_kg": [...]}``; the first path varies slowest). Paths are validated against the
    dataclasses' fields and every value against the field's type
    (:class:`ConfigurationError` naming the path and the value otherwise). The grid has at most
    :data:`MAX_STUDY_RUNS` points (checked before any scenario is built). No point is built
    here: ``plan.scenarios`` is a :class:`SweepPoints` sequence, built chunk by chunk when the
    study runs."""
    leaves, dims = check_axes(base, axes)
    return StudyPlan(base, SweepPoints(base, leaves, dims), dims, {})


def check_axes(base: Scenario, axes: Mapping[str, Sequence[Any]]):
    """Validate the sweep ``axes`` against ``base`` without building any scenario: returns the
    parsed paths and ``{path: converted values}``."""
    if not isinstance(base, Scenario):
        raise config_error("base", base, "must be a stratotrack.Scenario")
    if not isinstance(axes, Mapping) or not axes:
        raise config_error("axes", axes, "must be a non-empty mapping {dotted path: values}")
    leaves = []
    dims: Dict[str, List[Any]] = {}
    for path, values in axes.items():
        segs, hint = resolve(base, path)
        if isinstance(values, (str, bytes)) or not isinstance(values, Sequence) and not hasattr(values, "__len__"):
            raise config_error(f"sweep[{path!r}]", values, "must be a list of values")
        values = list(values.tolist() if hasattr(values, "tolist") else values)
        if not values:
            raise config_error(f"sweep[{path!r}]", values, "must not be empty")
        conv = [convert(hint, v, f"sweep[{path!r}][{i}]") for i, v in enumerate(values)]
        for i, v in enumerate(conv):
            if not isinstance(v, _SCALARS):
                raise config_error(f"sweep[{path!r}][{i}]", v,
                                   "only scalar fields can be swept (index a tuple field: 'plant.k[0]')")
            if isinstance(v, float) and math.isnan(v):
                raise config_error(f"sweep[{path!r}][{i}]", v, "must not be NaN")
        if len(set(conv)) != len(conv):
            raise config_error(f"sweep[{path!r}]", values, "has repeated values")
        leaves.append(segs)
        dims[path] = conv
    size = math.prod(len(v) for v in dims.values())
    if size > MAX_STUDY_RUNS:
        shape = " x ".join(str(len(v)) for v in dims.values())
        raise config_error("axes", f"{shape} grid", f"gives {size} runs, over the limit of {MAX_STUDY_RUNS} runs of "
                                                    "one study (MAX_STUDY_RUNS: the per-run metrics are held in "
                                                    "memory, and the runs take hours); split the sweep into "
                                                    "several studies")
    return leaves, dims


def runs(scenarios: Sequence[Scenario], coords: Optional[Sequence[str]] = None,
         base: Optional[Scenario] = None) -> StudyPlan:
    """A plan of ``scenarios`` on one ``run`` dimension. ``coords``: paths to record per run
    (default: every scalar leaf whose value differs between the scenarios, except ``name``)."""
    scenarios = list(scenarios)
    for i, s in enumerate(scenarios):
        if not isinstance(s, Scenario):
            raise config_error(f"scenarios[{i}]", s, "must be a stratotrack.Scenario")
    if not scenarios and base is None:
        raise config_error("scenarios", scenarios, "must not be empty (or give base)")
    if len(scenarios) > MAX_STUDY_RUNS:
        raise config_error("scenarios", f"{len(scenarios)} scenarios", f"over the limit of {MAX_STUDY_RUNS} runs "
                                                                      "of one study; split it")
    flat = [flatten(s) for s in scenarios]
    if coords is None:
        # the scalar fields every scenario has (scenarios of different kinds, a helix and a
        # line say, have different fields) whose value differs between them
        keys = [k for k in (flat[0] if flat else {}) if all(k in f for f in flat[1:])]
        coords = [k for k in keys if k != "name" and any(f[k] != flat[0][k] for f in flat[1:])]
    else:
        for c in coords:
            resolve(scenarios[0] if scenarios else base, c)
    out: Dict[str, List[Any]] = {}
    for c in coords:
        vals = [f.get(c) for f in flat]
        if any(v is None for v in vals):
            raise config_error("coords", c, "is not a scalar field of every scenario")
        out[c] = vals
    return StudyPlan(base if base is not None else scenarios[0], list(scenarios), {}, out)


def run_study(plan: Union["StudyPlan", Sequence[Scenario]], t_final_s: float = 100.0, dt_s: float = DEFAULT_DT_S,
              record_every: int = 100, client=None, chunk_size: Optional[int] = None,
              threads: Optional[int] = None, progress: Progress = False, traces_every: Optional[int] = None,
              settings: Optional[MetricSettings] = None):
    """Run every scenario of ``plan`` (a :class:`StudyPlan` from :func:`sweep`, or a list of
    scenarios such as :func:`stratotrack.monte_carlo` returns) and return an
    :class:`xarray.Dataset` of per-run metrics on the plan's dimensions.

    ``client``: a ``dask.distributed.Client`` to run the chunks on its workers (default: here,
    on ``threads`` threads, all cores). ``chunk_size``: runs per chunk (default
    :data:`DEFAULT_CHUNK_SIZE` with a client, 4 per core here). ``traces_every``: also keep
    every ``traces_every``-th recorded sample of ``x``, ``z1`` and ``u`` (variables
    ``trace_*`` on a ``time`` dimension, NaN after a failure). ``progress``: ``True`` for a
    progress bar, or ``f(runs_done, runs_total)``. ``settings``: the band and energy horizon of
    the metrics (:class:`MetricSettings`)."""
    if not isinstance(plan, StudyPlan):
        plan = runs(plan)
    return run_plan(plan, t_final_s, dt_s, record_every, client, chunk_size, threads, progress, traces_every, settings)
