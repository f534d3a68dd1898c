"""The :class:`Simulator`: runs a :class:`~stratotrack.Scenario` in the Rust core.

The run executes in Rust with the GIL released (other Python threads keep running), checks for
Ctrl-C every ~2000 steps, and returns a :class:`~stratotrack.SimulationResult`. A run that
fails (divergence, singularity, degenerate reference) raises a
:class:`~stratotrack.errors.SimulationError` whose ``partial`` attribute holds the samples
recorded up to the failure.
"""

from __future__ import annotations

from typing import Callable, Optional, Union

import numpy as np

from . import batch
from ..config.checks import finite_real
from ..config.checks import invalid as _err
from ..config.presets import paper_scenario
from ..config.scenario import Scenario
from ..results.result import SimulationResult
from .args import DEFAULT_DT_S, check_run_args, plan_run
from .execute import run_one
from .external import run_controller
from .protocol import Controller
from .integrators import Integrator
from .stepping import Run

__all__ = ["Simulator", "DEFAULT_DT_S"]

Progress = Union[bool, Callable[[int, int], None], None]


class Simulator:
    """Closed-loop simulator of one scenario (the paper's helix with gain set A by default).

    >>> import stratotrack as st
    >>> res = st.Simulator(st.paper_scenario("ii")).run(t_final_s=10.0)
    """

    def __init__(self, scenario: Optional[Scenario] = None):
        if scenario is None:
            scenario = paper_scenario("ii")
        if not isinstance(scenario, Scenario):
            raise _err("scenario", scenario, "must be a stratotrack.Scenario")
        self.scenario = scenario
        self._core = scenario._core_simulator()  # validated when the scenario was built

    @property
    def n_states(self) -> int:
        """Closed-loop states integrated (80 adaptive, 18 PID, 20 certainty-equivalence)."""
        return self._core.n_states

    def run(self, t_final_s: float = 100.0, dt_s: float = DEFAULT_DT_S, record_every: int = 100,
            progress: Progress = False, integrator: Optional[Integrator] = None,
            controller: Optional[Controller] = None) -> SimulationResult:
        """Simulate from t = 0 to ``t_final_s`` with fixed-step RK4 of ``dt_s`` seconds,
        recording every ``record_every`` steps (and t = 0).

        ``progress``: ``True`` for a text progress bar on stderr, or a callable
        ``f(steps_done, steps_total)`` called about 100 times per run.

        ``integrator``: ``stratotrack.RK4(dt_s=...)`` (replaces ``dt_s``) or
        ``stratotrack.Adaptive(rtol=..., atol=...)`` (records every ``record_dt_s``, by default
        ``dt_s * record_every``). The result says which ran (``integrator``) and how many
        steps it took (``step_stats``: accepted / rejected steps, right-hand-side
        evaluations). See :mod:`stratotrack.integrators`.

        ``controller``: a Python controller (:class:`~stratotrack.Controller`), called at the
        scenario's sample instants (``sample_period_s`` must be set) with the command held in
        between; see :mod:`stratotrack.run.external`.
        """
        if controller is not None:
            return run_controller(self, controller, t_final_s, dt_s, record_every, progress, integrator)
        plan = plan_run(t_final_s, dt_s, record_every, integrator, [self.n_states])
        return run_one(self._core, self.scenario, plan, progress)

    def start(self, t0_s: float = 0.0, dt_s: float = DEFAULT_DT_S, record_every: int = 1) -> Run:
        """A fixed-step RK4 run from the scenario's initial state at ``t0_s`` (a whole number
        of steps ``dt_s``) that advances on demand, recording every ``record_every`` steps
        (and ``t0_s``): see :class:`~stratotrack.Run` and docs/stepping.md."""
        if isinstance(record_every, bool) or not isinstance(record_every, (int, np.integer)) or record_every < 1:
            raise _err("record_every", record_every, "must be an integer >= 1")
        t0_s, dt_s = finite_real("t0_s", t0_s), finite_real("dt_s", dt_s)
        return Run(self._core.start(t0_s, dt_s, int(record_every)), self.scenario)

    def states(self, t_final_s: float, dt_s: float = DEFAULT_DT_S) -> np.ndarray:
        """Every closed-loop state at every step, (n_steps + 1, n_states) (diagnostics)."""
        t_final_s, dt_s, _ = check_run_args(t_final_s, dt_s, 1)
        return self._core.states(t_final_s, dt_s)

    @staticmethod
    def run_batch(scenarios, t_final_s: float = 100.0, dt_s: float = DEFAULT_DT_S, record_every: int = 100,
                  threads=None, progress: Progress = False, integrator: Optional[Integrator] = None):
        """Run many scenarios in parallel: see :func:`stratotrack.run_batch`."""
        return batch.run_batch(scenarios, t_final_s, dt_s, record_every, threads, progress, integrator)

    def __repr__(self) -> str:
        return f"<stratotrack.Simulator {self.scenario.name!r}, {self.n_states} states>"

