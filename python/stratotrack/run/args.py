"""Checks of the run arguments (``t_final_s``, ``dt_s``, ``record_every``) and of the memory
a run or a batch will record, shared by :class:`~stratotrack.Simulator` and
:func:`~stratotrack.run_batch`.

Memory: every recorded sample holds :data:`BYTES_PER_SAMPLE` bytes (one float64 per component
of each signal of the core's table, :data:`stratotrack.results.result.SIGNALS`). One run
records at most 1e7 samples (the core's limit); a
batch at most :data:`MAX_BATCH_SAMPLES` in total, and neither more than the memory the
machine has available when it starts (``MemAvailable`` of ``/proc/meminfo`` on Linux).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from ..config.checks import finite_real as _real, invalid as _err
from ..results.result import BYTES_PER_SAMPLE
from .integrators import RK4, Integrator, check_integrator

__all__ = ["DEFAULT_DT_S", "BYTES_PER_SAMPLE", "MAX_BATCH_SAMPLES", "RunPlan", "plan_run", "check_run_args",
           "check_memory", "check_adaptive_steps", "available_memory_bytes", "MAX_KEPT_STEPS", "recorded_samples"]

#: Documented default step (s): see docs/step-size.md.
DEFAULT_DT_S = 1e-3

#: Largest accepted ``record_every`` (the core takes a signed 64-bit integer).
MAX_RECORD_EVERY = 2**63 - 1
#: Most samples one batch may record in total (about 65 GB); ten runs at the per-run limit.
MAX_BATCH_SAMPLES = 100_000_000
# The core's per-run limits (rust/simulator/mod.rs MAX_STEPS, MAX_RECORDS); check_memory leaves
# runs over them to the core's own error (naming dt_s or record_every), the clearer one.
_CORE_MAX_STEPS = 100_000_000_000
_CORE_MAX_RECORDS = 10_000_000
#: Most accepted steps an adaptive run keeps with ``keep_steps=True`` (16 B each: 160 MB); the
#: core stops a run whose history would grow past it (rust/integrator/adaptive_config.rs
#: ``max_kept_steps``, whose default this is).
MAX_KEPT_STEPS = 10_000_000


def check_run_args(t_final_s: Any, dt_s: Any, record_every: Any, fixed_step: bool = True) -> Tuple[float, float, int]:
    """Types and ranges of the run arguments, with the core's rules (``RunConfig::n_steps`` in
    rust/simulator/mod.rs: at most 1e11 steps, a whole number of steps) so that a caller can
    check them before doing anything else; the core checks them again. ``fixed_step=False``
    (the adaptive integrator, where ``dt_s * record_every`` is only the default recording
    interval): the same checks of each argument, without the rules on the number of steps."""
    if isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)):
        raise _err("record_every", record_every, "must be an integer >= 1")
    record_every = int(record_every)
    if not 1 <= record_every <= MAX_RECORD_EVERY:
        raise _err("record_every", record_every, f"must be an integer in [1, {MAX_RECORD_EVERY}]")
    t_final_s, dt_s = _real("t_final_s", t_final_s), _real("dt_s", dt_s)
    if not dt_s > 0.0:
        raise _err("dt_s", dt_s, "must be > 0")
    if not t_final_s >= 0.0:
        raise _err("t_final_s", t_final_s, "must be >= 0")
    if not fixed_step:
        return t_final_s, dt_s, record_every
    if t_final_s > 0.0 and t_final_s / dt_s < 0.5:
        raise _err("t_final_s", t_final_s, f"is shorter than half a step dt_s = {dt_s!r}: the run would take no step")
    n = round(t_final_s / dt_s) if t_final_s / dt_s < 1e300 else math.inf
    if n > _CORE_MAX_STEPS:
        raise _err("dt_s", dt_s, f"t_final_s / dt_s = {float(n):e} steps exceeds the limit {float(_CORE_MAX_STEPS):e}")
    if abs(n * dt_s - t_final_s) > 1e-9 * max(t_final_s, dt_s):
        raise _err("t_final_s", t_final_s, f"must be a whole number of steps dt_s = {dt_s!r} (nearest: {n * dt_s!r} s)")
    return t_final_s, dt_s, record_every


def recorded_samples(n_steps: int, record_every: int) -> int:
    """Samples a run of ``n_steps`` records: steps 0, ``record_every``, ``2 record_every``, ...
    and the last step (the final state at ``t_final_s``) also when ``record_every`` does not
    divide ``n_steps`` (rust/simulator/mod.rs ``RunConfig``)."""
    return -(-n_steps // record_every) + 1


def check_adaptive_steps(t_final_s: float, integ: Any) -> None:
    """The adaptive integrator's step limits known before it runs: it takes at least
    ``t_final_s / h_max_s`` steps, which must stay within the RK4 limit (1e11 steps) and, with
    ``keep_steps``, within :data:`MAX_KEPT_STEPS`. (The core enforces both while running, for
    steps smaller than ``h_max_s``.)"""
    least = t_final_s / integ.h_max_s
    if least > _CORE_MAX_STEPS:
        raise _err("h_max_s", integ.h_max_s, f"t_final_s / h_max_s = {least:e} steps at least, over the limit "
                   f"{float(_CORE_MAX_STEPS):e}")
    if integ.keep_steps and least > MAX_KEPT_STEPS:
        raise _err("keep_steps", True, f"the run takes at least t_final_s / h_max_s = {least:e} steps, over the "
                   f"limit of {MAX_KEPT_STEPS} kept steps ({MAX_KEPT_STEPS * 16 / 1e6:.0f} MB); keep_steps=False "
                   "or a shorter run")


def available_memory_bytes() -> Optional[int]:
    """Memory available to new allocations now (bytes), or None where it cannot be read."""
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES")) * int(os.sysconf("SC_PAGE_SIZE"))
    except (AttributeError, OSError, ValueError):
        return None


def _gb(n_bytes: float) -> str:
    return f"{n_bytes / 1e9:.3g} GB"


def check_memory(n_runs: int, t_final_s: float, dt_s: float, record_every: int, param: str = "record_every") -> None:
    """Refuse a run (``n_runs = 1``) or a batch whose recording would not fit: more than
    :data:`MAX_BATCH_SAMPLES` samples in a batch, or more bytes than the machine has available.
    The error names the numbers (param ``record_every``, the knob that fixes it, or ``param``:
    ``record_dt_s`` of an adaptive run that sets it)."""
    n_steps = t_final_s / dt_s
    if not n_steps <= _CORE_MAX_STEPS:
        return
    n_steps = int(round(n_steps))
    per_run = recorded_samples(n_steps, record_every)
    if per_run > _CORE_MAX_RECORDS:
        return
    samples = n_runs * per_run
    total = samples * BYTES_PER_SAMPLE
    what = (f"{n_runs} runs x {per_run} samples = {samples} samples x {BYTES_PER_SAMPLE} B = {_gb(total)}"
            if n_runs > 1 else f"{per_run} samples x {BYTES_PER_SAMPLE} B = {_gb(total)}")
    if n_runs > 1 and samples > MAX_BATCH_SAMPLES:
        raise _err(param, record_every if param == "record_every" else dt_s,
                   f"the batch would record {what}, over the batch limit of {MAX_BATCH_SAMPLES} samples "
                   f"({_gb(MAX_BATCH_SAMPLES * BYTES_PER_SAMPLE)}); record less often or split the batch")
    avail = available_memory_bytes()
    if avail is not None and total > avail:
        raise _err(param, record_every if param == "record_every" else dt_s,
                   f"the {'batch' if n_runs > 1 else 'run'} would record {what}, more than the memory "
                   f"available now ({_gb(avail)}); record less often"
                   + (" or split the batch" if n_runs > 1 else ""))


@dataclass(frozen=True)
class RunPlan:
    """A checked run (or batch): what the core's ``run`` is given and what the results say."""

    t_final_s: float
    integrator: Integrator
    #: Sample spacing of the results: ``dt_s * record_every`` s (the RK4 step and the steps
    #: between samples; the adaptive integrator: its recording interval and 1).
    dt_s: float
    record_every: int
    #: The integrator's dict for the core.
    config: Dict[str, Any]


