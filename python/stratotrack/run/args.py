"""Checks of the run arguments (``t_final_s``, ``dt_s``, ``record_every``) and of the memory
a run or a batch will record, shared by :class:`~stratotrack.Simulator` and
:func:`~stratotrack.run_batch`.

Memory: every recorded sample holds :data:`BYTES_PER_SAMPLE` bytes (t, x, y, x_ref, y_ref, z1,
z2, theta_est, u, u_cmd, tau, actuators, actuators_cmd, wind, air: 81 float64). One run records at most 1e7 samples (the core's limit); a
batch at most :data:`MAX_BATCH_SAMPLES` in total, and neither more than the memory the
machine has available when it starts (``MemAvailable`` of ``/proc/meminfo`` on Linux).
"""

from __future__ import annotations

import math
import os
from typing import Any, Optional, Tuple

import numpy as np

from ..config.checks import finite_real as _real, invalid as _err

__all__ = ["DEFAULT_DT_S", "BYTES_PER_SAMPLE", "MAX_BATCH_SAMPLES", "check_run_args", "check_memory",
           "available_memory_bytes"]

#: Documented default step (s): see docs/step-size.md.
DEFAULT_DT_S = 1e-3

#: Largest accepted ``record_every`` (the core takes a signed 64-bit integer).
MAX_RECORD_EVERY = 2**63 - 1
#: Bytes one recorded sample takes: 81 float64 (t 1, six (n, 6) states and errors, theta_est 8,
#: u, u_cmd, tau, actuators, actuators_cmd 6 each, wind 3, air data 3).
BYTES_PER_SAMPLE = 8 * (1 + 6 * 6 + 8 + 5 * 6 + 3 + 3)
#: Most samples one batch may record in total (about 65 GB); ten runs at the per-run limit.
MAX_BATCH_SAMPLES = 100_000_000
# The core's per-run limits (rust/simulator/mod.rs MAX_STEPS, MAX_RECORDS); check_memory leaves
# runs over them to the core's own error (naming dt_s or record_every), the clearer one.
_CORE_MAX_STEPS = 100_000_000_000
_CORE_MAX_RECORDS = 10_000_000


def check_run_args(t_final_s: Any, dt_s: Any, record_every: Any) -> Tuple[float, float, int]:
    """Types and ranges of the run arguments, with the core's rules (``RunConfig::n_steps`` in
    rust/simulator/mod.rs: at most 1e11 steps, a whole number of steps) so that a caller can
    check them before doing anything else; the core checks them again."""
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
    if t_final_s > 0.0 and t_final_s / dt_s < 0.5:
        raise _err("t_final_s", t_final_s, f"is shorter than half a step dt_s = {dt_s!r}: the run would take no step")
    n = round(t_final_s / dt_s) if t_final_s / dt_s < 1e300 else math.inf
    if n > _CORE_MAX_STEPS:
        raise _err("dt_s", dt_s, f"t_final_s / dt_s = {float(n):e} steps exceeds the limit {float(_CORE_MAX_STEPS):e}")
    if abs(n * dt_s - t_final_s) > 1e-9 * max(t_final_s, dt_s):
        raise _err("t_final_s", t_final_s, f"must be a whole number of steps dt_s = {dt_s!r} (nearest: {n * dt_s!r} s)")
    return t_final_s, dt_s, record_every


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


def check_memory(n_runs: int, t_final_s: float, dt_s: float, record_every: int) -> None:
    """Refuse a run (``n_runs = 1``) or a batch whose recording would not fit: more than
    :data:`MAX_BATCH_SAMPLES` samples in a batch, or more bytes than the machine has available.
    The error names the numbers (param ``record_every``, the knob that fixes it)."""
    n_steps = t_final_s / dt_s
    if not n_steps <= _CORE_MAX_STEPS:
        return
    n_steps = int(round(n_steps))
    per_run = n_steps // record_every + 1
    if per_run > _CORE_MAX_RECORDS:
        return
    samples = n_runs * per_run
    total = samples * BYTES_PER_SAMPLE
    what = (f"{n_runs} runs x {per_run} samples = {samples} samples x {BYTES_PER_SAMPLE} B = {_gb(total)}"
            if n_runs > 1 else f"{per_run} samples x {BYTES_PER_SAMPLE} B = {_gb(total)}")
    if n_runs > 1 and samples > MAX_BATCH_SAMPLES:
        raise _err("record_every", record_every,
                   f"the batch would record {what}, over the batch limit of {MAX_BATCH_SAMPLES} samples "
                   f"({_gb(MAX_BATCH_SAMPLES * BYTES_PER_SAMPLE)}); record less often or split the batch")
    avail = available_memory_bytes()
    if avail is not None and total > avail:
        raise _err("record_every", record_every,
                   f"the {'batch' if n_runs > 1 else 'run'} would record {what}, more than the memory "
                   f"available now ({_gb(avail)}); record less often"
                   + (" or split the batch" if n_runs > 1 else ""))
