"""Running a study, locally or on a Dask cluster, into an :class:`xarray.Dataset`.

The runs are cut into chunks of ``chunk_size``; each chunk is one Rust
:func:`~stratotrack.run_batch` (GIL released) returning only the per-run metrics (and thinned
traces when asked), so little data moves. Without ``client`` the chunks run one after the
other in this process on all cores (rayon threads). With ``client`` (a
``dask.distributed.Client``, local or remote) every chunk is one Dask task running the batch
on one thread, so a worker with ``--nthreads N`` runs N chunks at once; a worker that dies
loses its running chunks and the scheduler runs them again elsewhere (Dask's own retries),
and results are placed by run index, so every run appears exactly once. At most three chunks
per worker thread are in flight at a time (more are submitted as they complete), so the
scheduler holds little data however long the study. Every run is
deterministic and independent of the others, so the dataset is the same bit for bit whatever
the executor, the chunk size or the number of threads (``wall_time_s`` aside, a measurement).
A run that fails is a status in the dataset, never an exception of the study.
"""

from __future__ import annotations

import math
import os
import uuid
from dataclasses import asdict
from typing import TYPE_CHECKING, Any, Callable, Dict, List, Optional, Sequence, Union

import numpy as np

from ..errors import ConfigurationError
from ..results.result import STATE_LABELS, U_LABELS
from ..config.scenario import Scenario
from ..config.toml_files import scenario_to_toml
from ..run.args import check_run_args
from ..run.batch import run_batch
from ..run.progress import ProgressBar
from .metrics import STATUS_OK, MetricSettings, extract, registered_metrics

if TYPE_CHECKING:  # the plan calls the runner, not the other way round
    from .plan import StudyPlan

__all__ = ["run_plan", "split_traces", "DEFAULT_CHUNK_SIZE", "TRACE_SIGNALS"]

#: Runs per Dask task (see docs/scaling.md for the trade-off).
DEFAULT_CHUNK_SIZE = 8
#: Signals kept in the thinned traces: name -> (labels dimension, labels).
TRACE_SIGNALS = {"x": ("state", STATE_LABELS), "z1": ("state", STATE_LABELS), "u": ("u_channel", U_LABELS)}

Progress = Union[bool, Callable[[int, int], None], None]


def _run_chunk(scenarios: Sequence[Any], t_final_s: float, dt_s: float, record_every: int,
               threads: Optional[int], settings: MetricSettings, traces_every: Optional[int]) -> List[Dict[str, Any]]:
    """One batch: the metrics (and thinned traces) of each run, in order. Never raises for a
    failing run."""
    out = []
    for res in run_batch(list(scenarios), t_final_s, dt_s, record_every, threads=threads):
        row = extract(res, settings)
        if traces_every:
            row["trace_t"] = res.t[::traces_every].copy()
            for name in TRACE_SIGNALS:
                row[f"trace_{name}"] = getattr(res, name)[::traces_every].copy()
        out.append(row)
    return out


def _progress(progress: Progress, label: str):
    if progress is True:
        return ProgressBar(label)
    if progress is None or progress is False:
        return None
    if not callable(progress):
        raise ConfigurationError(f"invalid progress = {progress!r}: must be a bool or a callable f(done, total)")
    return progress


def _positive_int(name: str, v) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise ConfigurationError(f"invalid {name} = {v!r}: must be a positive integer")
    return int(v)


def run_plan(plan: "StudyPlan", t_final_s: float, dt_s: float, record_every: int, client, chunk_size: Optional[int],
             threads: Optional[int], progress: Progress, traces_every: Optional[int], settings: Optional[MetricSettings]):
    """:func:`stratotrack.run_study` of a :class:`~stratotrack.StudyPlan` (the arguments are
    documented there)."""
    t_final_s, dt_s, record_every = check_run_args(t_final_s, dt_s, record_every)
    settings = MetricSettings() if settings is None else settings
    if not isinstance(settings, MetricSettings):
        raise ConfigurationError(f"invalid settings = {settings!r}: must be a MetricSettings")
    if traces_every is not None:
        traces_every = _positive_int("traces_every", traces_every)
    if threads is not None:
        threads = _positive_int("threads", threads)
    if client is not None and not callable(getattr(client, "submit", None)):
        raise ConfigurationError(f"invalid client = {client!r}: must be a dask.distributed.Client (or None)")
    cb = _progress(progress, "study")
    valid = [i for i, s in enumerate(plan.scenarios) if isinstance(s, Scenario)]
    if chunk_size is None:
        chunk_size = DEFAULT_CHUNK_SIZE if client is not None else 4 * (threads or os.cpu_count() or 1)
    chunk_size = _positive_int("chunk_size", chunk_size)
    chunks = [valid[k:k + chunk_size] for k in range(0, len(valid), chunk_size)]
    rows: List[Optional[Dict[str, Any]]] = [None] * len(plan.scenarios)
    total = len(valid)
    done = 0
    args = (t_final_s, dt_s, record_every)
    if client is None:
        for idx in chunks:
            chunk = [plan.scenarios[i] for i in idx]
            for i, row in zip(idx, _run_chunk(chunk, *args, threads, settings, traces_every)):
                rows[i] = row
            done += len(idx)
            if cb is not None:
                cb(done, total)
    else:
        from distributed import as_completed

        token = uuid.uuid4().hex[:12]
        # at most a few chunks per worker thread in flight: the scheduler holds little data
        # however long the study (see docs/scaling.md)
        window = max(4, 3 * sum(client.nthreads().values()))
        futures: Dict[Any, List[int]] = {}

        def submit(c: int):
            idx = chunks[c]
            fut = client.submit(_run_chunk, [plan.scenarios[i] for i in idx], *args, 1, settings, traces_every,
                                key=f"stratotrack-chunk-{token}-{c}", pure=False)
            futures[fut] = idx
            return fut

        pending = as_completed([submit(c) for c in range(min(window, len(chunks)))])
        next_chunk = min(window, len(chunks))
        for fut in pending:
            idx = futures.pop(fut)
            for i, row in zip(idx, fut.result()):
                if rows[i] is not None:  # cannot happen: each future has one result
                    raise RuntimeError(f"run {i} returned twice")
                rows[i] = row
            fut.release()
            if next_chunk < len(chunks):
                pending.add(submit(next_chunk))
                next_chunk += 1
            done += len(idx)
            if cb is not None:
                cb(done, total)
    missing = [i for i in valid if rows[i] is None]
    if missing:
        raise RuntimeError(f"runs {missing[:10]} returned no result")
    ds = _dataset(plan, rows, settings, traces_every)
    ds.attrs.update({"t_final_s": t_final_s, "dt_s": dt_s, "record_every": record_every,
                     **{k: v for k, v in asdict(settings).items()}})
    return ds


