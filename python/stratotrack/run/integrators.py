"""Integrators of a run: fixed-step RK4 (the default) or the adaptive Tsitouras 5(4) pair.

An integrator is a value passed as ``integrator=`` (fixed step is one kind of step control, as
diffrax's ``ConstantStepSize`` is); both kinds run through the core's one entry point
(``_core.run``, see :mod:`stratotrack.run.execute`) with the dict of their ``to_config``.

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
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, ClassVar, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from .. import _core
from ..config.checks import finite_real as _real, flag, invalid as _err

if TYPE_CHECKING:  # pragma: no cover
    from .simulator import Simulator

__all__ = ["RK4", "Adaptive", "Integrator", "check_integrator"]

#: Tightest accepted rtol (below it the error estimate is round-off).
MIN_RTOL = 1e-14


@dataclass(frozen=True)
class RK4:
    """Classic fixed-step RK4 with step ``dt_s`` (s); the default integrator (``dt_s=1e-3``,
    :data:`stratotrack.DEFAULT_DT_S`)."""

    dt_s: float = 1e-3

    #: Name of the integrator in results (``result.integrator``) and in the core's dict.
    kind: ClassVar[str] = "rk4"

    def __post_init__(self) -> None:
        dt = _real("dt_s", self.dt_s)
        if not (math.isfinite(dt) and dt > 0.0):
            raise _err("dt_s", self.dt_s, "must be finite and > 0")
        object.__setattr__(self, "dt_s", dt)

    def to_config(self, record_every: int) -> Dict[str, Any]:
        """The dict the core's ``run`` reads: this step, recording every ``record_every`` steps."""
        return {"kind": self.kind, "dt_s": self.dt_s, "record_every": int(record_every)}


@dataclass(frozen=True)
class Adaptive:
    """Adaptive Tsitouras 5(4) with error control and dense output.

    ``rtol``: relative tolerance (finite, >= 1e-14). ``atol``: ``None`` (``rtol`` times the
    block scales), one number (finite, > 0) for every state, or one per state (``Simulator.n_states``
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

    #: Name of the integrator in results (``result.integrator``) and in the core's dict.
    kind: ClassVar[str] = "adaptive"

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
                if not (math.isfinite(v) and v > 0.0):
                    # 0 would divide 0/0 in the error norm for a state that is zero
                    raise _err("atol" if np.ndim(self.atol) == 0 else f"atol[{i}]", v,
                               "must be finite and > 0 (a zero tolerance makes the error norm 0/0 "
                               "for a state at zero)")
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
        object.__setattr__(self, "keep_steps", flag("keep_steps", self.keep_steps))

    def atol_for(self, n_states: int) -> Optional[List[float]]:
        """The per-state absolute tolerances for ``n_states`` states (None: the defaults)."""
        if self.atol is None:
            return None
        if isinstance(self.atol, float):
            return [self.atol] * n_states
        if len(self.atol) != n_states:
            raise _err("atol", f"{len(self.atol)} values", f"must have one value per state ({n_states})")
        return list(self.atol)

    def to_config(self, record_dt_s: float, n_states: Sequence[int]) -> Dict[str, Any]:
        """The dict the core's ``run`` reads, recording every ``record_dt_s`` seconds, for runs
        of the given numbers of states (an explicit ``atol`` needs them all equal)."""
        kinds = set(n_states)
        if self.atol is not None and len(kinds) > 1:
            raise _err("atol", self.atol, "an explicit atol needs scenarios with the same number of states")
        atol = self.atol_for(kinds.pop()) if (self.atol is not None and kinds) else None
        return {"kind": self.kind, "record_dt_s": float(record_dt_s), "rtol": self.rtol, "atol": atol,
                "h_min_s": self.h_min_s, "h_max_s": self.h_max_s, "keep_steps": self.keep_steps}

    @staticmethod
    def default_atol(sim: "Simulator", rtol: float = 1e-8) -> np.ndarray:
        """The absolute tolerances used when ``atol`` is None (documented layout)."""
        return np.asarray(_core.default_atol(sim._core, float(rtol)))


Integrator = Union[RK4, Adaptive]


def check_integrator(integrator: Any) -> Integrator:
    """``integrator`` if it is one (a :class:`RK4` or an :class:`Adaptive`), else the
    ``ConfigurationError`` naming it."""
    if not isinstance(integrator, (RK4, Adaptive)):
        raise _err("integrator", integrator, "must be stratotrack.RK4(...) or stratotrack.Adaptive(...)")
    return integrator
