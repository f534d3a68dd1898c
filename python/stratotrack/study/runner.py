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

Ctrl-C (or an exception of the ``progress`` callback) stops the study; the exception re-raised
carries ``.partial``: the dataset of every run that had finished (runs not run, or stopped
mid-way, have the status ``KeyboardInterrupt``, or the class of the exception). A ``client``
is checked first (a closed client is an error naming it; a cluster with no worker is waited
for at most :data:`WORKER_TIMEOUT_S`), and the traces a study gathers are checked against
:data:`MAX_TRACE_SAMPLES` and the machine's available memory before anything runs.
"""

from __future__ import annotations

import itertools
import math
import os
import uuid
from dataclasses import asdict
from typing import TYPE_CHECKING, Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

import numpy as np

from ..config.checks import invalid as _err
from ..errors import ConfigurationError
from ..results.result import STATE_LABELS, U_LABELS
from ..config.scenario import Scenario
from ..config.toml_files import scenario_to_toml
from ..run.args import available_memory_bytes, check_run_args, recorded_samples
from ..run.batch import run_batch
from ..run.execute import progress_callback
from .metrics import STATUS_OK, MetricSettings, extract, registered_metrics

if TYPE_CHECKING:  # the plan calls the runner, not the other way round
    from .plan import StudyPlan

__all__ = ["run_plan", "split_traces", "DEFAULT_CHUNK_SIZE", "TRACE_SIGNALS", "WORKER_TIMEOUT_S",
           "MAX_TRACE_SAMPLES"]

#: Runs per Dask task (see docs/scaling.md for the trade-off).
DEFAULT_CHUNK_SIZE = 8
#: Signals kept in the thinned traces: name -> (labels dimension, labels).
TRACE_SIGNALS = {"x": ("state", STATE_LABELS), "z1": ("state", STATE_LABELS), "u": ("u_channel", U_LABELS)}

#: Seconds a study waits for a first worker on a cluster that has none.
WORKER_TIMEOUT_S = 60.0
#: Most trace samples (one time step of one run: t, x, z1, u) a study gathers in memory.
MAX_TRACE_SAMPLES = 100_000_000
#: Bytes of one gathered trace sample (t, x 6, z1 6, u 6 float64) held twice (the per-run rows
#: and the dataset's arrays).
_TRACE_BYTES = 2 * 8 * (1 + 3 * 6)

Progress = Union[bool, Callable[[int, int], None], None]


def _is_interrupted(res: Any) -> bool:
    return isinstance(getattr(res, "error", None), KeyboardInterrupt)


def _row(res: Any, settings: MetricSettings, traces_every: Optional[int]) -> Dict[str, Any]:
    row = extract(res, settings)
    if traces_every:
        row["trace_t"] = res.t[::traces_every].copy()
        for name in TRACE_SIGNALS:
            row[f"trace_{name}"] = getattr(res, name)[::traces_every].copy()
    return row


def _run_chunk(scenarios: Sequence[Any], t_final_s: float, dt_s: float, record_every: int,
               threads: Optional[int], settings: MetricSettings, traces_every: Optional[int]) -> List[Dict[str, Any]]:
    """One batch: the metrics (and thinned traces) of each run, in order. Never raises for a
    failing run. When the batch is stopped (Ctrl-C), the exception carries ``.rows``: the rows
    of the runs that had finished, ``None`` for the others."""
    try:
        results = run_batch(list(scenarios), t_final_s, dt_s, record_every, threads=threads)
    except BaseException as e:
        partial = getattr(e, "partial", None)
        if isinstance(partial, list):
            try:
                e.rows = [None if _is_interrupted(r) else _row(r, settings, traces_every)  # type: ignore[attr-defined]
                          for r in partial]
            except Exception:  # keep the original exception whatever happens
                pass
        raise
    return [_row(res, settings, traces_every) for res in results]


def _check_client(client) -> int:
    """The number of worker threads of ``client``; waits up to :data:`WORKER_TIMEOUT_S` for a
    first worker. A closed client, or no worker in time, is an error naming the problem."""
    if not callable(getattr(client, "submit", None)):
        raise _err("client", client, "must be a dask.distributed.Client (or None)")
    status = getattr(client, "status", "running")
    if status in ("closing", "closed"):
        e = ConfigurationError(f"invalid client = {client!r}: the Dask client is {status}; "
                               "create a new Client (or reconnect it) before running the study")
        e.param, e.value, e.reason = "client", repr(client), f"the Dask client is {status}"
        raise e
    try:
        nthreads = sum(client.nthreads().values())
    except TimeoutError:
        raise
    except OSError as err:  # distributed's CommClosedError: the scheduler is gone
        e = ConfigurationError(f"invalid client = {client!r}: cannot reach its Dask scheduler ({err}); "
                               "is the scheduler still running?")
        e.param, e.value, e.reason = "client", repr(client), "cannot reach its Dask scheduler"
        raise e from err
    try:
        if nthreads == 0:
            client.wait_for_workers(1, timeout=WORKER_TIMEOUT_S)
            nthreads = sum(client.nthreads().values())
    except TimeoutError as err:
        raise TimeoutError(f"the Dask cluster of {client!r} has no worker: none joined within "
                           f"{WORKER_TIMEOUT_S:g} s (start workers, e.g. dask worker <scheduler address>, "
                           "or run without client)") from err
    if nthreads == 0:
        raise TimeoutError(f"the Dask cluster of {client!r} has no worker thread (start workers, or run "
                           "without client)")
    return nthreads


def _check_traces(n_runs: int, t_final_s: float, dt_s: float, record_every: int, traces_every: int) -> None:
    """Refuse traces that would not fit: the whole study's gathered trace samples."""
    per_run = -(-recorded_samples(int(round(t_final_s / dt_s)), record_every) // traces_every)
    samples = n_runs * per_run
    what = f"{n_runs} runs x {per_run} samples = {samples} trace samples"
    if samples > MAX_TRACE_SAMPLES:
        e = ConfigurationError(f"invalid traces_every = {traces_every}: the study would gather {what}, over the "
                               f"limit of {MAX_TRACE_SAMPLES}; keep fewer samples (a larger traces_every or "
                               "record_every) or split the study")
        e.param, e.value, e.reason = "traces_every", str(traces_every), "too many trace samples"
        raise e
    need = samples * _TRACE_BYTES
    avail = available_memory_bytes()
    if avail is not None and need > avail:
        e = ConfigurationError(f"invalid traces_every = {traces_every}: the study would gather {what} "
                               f"({need / 1e9:.3g} GB), more than the memory available now "
                               f"({avail / 1e9:.3g} GB); keep fewer samples or split the study")
        e.param, e.value, e.reason = "traces_every", str(traces_every), "not enough memory for the traces"
        raise e


def _positive_int(name: str, v) -> int:
    if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
        raise _err(name, v, "must be a positive integer")
    return int(v)


def run_plan(plan: "StudyPlan", t_final_s: float, dt_s: float, record_every: int, client, chunk_size: Optional[int],
             threads: Optional[int], progress: Progress, traces_every: Optional[int], settings: Optional[MetricSettings]):
    """:func:`stratotrack.run_study` of a :class:`~stratotrack.StudyPlan` (the arguments are
    documented there)."""
    t_final_s, dt_s, record_every = check_run_args(t_final_s, dt_s, record_every)
    settings = MetricSettings() if settings is None else settings
    if not isinstance(settings, MetricSettings):
        raise _err("settings", settings, "must be a MetricSettings")
    if traces_every is not None:
        traces_every = _positive_int("traces_every", traces_every)
    if threads is not None:
        threads = _positive_int("threads", threads)
    cb = progress_callback(progress, "study")
    if chunk_size is None:
        chunk_size = DEFAULT_CHUNK_SIZE if client is not None else 4 * (threads or os.cpu_count() or 1)
    chunk_size = _positive_int("chunk_size", chunk_size)
    total = len(plan.scenarios)
    if traces_every:  # every point counted as a run: a sweep's points are not built yet
        _check_traces(total, t_final_s, dt_s, record_every, traces_every)
    nthreads = _check_client(client) if client is not None else 0
    rows: List[Optional[Dict[str, Any]]] = [None] * total
    chunks = _chunks(plan, chunk_size, rows)
    args = (t_final_s, dt_s, record_every)
    try:
        if client is None:
            _run_local(chunks, rows, args, threads, settings, traces_every, cb, total)
        else:
            _run_dask(client, nthreads, chunks, rows, args, settings, traces_every, cb, total)
    except BaseException as e:
        _attach_partial(e, plan, rows, settings, traces_every, args)
        raise
    missing = [i for i, r in enumerate(rows) if r is None]
    if missing:
        raise RuntimeError(f"runs {missing[:10]} returned no result")
    ds = _dataset(plan, rows, settings, traces_every)
    ds.attrs.update({"t_final_s": t_final_s, "dt_s": dt_s, "record_every": record_every,
                     **{k: v for k, v in asdict(settings).items() if v is not None}})
    return ds


def _attach_partial(e: BaseException, plan: "StudyPlan", rows: List[Optional[Dict[str, Any]]],
                    settings: MetricSettings, traces_every: Optional[int], args) -> None:
    """Put the dataset of the finished runs on ``e.partial`` (Ctrl-C, a progress callback that
    raised, a lost cluster): nothing that finished is lost."""
    try:
        finished = sum(1 for r in rows if r is not None and not r.get("invalid"))
        n_runs = sum(1 for r in rows if r is None or not r.get("invalid"))
        ds = _dataset(plan, rows, settings, traces_every, stopped=e)
        t_final_s, dt_s, record_every = args
        ds.attrs.update({"t_final_s": t_final_s, "dt_s": dt_s, "record_every": record_every,
                         **{k: v for k, v in asdict(settings).items() if v is not None}, "interrupted": 1})
        e.partial = ds  # type: ignore[attr-defined]
        if isinstance(e, KeyboardInterrupt):
            e.args = (f"study interrupted: {finished} of {n_runs} runs had finished (their metrics are on "
                      ".partial)",)
    except Exception:  # never hide the original exception
        pass


#: A chunk: the plan's indices of its runs and their (valid) scenarios.
Chunk = Tuple[List[int], List[Scenario]]


def _chunks(plan: "StudyPlan", chunk_size: int, rows: List[Optional[Dict[str, Any]]]) -> Iterator[Chunk]:
    """The plan's valid scenarios, ``chunk_size`` at a time, built as they are asked for (a
    sweep's points are built here, one chunk ahead of the runs: the memory of a study does
    not grow with its grid). An invalid point gets its row (status ``ConfigurationError``) at
    once and is not run."""
    idx: List[int] = []
    chunk: List[Scenario] = []
    for i, s in enumerate(plan.scenarios):
        if isinstance(s, Scenario):
            idx.append(i)
            chunk.append(s)
            if len(chunk) == chunk_size:
                yield idx, chunk
                idx, chunk = [], []
        else:
            rows[i] = {"status": "ConfigurationError", "message": str(s), "invalid": True}
    if chunk:
        yield idx, chunk


def _done(rows: List[Optional[Dict[str, Any]]]) -> int:
    return sum(1 for r in rows if r is not None)


def _run_local(chunks: Iterator[Chunk], rows: List[Optional[Dict[str, Any]]], args: Tuple[float, float, int],
               threads: Optional[int], settings: MetricSettings, traces_every: Optional[int], cb, total: int) -> None:
    reported = 0
    for idx, chunk in chunks:
        try:
            out = _run_chunk(chunk, *args, threads, settings, traces_every)
        except BaseException as e:
            for i, row in zip(idx, getattr(e, "rows", None) or []):
                rows[i] = row
            raise
        del chunk  # the chunk's scenarios are not kept
        for i, row in zip(idx, out):
            rows[i] = row
        reported = _done(rows)
        if cb is not None:
            cb(reported, total)
    if cb is not None and reported != total:  # invalid points after the last chunk
        cb(total, total)


def _run_dask(client, nthreads, chunks: Iterator[Chunk], rows, args, settings, traces_every, cb, total) -> None:
    from distributed import as_completed

    token = uuid.uuid4().hex[:12]
    # at most a few chunks per worker thread in flight: the scheduler holds little data
    # however long the study (see docs/scaling.md), and a sweep's points are built only as
    # chunks are submitted
    window = max(4, 3 * nthreads)
    futures: Dict[Any, List[int]] = {}
    count = itertools.count()
    reported = 0
    try:
        def submit():
            nxt = next(chunks, None)
            if nxt is None:
                return None
            idx, chunk = nxt
            fut = client.submit(_run_chunk, chunk, *args, 1, settings, traces_every,
                                key=f"stratotrack-chunk-{token}-{next(count)}", pure=False)
            futures[fut] = idx
            return fut

        first = [f for f in (submit() for _ in range(window)) if f is not None]
        pending = as_completed(first)
        for fut in pending:
            idx = futures.pop(fut)
            for i, row in zip(idx, fut.result()):
                if rows[i] is not None:  # cannot happen: each future has one result
                    raise RuntimeError(f"run {i} returned twice")
                rows[i] = row
            fut.release()
            nxt = submit()
            if nxt is not None:
                pending.add(nxt)
            reported = _done(rows)
            if cb is not None:
                cb(reported, total)
        if cb is not None and reported != total:  # invalid points after the last chunk
            cb(total, total)
    finally:
        for fut in list(futures):  # stopped early: nothing left running for this study
            fut.cancel()


def _dataset(plan: "StudyPlan", rows: List[Optional[Dict[str, Any]]], settings: MetricSettings,
             traces_every: Optional[int], stopped: Optional[BaseException] = None):
    import xarray as xr

    from .._core import __version__

    n = len(plan.scenarios)
    shape = plan.shape
    dims = plan.dim_names
    data: Dict[str, Any] = {}
    status = np.empty(n, dtype=object)
    message = np.empty(n, dtype=object)
    for i, row in enumerate(rows):
        if row is None:  # not reached (a sweep's point not built yet), or stopped mid-way
            status[i] = type(stopped).__name__ if stopped is not None else "RuntimeError"
            message[i] = f"not run, or stopped mid-way: the study stopped ({status[i]})"
        else:
            status[i], message[i] = row["status"], row["message"]
    data["status"] = (dims, status.reshape(shape),
                      {"description": '"ok" or the class of the error that stopped the run'})
    data["success"] = (dims, (status == STATUS_OK).reshape(shape), {"description": "status == 'ok'"})
    data["message"] = (dims, message.reshape(shape), {"description": "error message ('' when ok)"})
    wall = np.array([math.nan if r is None else r.get("wall_time_s", math.nan) for r in rows])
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
        for name, vals in plan.coords.items():  # a grid's variants (stratotrack.study.grid)
            coords[name] = (plan.coord_dim, np.asarray(vals))
    else:
        coords["run"] = np.arange(n)
        for name, vals in plan.coords.items():
            coords[name] = ("run", np.asarray(vals))
    if traces_every:
        traced = [r for r in rows if r is not None and "trace_t" in r]
        nt = max((len(r["trace_t"]) for r in traced), default=0)
        t = next((r["trace_t"] for r in traced if len(r["trace_t"]) == nt), np.zeros(0))
        coords["time"] = t
        for name, (ldim, labels) in TRACE_SIGNALS.items():
            arr = np.full((n, nt, len(labels)), np.nan)
            for i, r in enumerate(rows):
                if r is not None and "trace_t" in r:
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
