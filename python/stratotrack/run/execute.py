"""The one path from checked run arguments (a :class:`~stratotrack.run.args.RunPlan`) to
results, for single runs and batches with either integrator: both call the core's one entry
point ``_core.run`` and build each :class:`~stratotrack.SimulationResult` complete (integrator,
step counters, error) at construction.

A single run that fails raises its exception with ``partial`` (the result recorded up to the
failure); a batch returns every result (a failed run's has ``success == False`` and ``error``)
unless it is stopped (Ctrl-C, ``cancel_runs()``, an exception of ``progress``): the exception
then carries ``partial``, the list of results.
"""

from __future__ import annotations

import time
from typing import Any, Callable, List, Optional, Sequence, Tuple

import numpy as np

from .. import _core
from ..config.checks import invalid as _err
from ..config.scenario import Scenario
from ..results.result import SimulationResult
from .args import RunPlan
from .progress import ProgressBar

__all__ = ["run_one", "run_many", "progress_callback"]


def progress_callback(progress: Any, label: str) -> Optional[Callable[[int, int], Any]]:
    """``progress`` of a run: ``True`` (a text bar labelled ``label``), a callable, or off."""
    if isinstance(progress, np.bool_):  # numpy's bools are bools
        progress = bool(progress)
    if progress is True:
        return ProgressBar(label)
    if progress is None or progress is False:
        return None
    if not callable(progress):
        raise _err("progress", progress, "must be a bool or a callable")
    return progress


def _result(out: Tuple[Any, Any, Any], scenario: Scenario, plan: RunPlan, wall: float) -> SimulationResult:
    arrays, err, stats = out
    res = SimulationResult(
        arrays, scenario, plan.dt_s, plan.record_every, wall, "ok" if err is None else str(err),
        t_final_s=plan.t_final_s, integrator=plan.integrator.kind,
        step_stats={k: int(stats[k]) for k in ("accepted", "rejected", "rhs_evals")},
        step_t=np.asarray(stats["step_t"]), step_h=np.asarray(stats["step_h"]), error=err)
    if err is not None:
        err.partial = res
    return res


def run_one(sim: _core.Simulator, scenario: Scenario, plan: RunPlan, progress: Any) -> SimulationResult:
    """Run ``sim`` (the core simulator of ``scenario``); a failure raises with ``partial``."""
    cb = progress_callback(progress, scenario.name)
    start = time.perf_counter()
    out = _core.run(sim, plan.config, plan.t_final_s, progress=cb)
    res = _result(out, scenario, plan, time.perf_counter() - start)
    if res.error is not None:
        raise res.error
    return res


def run_many(sims: Sequence[_core.Simulator], scenarios: Sequence[Scenario], plan: RunPlan,
             threads: Optional[int], progress: Any) -> List[SimulationResult]:
    """Run ``sims`` (the core simulators of ``scenarios``) in parallel: one result per run."""
    cb = progress_callback(progress, "batch")
    start = time.perf_counter()

    def results(raw: Sequence[Any]) -> List[SimulationResult]:
        wall = (time.perf_counter() - start) / max(len(sims), 1)
        return [_result(out, scn, plan, wall) for scn, out in zip(scenarios, raw)]

    try:
        raw = _core.run(list(sims), plan.config, plan.t_final_s, threads=threads, progress=cb)
    except BaseException as e:
        # Stopped by Ctrl-C, cancel_runs() or the progress callback: every result on .partial.
        done = getattr(e, "results", None)
        if isinstance(done, list):
            e.partial = results(done)  # type: ignore[attr-defined]
            del e.results  # type: ignore[attr-defined]
        raise
    return results(raw)
