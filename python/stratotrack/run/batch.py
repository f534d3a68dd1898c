"""Many runs at once: parallel batches (rayon threads in Rust, GIL released) and Monte-Carlo
sampling of uncertain plant parameters.

>>> import stratotrack as st
>>> scns = st.monte_carlo(st.paper_scenario("ii"), n=100, seed=1)
>>> results = st.run_batch(scns, t_final_s=50.0, record_every=1000, progress=True)
>>> [r.status for r in results if not r.success]      # per-run status, nothing dropped

Ctrl-C (in any thread) or an exception of the ``progress`` callback stops every run of a batch
within a few thousand steps; the exception re-raised carries ``.partial``: the list of
results, complete for the runs that finished and partial (``status`` "simulation interrupted
...") for the others.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from ..config.checks import finite_real as _real, invalid as _err
from ..config.scenario import AirshipParams, Scenario
from ..errors import ConfigurationError
from ..results.result import SimulationResult
from .args import DEFAULT_DT_S, plan_run
from .execute import progress_callback, run_many
from .integrators import Integrator

__all__ = ["run_batch", "monte_carlo", "DEFAULT_SPREAD", "MAX_MONTE_CARLO_N", "MAX_THREADS"]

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
#: Most variants one :func:`monte_carlo` call draws: each is a validated Scenario (with its
#: core simulator) held in memory, about 5 kB and 0.4 ms to build (100 000: about 40 s, 0.5 GB).
MAX_MONTE_CARLO_N = 100_000
#: Consecutive invalid draws after which :func:`monte_carlo` gives up (the spread cannot give a
#: valid plant, e.g. it samples a field the model must share with the plant).
MAX_CONSECUTIVE_REJECTS = 100
#: Most worker threads of one batch.
MAX_THREADS = 1024


def run_batch(scenarios: Sequence[Scenario], t_final_s: float = 100.0, dt_s: float = DEFAULT_DT_S,
              record_every: int = 100, threads: Optional[int] = None, progress: Any = False,
              integrator: Optional[Integrator] = None) -> List[SimulationResult]:
    """Run every scenario (in parallel on ``threads`` threads, all cores by default) and return
    one :class:`SimulationResult` per scenario, in order. A run that fails does not raise: its
    result has ``success == False``, ``status`` (the message), ``error`` (the exception) and the
    samples recorded up to the failure. Results are bit-identical to single runs.
    ``progress``: ``True`` for a progress bar, or a callable ``f(runs_done, runs_total)``.
    ``integrator``: as in :meth:`Simulator.run` (``stratotrack.RK4`` or ``stratotrack.Adaptive``).

    Before anything runs, the batch's total recording is checked against
    ``MAX_BATCH_SAMPLES`` and the machine's available memory. Ctrl-C (or an exception of
    ``progress``) stops the batch; the exception carries ``.partial``, the list of results."""
    if isinstance(scenarios, Scenario):
        raise _err("scenarios", scenarios, "must be a list of Scenario, not one Scenario (wrap it in a list)")
    if isinstance(scenarios, (str, bytes, Mapping)):
        raise _err("scenarios", scenarios, "must be a list of stratotrack.Scenario")
    try:
        scenarios = list(scenarios)
    except TypeError:
        raise _err("scenarios", scenarios, "must be a list of stratotrack.Scenario") from None
    for i, s in enumerate(scenarios):
        if not isinstance(s, Scenario):
            raise _err(f"scenarios[{i}]", s, "must be a stratotrack.Scenario")
    sims = [s._core_simulator() for s in scenarios]
    plan = plan_run(t_final_s, dt_s, record_every, integrator, [s.n_states for s in sims])
    if threads is not None:
        if isinstance(threads, (bool, np.bool_)) or not isinstance(threads, (int, np.integer)):
            raise _err("threads", threads, "must be a positive integer or None (all cores)")
        if not 1 <= threads <= MAX_THREADS:
            raise _err("threads", threads, f"must be between 1 and {MAX_THREADS} (or None for all cores)")
        threads = int(threads)
    progress_callback(progress, "batch")  # checked before anything runs
    return run_many(sims, scenarios, plan, threads, progress)


def monte_carlo(base: Scenario, n: int, seed: Any = None,
                spread: Optional[Dict[str, float]] = None) -> List[Scenario]:
    """``n`` variants of ``base`` whose *plant* parameters are drawn independently from normal
    distributions ``value * (1 + spread[name] * N(0, 1))`` (relative standard deviations,
    default :data:`DEFAULT_SPREAD`). The controller's model and ``theta_hat0`` stay nominal,
    so each run measures robustness to the parametric uncertainty. Reproducible with ``seed``
    (an int >= 0, a ``numpy.random.SeedSequence`` or ``Generator``, or None).

    Draws that give a non-physical plant (e.g. negative mass) are redrawn; after
    :data:`MAX_CONSECUTIVE_REJECTS` invalid draws in a row the call stops with a
    ``ConfigurationError`` (param ``spread``) quoting the last reason. ``n`` is at most
    :data:`MAX_MONTE_CARLO_N`."""
    if not isinstance(base, Scenario):
        raise _err("base", base, "must be a stratotrack.Scenario")
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or not 0 <= n <= MAX_MONTE_CARLO_N:
        raise _err("n", n, f"must be an integer in [0, {MAX_MONTE_CARLO_N}] (each variant is a validated "
                           "Scenario held in memory; draw larger studies in several calls with different seeds)")
    n = int(n)
    if spread is not None and not isinstance(spread, Mapping):
        raise _err("spread", spread, "must be a dict {AirshipParams field: relative standard deviation} or None")
    spread = dict(DEFAULT_SPREAD if spread is None else spread)
    names = {f.name for f in dataclasses.fields(AirshipParams)}
    sigma: Dict[str, float] = {}
    for k, v in spread.items():
        if k not in names:
            raise _err("spread", k, "not an AirshipParams field")
        if not isinstance(getattr(base.plant, k), float):
            raise _err("spread", k, "only scalar parameters can be sampled")
        try:
            s = _real(f"spread[{k!r}]", v)
        except ConfigurationError as e:
            raise _err(f"spread[{k!r}]", v, "must be a finite real number >= 0 (a relative standard deviation, "
                                            "0.05 = 5 %)") from e
        if not s >= 0.0:
            raise _err(f"spread[{k!r}]", v, "must be >= 0 (a relative standard deviation)")
        sigma[k] = s
    if isinstance(seed, (bool, np.bool_, float, np.floating, str, bytes)):
        raise _err("seed", seed, "must be an integer >= 0, a numpy SeedSequence or Generator, or None")
    try:
        rng = np.random.default_rng(seed)
    except (TypeError, ValueError) as e:
        raise _err("seed", seed, f"must be an integer >= 0, a numpy SeedSequence or Generator, or None ({e})") from None
    model = base.model or base.plant
    out: List[Scenario] = []
    rejected = 0
    while len(out) < n:
        changes = {k: getattr(base.plant, k) * (1.0 + s * rng.standard_normal()) for k, s in sigma.items()}
        try:
            scn = dataclasses.replace(base, plant=dataclasses.replace(base.plant, **changes), model=model,
                                      name=f"{base.name}-mc{len(out)}")
        except ConfigurationError as e:
            rejected += 1
            if rejected >= MAX_CONSECUTIVE_REJECTS:
                raise _err("spread", {k: sigma[k] for k in sigma},
                           f"{rejected} draws in a row gave an invalid scenario ({len(out)} of {n} drawn), so this "
                           f"spread cannot give valid plants; the last one: {e}. A field the controller's model "
                           "must share with the plant (e.g. g_m_s2) cannot be sampled, and a spread too wide "
                           "makes parameters non-physical") from e
            continue
        rejected = 0
        out.append(scn)
    return out