def _dataset(plan: "StudyPlan", rows: List[Optional[Dict[str, Any]]], settings: MetricSettings,
             traces_every: Optional[int]):
    import xarray as xr

    from .._core import __version__

    n = len(plan.scenarios)
    shape = plan.shape
    dims = plan.dim_names
    data: Dict[str, Any] = {}
    status = np.empty(n, dtype=object)
    message = np.empty(n, dtype=object)
    for i, (s, row) in enumerate(zip(plan.scenarios, rows)):
        if row is None:
            status[i], message[i] = "ConfigurationError", str(s)
        else:
            status[i], message[i] = row["status"], row["message"]
    data["status"] = (dims, status.reshape(shape),
                      {"description": '"ok" or the class of the error that stopped the run'})
    data["success"] = (dims, (status == STATUS_OK).reshape(shape), {"description": "status == 'ok'"})
    data["message"] = (dims, message.reshape(shape), {"description": "error message ('' when ok)"})
    wall = np.array([math.nan if r is None else r["wall_time_s"] for r in rows])
    data["wall_time_s"] = (dims, wall.reshape(shape), {"units": "s", "description":
                                                       "wall time of the run's batch divided by its runs"})
    coords: Dict[str, Any] = {}
    for m in registered_metrics():
        if not any(r is not None and m.name in r for r in rows):
            continue
        arr = np.full((n,) + m.shape, np.nan)
        for i, r in enumerate(rows):
            if r is not None and m.name in r:
                arr[i] = r[m.name]
        data[m.name] = (dims + m.dims, arr.reshape(shape + m.shape), {"units": m.units, "description": m.description})
        for d, lab in zip(m.dims, m.labels):
            coords[d] = list(lab)
    if plan.dims:
        for name, vals in plan.dims.items():
            coords[name] = np.asarray(vals)
    else:
        coords["run"] = np.arange(n)
        for name, vals in plan.coords.items():
            coords[name] = ("run", np.asarray(vals))
    if traces_every:
        lengths = [len(r["trace_t"]) for r in rows if r is not None]
        nt = max(lengths, default=0)
        t = next((r["trace_t"] for r in rows if r is not None and len(r["trace_t"]) == nt), np.zeros(0))
        coords["time"] = t
        for name, (ldim, labels) in TRACE_SIGNALS.items():
            arr = np.full((n, nt, len(labels)), np.nan)
            for i, r in enumerate(rows):
                if r is not None:
                    a = r[f"trace_{name}"]
                    arr[i, : a.shape[0]] = a
            data[f"trace_{name}"] = (dims + ("time", ldim), arr.reshape(shape + (nt, len(labels))),
                                     {"description": f"{name} every {traces_every} recorded samples "
                                                     "(NaN after a failure)"})
            coords[ldim] = list(labels)
    ds = xr.Dataset(data, coords=coords)
    ds.attrs["stratotrack_version"] = __version__
    ds.attrs["base_scenario_toml"] = scenario_to_toml(plan.base)
    return ds


def split_traces(ds):
    """``(metrics, traces)``: the dataset without the ``trace_*`` variables and their
    dimensions, and those variables alone (``None`` when the study kept no traces)."""
    names = [v for v in ds.data_vars if str(v).startswith("trace_")]
    if not names:
        return ds, None
    dims = ["time"] + sorted({ldim for ldim, _ in TRACE_SIGNALS.values()})
    return ds.drop_vars(names).drop_dims(dims, errors="ignore"), ds[names]
