"""A run you can step: :class:`Run` (from :meth:`stratotrack.Simulator.start`), its
:class:`Measurement` and its :class:`Snapshot`.

The run is fixed-step RK4 on the grid ``t_k = k dt_s`` (docs/stepping.md). ``advance(t_s)``
integrates to ``t_s`` (on the grid, not backwards); a run split into any number of ``advance``
calls has the same bits as one run, with actuators, wind and turbulence on. With an
:class:`~stratotrack.External` controller, ``advance(t_s, command)`` writes the command at the
current time and holds it (zero-order hold) until the next update. ``snapshot()`` copies the
whole run state (plant, controller, actuator lags and rates, turbulence phase, the recording
clock and the record so far); ``restore(snapshot)`` continues from it bit for bit, also after
pickling. ``advance`` runs in Rust with the GIL released and stops on Ctrl-C.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from .._core import MEASUREMENT_FIELDS as _CORE_FIELDS
from ..config.checks import finite_real
from ..config.checks import invalid as _err
from ..config.scenario import Scenario
from ..errors import SimulationError
from ..results.result import SimulationResult

__all__ = ["Run", "Measurement", "Snapshot", "MEASUREMENT_FIELDS", "MEASUREMENT_FLOATS"]

#: The measurement's fields: (name, numbers, unit), in the core's order.
MEASUREMENT_FIELDS = tuple(_CORE_FIELDS)
#: Numbers in the core's measurement array.
MEASUREMENT_FLOATS = sum(w for _, w, _ in MEASUREMENT_FIELDS)
#: ``(name, offset, width)`` of each field in the core's measurement array.
_SLICES = tuple((name, sum(w for _, w, _ in MEASUREMENT_FIELDS[:j]), w) for j, (name, w, _) in enumerate(MEASUREMENT_FIELDS))


@dataclass(frozen=True)
class Measurement:
    """What a controller reads at time ``t_s``: the plant's state and air data, and the desired
    state of docs/model.md section 4 at the same time (never noisy).

    Arrays (numpy, float):

    * ``attitude_rad`` (3): ``[phi, theta, psi]``; ``position_m`` (3): ``[x_n, y_e, z_d]``, NED;
    * ``rates_rad_s`` (3): body rates ``[p, q, r]``;
    * ``velocity_m_s`` (3): ground-relative body velocity ``[u, v, w]``;
      ``air_velocity_m_s`` (3): air-relative body velocity (equal in still air);
    * ``airspeed_m_s``, ``alpha_rad`` (angle of attack), ``beta_rad`` (sideslip): floats;
    * ``desired_x`` (6): ``x_c = [phi_c, theta_c, psi_c, x_c, y_c, z_c]`` (rad, m);
      ``desired_y`` (6): ``y_c = [omega_c; v_c]`` (rad/s, m/s, body frame of the reference);
      ``desired_xdot`` (6), ``desired_xddot`` (6): the first and second time derivatives of
      ``x_c``; ``desired_ydot`` (6): that of ``y_c``.

    The arrays are read-only views of one float array. :meth:`Run.measure` returns a new
    measurement each time; the one a Python controller's ``update`` receives in
    ``Simulator.run(..., controller=obj)`` is reused: it is valid until ``update`` returns
    (the next sample overwrites its arrays and its floats), so keep :meth:`copy` of it, or
    copies of its arrays, to remember it.
    """

    t_s: float
    attitude_rad: np.ndarray
    position_m: np.ndarray
    rates_rad_s: np.ndarray
    velocity_m_s: np.ndarray
    air_velocity_m_s: np.ndarray
    airspeed_m_s: float
    alpha_rad: float
    beta_rad: float
    desired_x: np.ndarray
    desired_y: np.ndarray
    desired_xdot: np.ndarray
    desired_xddot: np.ndarray
    desired_ydot: np.ndarray

    @classmethod
    def _from_core(cls, flat: np.ndarray) -> "Measurement":
        """From the core's one array (``MEASUREMENT_FIELDS`` in order): read-only views of it,
        floats for the one-wide fields (no copy, no per-field conversion: this runs at every
        sample of a Python controller)."""
        flat.flags.writeable = False
        m = object.__new__(cls)
        m.__dict__.update({name: (float(flat[i]) if w == 1 else flat[i:i + w]) for name, i, w in _SLICES})
        m.__dict__["_flat"] = flat
        return m

    def copy(self) -> "Measurement":
        """A measurement of its own (a copy of the array): it stays as it is when the loop
        reuses this one at the next sample."""
        flat = self.__dict__.get("_flat")
        if flat is None:  # made by the constructor (dataclasses.replace): from the fields
            flat = np.concatenate([np.atleast_1d(np.asarray(getattr(self, name), dtype=float))
                                   for name, _, _ in MEASUREMENT_FIELDS])
        return Measurement._from_core(np.array(flat, dtype=float))


@dataclass(frozen=True)
class Snapshot:
    """The whole state of a :class:`Run` at ``t_s`` (bytes in a versioned format, with the
    scenario's fingerprint: restoring onto a run of another scenario is a
    :class:`~stratotrack.ConfigurationError`). Picklable and copyable."""

    data: bytes
    t_s: float
    scenario_name: str

    def __repr__(self) -> str:
        return f"<stratotrack.Snapshot of {self.scenario_name!r} at t = {self.t_s} s, {len(self.data)} B>"


class Run:
    """A fixed-step RK4 run that advances on demand (see the module documentation). Made by
    :meth:`stratotrack.Simulator.start`."""

    def __init__(self, core: Any, scenario: Scenario):
        self._core = core
        self.scenario = scenario
        self._wall_s = 0.0

    @property
    def t(self) -> float:
        """Time of the state (s)."""
        return float(self._core.t_s)

    @property
    def dt_s(self) -> float:
        """The step (s)."""
        return float(self._core.dt_s)

    @property
    def k(self) -> int:
        """Steps taken from t = 0 (``t = k dt_s``)."""
        return int(self._core.k)

    @property
    def external_output(self) -> Optional[str]:
        """``"tau"``, ``"u"`` or ``"actuators"`` if the controller is :class:`~stratotrack.External`."""
        return self._core.external_output

    def measure(self) -> Measurement:
        """The :class:`Measurement` at the current time."""
        return Measurement._from_core(self._core.measure())

    def state(self) -> np.ndarray:
        """The closed-loop state at the current time (documented layout, ``Simulator.n_states``)."""
        return np.asarray(self._core.state())

    def _command(self, command: Any) -> Optional[list]:
        if command is None:
            return None
        try:
            a = np.asarray(command, dtype=float)
        except (TypeError, ValueError):
            raise _err("command", command, f"must be 6 numbers (the command at t = {self.t} s)") from None
        if a.shape != (6,):
            raise _err("command", f"shape {a.shape}", f"must have shape (6,) (the command at t = {self.t} s)")
        return a.tolist()

    def advance(self, t_s: float, command: Any = None) -> None:
        """Integrate to ``t_s`` (a whole number of steps ``dt_s``, not before :attr:`t`).
        ``command`` (6 numbers, see :class:`~stratotrack.External` for what they are) is held
        from the current time on; it must be ``None`` for a built-in controller. A failure
        raises a :class:`~stratotrack.SimulationError` with the samples so far on ``partial``;
        the run then needs :meth:`restore` to go on."""
        t_s = finite_real("t_s", t_s)
        cmd = self._command(command)
        start = time.perf_counter()
        try:
            self._core.advance(t_s, cmd)
        except SimulationError as e:
            e.partial = self.result()
            raise
        finally:
            self._wall_s += time.perf_counter() - start

    def snapshot(self) -> Snapshot:
        """The whole run state (:class:`Snapshot`)."""
        return Snapshot(bytes(self._core.snapshot()), self.t, self.scenario.name)

    def restore(self, snapshot: Snapshot) -> None:
        """Continue from ``snapshot`` (of a run of the same scenario), bit for bit."""
        if not isinstance(snapshot, Snapshot):
            raise _err("snapshot", snapshot, "must be a stratotrack.Snapshot (from Run.snapshot())")
        self._core.restore(snapshot.data)

    @property
    def record_every(self) -> int:
        """Steps between two recorded samples (a restored snapshot brings its own)."""
        return int(self._core.record_every)

    def result(self) -> SimulationResult:
        """The samples recorded so far, as a :class:`~stratotrack.SimulationResult`."""
        arrays, err, stats = self._core.record()
        return SimulationResult(
            arrays, self.scenario, self.dt_s, self.record_every, self._wall_s, "ok" if err is None else str(err),
            t_final_s=self.t, integrator="rk4",
            step_stats={k: int(stats[k]) for k in ("accepted", "rejected", "rhs_evals")},
            step_t=np.asarray(stats["step_t"]), step_h=np.asarray(stats["step_h"]), error=err)

    def __repr__(self) -> str:
        return f"<stratotrack.Run {self.scenario.name!r} at t = {self.t} s>"
