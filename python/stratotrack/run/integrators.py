"""Integrators of a run: fixed-step RK4 (the default) or the adaptive Tsitouras 5(4) pair.

>>> import stratotrack as st
>>> sim = st.Simulator(st.paper_scenario("ii"))
>>> res = sim.run(t_final_s=100.0, integrator=st.Adaptive(rtol=1e-9))   # records every 0.1 s
>>> res.step_stats                          # {'accepted': ..., 'rejected': ..., 'rhs_evals': ...}
>>> res = sim.run(t_final_s=100.0, integrator=st.RK4(dt_s=1e-3))       # same as dt_s=1e-3

:class:`Adaptive` chooses the step from an error estimate (scaled RMS norm, per-component
``atol`` in each state's SI unit and a scalar ``rtol``; PI step-size control) and records on a
fixed grid of ``record_dt_s`` from its dense output, so results look like RK4 results. By
default ``atol = rtol * scale`` with one scale per block of the state (see
``docs/step-size.md``, "when to use which", and :meth:`Adaptive.default_atol`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from .. import _core
from .progress import ProgressBar
from ..errors import ConfigurationError
from ..results.result import SimulationResult
from ..config.checks import finite_real as _real, invalid as _err

if TYPE_CHECKING:  # pragma: no cover
    from ..config.scenario import Scenario
    from .simulator import Simulator

__all__ = ["RK4", "Adaptive", "Integrator"]

#: Tightest accepted rtol (below it the error estimate is round-off).
MIN_RTOL = 1e-14


@dataclass(frozen=True)
class RK4:
    """Classic fixed-step RK4 with step ``dt_s`` (s); the default integrator (``dt_s=1e-3``,
    :data:`stratotrack.DEFAULT_DT_S`)."""

    dt_s: float = 1e-3

    def __post_init__(self) -> None:
        dt = _real("dt_s", self.dt_s)
        if not (math.isfinite(dt) and dt > 0.0):
            raise _err("dt_s", self.dt_s, "must be finite and > 0")
        object.__setattr__(self, "dt_s", dt)


@dataclass(frozen=True)
class Adaptive:
    """Adaptive Tsitouras 5(4) with error control and dense output.

    ``rtol``: relative tolerance (finite, >= 1e-14). ``atol``: ``None`` (``rtol`` times the
    block scales), one number for every state, or one per state (``Simulator.n_states``
    numbers, documented layout, SI units of each state). ``record_dt_s``: sample interval (``None``:
    ``dt_s * record_every`` of :meth:`Simulator.run`, 0.1 s by default). ``h_min_s``: steps
    below it stop the run with a :class:`~stratotrack.errors.SimulationError`. ``h_max_s``:
    largest step. ``keep_steps``: keep every step's end time and size (``result.step_t``,
    ``result.step_h``).
    """

    rtol: float = 1e-8
    atol: Union[None, float, Tuple[float, ...]] = None
    record_dt_s: Optional[float] = None
    h_min_s: float = 1e-10
    h_max_s: float = math.inf
    keep_steps: bool = False

    def __post_init__(self) -> None:
        rtol = _real("rtol", self.rtol)
        if not (math.isfinite(rtol) and rtol >= MIN_RTOL):
            raise _err("rtol", self.rtol, f"must be finite and >= {MIN_RTOL:g}")
        object.__setattr__(self, "rtol", rtol)
        if self.atol is not None:
            if np.ndim(self.atol) == 0:
                a: Union[float, Tuple[float, ...]] = _real("atol", self.atol)
                vals: Sequence[float] = [a]  # type: ignore[list-item]
            else:
                arr = np.asarray(self.atol, dtype=float)
                if arr.ndim != 1:
                    raise _err("atol", self.atol, "must be a number or a 1-D sequence of numbers")
                a = tuple(float(v) for v in arr)
                vals = a
            for i, v in enumerate(vals):
                if not (math.isfinite(v) and v >= 0.0):
                    raise _err("atol" if np.ndim(self.atol) == 0 else f"atol[{i}]", v, "must be finite and >= 0")
            object.__setattr__(self, "atol", a)
        if self.record_dt_s is not None:
            r = _real("record_dt_s", self.record_dt_s)
            if not (math.isfinite(r) and r > 0.0):
                raise _err("record_dt_s", self.record_dt_s, "must be finite and > 0")
            object.__setattr__(self, "record_dt_s", r)
        hmin = _real("h_min_s", self.h_min_s)
        hmax = math.inf if self.h_max_s == math.inf else _real("h_max_s", self.h_max_s)
        if not (math.isfinite(hmin) and hmin > 0.0):
            raise _err("h_min_s", self.h_min_s, "must be finite and > 0")
        if not hmax >= hmin:
            raise _err("h_max_s", self.h_max_s, f"must be >= h_min_s = {hmin!r}")
        object.__setattr__(self, "h_min_s", hmin)
        object.__setattr__(self, "h_max_s", hmax)
        if not isinstance(self.keep_steps, bool):
            raise _err("keep_steps", self.keep_steps, "must be a bool")

    def atol_for(self, n_states: int) -> Optional[List[float]]:
        """The per-state absolute tolerances for ``n_states`` states (None: the defaults)."""
        if self.atol is None:
            return None
        if isinstance(self.atol, float):
            return [self.atol] * n_states
        if len(self.atol) != n_states:
            raise _err("atol", f"{len(self.atol)} values", f"must have one value per state ({n_states})")
        return list(self.atol)

    @staticmethod
    def default_atol(sim: "Simulator", rtol: float = 1e-8) -> np.ndarray:
        """The absolute tolerances used when ``atol`` is None (documented layout)."""
        return np.asarray(_core.default_atol(sim._core, float(rtol)))


Integrator = Union[RK4, Adaptive]


def check_integrator(integrator: Any) -> Integrator:
    if not isinstance(integrator, (RK4, Adaptive)):
        raise ConfigurationError(
            f"invalid integrator = {integrator!r}: must be stratotrack.RK4(...) or stratotrack.Adaptive(...)")
    return integrator


def _annotate(res: SimulationResult, kind: str, stats: Dict[str, Any]) -> None:
    res.integrator = kind  # type: ignore[attr-defined]
    res.step_stats = {k: int(stats[k]) for k in ("accepted", "rejected", "rhs_evals")}  # type: ignore[attr-defined]
    res.step_t = np.asarray(stats.get("step_t", np.zeros(0)))  # type: ignore[attr-defined]
    res.step_h = np.asarray(stats.get("step_h", np.zeros(0)))  # type: ignore[attr-defined]


def _record_dt(integ: Adaptive, dt_s: float, record_every: int) -> float:
    return integ.record_dt_s if integ.record_dt_s is not None else float(dt_s) * int(record_every)


def run(sim: "Simulator", t_final_s: float, dt_s: float, record_every: int, progress: Any,
        integrator: Any) -> SimulationResult:
    """:meth:`Simulator.run` with an explicit integrator."""
    integ = check_integrator(integrator)
    if isinstance(integ, RK4):
        res = sim.run(t_final_s=t_final_s, dt_s=integ.dt_s, record_every=record_every, progress=progress)
        n = int(round(float(t_final_s) / integ.dt_s))
        _annotate(res, "rk4", {"accepted": n, "rejected": 0, "rhs_evals": 4 * n})
        return res
    t_final_s = _real("t_final_s", t_final_s)
    rec_dt = _record_dt(integ, dt_s, record_every)
    cb = ProgressBar(sim.scenario.name) if progress is True else (progress or None)
    if cb is not None and not callable(cb):
        raise _err("progress", progress, "must be a bool or a callable")
    start = time.perf_counter()
    arrays, err, stats = _core.run_adaptive(
        sim._core, t_final_s, rec_dt, integ.rtol, integ.atol_for(sim.n_states), integ.h_min_s,
        integ.h_max_s, integ.keep_steps, cb)
    wall = time.perf_counter() - start
    res = SimulationResult(arrays, sim.scenario, rec_dt, 1, wall, "ok" if err is None else str(err))
    _annotate(res, "adaptive", stats)
    if err is not None:
        err.partial = res  # type: ignore[attr-defined]
        raise err
    return res


def run_batch(sims: Sequence[_core.Simulator], scenarios: Sequence["Scenario"], t_final_s: float, dt_s: float,
              record_every: int, threads: Optional[int], progress: Any, integrator: Any) -> List[SimulationResult]:
    """The adaptive path of :func:`stratotrack.run_batch` (``sims``: the scenarios' core simulators)."""
    integ = check_integrator(integrator)
    assert isinstance(integ, Adaptive)
    rec_dt = _record_dt(integ, dt_s, record_every)
    kinds = {s.n_states for s in sims}
    if integ.atol is not None and len(kinds) > 1:
        raise _err("atol", integ.atol, "an explicit atol needs scenarios with the same number of states")
    atol = integ.atol_for(kinds.pop()) if (integ.atol is not None and kinds) else None
    cb = ProgressBar("batch") if progress is True else (progress or None)
    start = time.perf_counter()

    def results(raw: Any) -> List[SimulationResult]:
        wall = (time.perf_counter() - start) / max(len(sims), 1)
        out: List[SimulationResult] = []
        for scn, (arrays, err, stats) in zip(scenarios, raw):
            res = SimulationResult(arrays, scn, rec_dt, 1, wall, "ok" if err is None else str(err))
            _annotate(res, "adaptive", stats)
            res.error = err
            if err is not None:
                err.partial = res
            out.append(res)
        return out

    try:
        raw = _core.run_batch_adaptive(list(sims), float(t_final_s), rec_dt, integ.rtol, atol,
                                       integ.h_min_s, integ.h_max_s, threads, cb)
    except BaseException as e:
        # Stopped by Ctrl-C, cancel_runs() or the progress callback: every result on .partial.
        done = getattr(e, "results", None)
        if isinstance(done, list):
            e.partial = results(done)  # type: ignore[attr-defined]
            del e.results  # type: ignore[attr-defined]
        raise
    return results(raw)
