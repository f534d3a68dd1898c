"""Many runs at once: parallel batches (rayon threads in Rust, GIL released) and Monte-Carlo
sampling of uncertain plant parameters.

>>> import stratotrack as st
>>> scns = st.monte_carlo(st.paper_scenario("A"), n=100, seed=1)
>>> results = st.run_batch(scns, t_final_s=50.0, record_every=1000, progress=True)
>>> [r.status for r in results if not r.success]      # per-run status, nothing dropped
"""

from __future__ import annotations

import dataclasses
import time
from typing import Dict, List, Optional, Sequence

import numpy as np

from . import _core
from ._progress import ProgressBar
from .errors import ConfigurationError
from .result import SimulationResult
from .scenario import Scenario
from .simulator import DEFAULT_DT_S, Simulator, _check_run_args

__all__ = ["run_batch", "monte_carlo", "DEFAULT_SPREAD"]

#: Default relative standard deviations of :func:`monte_carlo` (plant parameters).
DEFAULT_SPREAD: Dict[str, float] = {
    "mass_kg": 0.05,
    "rho_kg_m3": 0.05,
    "i_x_kg_m2": 0.10,
    "i_y_kg_m2": 0.10,
    "i_z_kg_m2": 0.10,
    "x_g_m": 0.10,
    "z_g_m": 0.10,
}


def run_batch(scenarios: Sequence[Scenario], t_final_s: float = 100.0, dt_s: float = DEFAULT_DT_S,
              record_every: int = 100, threads: Optional[int] = None, progress=False,
              integrator=None) -> List[SimulationResult]:
    """Run every scenario (in parallel on ``threads`` threads, all cores by default) and return
    one :class:`SimulationResult` per scenario, in order. A run that fails does not raise: its
    result has ``success == False``, ``status`` (the message), ``error`` (the exception) and the
    samples recorded up to the failure. Results are bit-identical to single runs.
    ``progress``: ``True`` for a progress bar, or a callable ``f(runs_done, runs_total)``.
    ``integrator``: as in :meth:`Simulator.run` (``stratotrack.RK4`` or ``stratotrack.Adaptive``)."""
    from . import integrators

    if integrator is not None and isinstance(integrators._check(integrator), integrators.RK4):
        dt_s, integrator = integrator.dt_s, None
    t_final_s, dt_s, record_every = _check_run_args(t_final_s, dt_s, record_every)
    scenarios = list(scenarios)
    for i, s in enumerate(scenarios):
        if not isinstance(s, Scenario):
            raise ConfigurationError(f"invalid scenarios[{i}] = {s!r}: must be a stratotrack.Scenario")
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, (int, np.integer))):
        raise ConfigurationError(f"invalid threads = {threads!r}: must be a positive integer or None")
    sims = [Simulator(s) for s in scenarios]
    if integrator is not None:
        return integrators.run_batch(sims, scenarios, t_final_s, dt_s, record_every,
                                     None if threads is None else int(threads), progress, integrator)
    cb = ProgressBar("batch") if progress is True else (progress or None)
    start = time.perf_counter()
    raw = _core.run_batch([s._core for s in sims], t_final_s, dt_s, record_every,
                          None if threads is None else int(threads), cb)
    wall = (time.perf_counter() - start) / max(len(sims), 1)
    out = []
    for scn, (arrays, err) in zip(scenarios, raw):
        res = SimulationResult(arrays, scn, dt_s, record_every, wall, "ok" if err is None else str(err))
        res.error = err
        if err is not None:
            err.partial = res
        out.append(res)
    return out


def monte_carlo(base: Scenario, n: int, seed: Optional[int] = None,
                spread: Optional[Dict[str, float]] = None) -> List[Scenario]:
    """``n`` variants of ``base`` whose *plant* parameters are drawn independently from normal
    distributions ``value * (1 + spread[name] * N(0, 1))`` (relative standard deviations,
    default :data:`DEFAULT_SPREAD`). The controller's model and ``theta_hat0`` stay nominal,
    so each run measures robustness to the parametric uncertainty. Reproducible with ``seed``.
    Draws that give a non-physical plant (e.g. negative mass) are redrawn."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 0:
        raise ConfigurationError(f"invalid n = {n!r}: must be a non-negative integer")
    spread = dict(DEFAULT_SPREAD if spread is None else spread)
    names = {f.name for f in dataclasses.fields(base.plant)}
    for k, v in spread.items():
        if k not in names:
            raise ConfigurationError(f"invalid spread key {k!r}: not an AirshipParams field")
        if not isinstance(getattr(base.plant, k), float):
            raise ConfigurationError(f"invalid spread key {k!r}: only scalar parameters can be sampled")
        if not (isinstance(v, (int, float)) and v >= 0 and np.isfinite(v)):
            raise ConfigurationError(f"invalid spread[{k!r}] = {v!r}: must be a finite number >= 0")
    model = base.model or base.plant
    rng = np.random.default_rng(seed)
    out: List[Scenario] = []
    while len(out) < n:
        changes = {k: getattr(base.plant, k) * (1.0 + s * rng.standard_normal()) for k, s in spread.items()}
        try:
            scn = dataclasses.replace(base, plant=dataclasses.replace(base.plant, **changes), model=model,
                                      name=f"{base.name}-mc{len(out)}")
        except ConfigurationError:
            continue
        out.append(scn)
    return out