def plan_run(t_final_s: Any, dt_s: Any, record_every: Any, integrator: Any,
             n_states: Sequence[int]) -> RunPlan:
    """Check the arguments of :meth:`Simulator.run` / :func:`run_batch` for runs of the given
    numbers of states, with either integrator (``None``: RK4 of ``dt_s``), and the memory the
    runs will record. The one checker of both paths: ``t_final_s``, ``dt_s`` and
    ``record_every`` are checked the same way whichever integrator runs."""
    integ = check_integrator(integrator) if integrator is not None else None
    if integ is None or isinstance(integ, RK4):
        t, dt, every = check_run_args(t_final_s, dt_s if integ is None else integ.dt_s, record_every)
        check_memory(len(n_states), t, dt, every)
        rk4 = RK4(dt) if integ is None else integ
        return RunPlan(t, rk4, dt, every, rk4.to_config(every))
    t, dt, every = check_run_args(t_final_s, dt_s, record_every, fixed_step=False)
    record_dt = integ.record_dt_s if integ.record_dt_s is not None else dt * every
    check_memory(len(n_states), t, record_dt, 1, "record_every" if integ.record_dt_s is None else "record_dt_s")
    check_adaptive_steps(t, integ)
    return RunPlan(t, integ, record_dt, 1, integ.to_config(record_dt, n_states))
