"""The result of a run, in the spirit of scipy's ``OdeResult`` and python-control's
``TimeResponseData``: time-major numpy arrays with labels, export to pandas / CSV / NPZ, and
``plot()``.

Arrays (n samples, t starting at 0 s):

* ``t`` (n,) s; ``x``, ``x_ref`` (n, 6) ``[phi, theta, psi (rad), x_n, y_e, z_d (m)]``;
  ``y``, ``y_ref`` (n, 6) ``[p, q, r (rad/s), u, v, w (m/s)]``;
* ``z1 = x - x_ref`` and ``z2 = R y - R_c y_c`` (n, 6) tracking errors (docs/model.md section 5);
* ``theta_est`` (n, 8) thetahat + kappa (the certainty-equivalence controller: thetahat; the PID
  holds the nominal thetahat(0)); ``sliding`` (n, 6) ``s = z2 + lambda z1`` of the
  certainty-equivalence controller (``None`` for the others);
* ``u`` (n, 6) applied input vector and ``u_cmd`` (n, 6) the commanded one (equal without
  physical actuators); ``tau`` (n, 6) raw controller output (adaptive: tau in the error
  coordinates; PID: u_pid); ``actuators`` (n, 6) applied physical actuators, thrusts F_1, F_2
  (N), vectoring angles mu_1, mu_2 (rad), rudder and elevator deflections (rad; Remark 3), and
  ``actuators_cmd`` (n, 6) the commanded ones;
* ``wind`` (n, 3) the wind at the airship (NED, m/s; zero in still air); ``air`` (n, 3)
  airspeed (m/s), angle of attack and sideslip (rad) of the air-relative velocity, also as
  ``airspeed_m_s``, ``alpha_rad``, ``beta_rad``;
* ``steps`` accepted steps, and per actuator channel ``position_limited_steps`` /
  ``rate_limited_steps`` (6,) the steps that started at a position / rate limit, as fractions
  ``position_limited_fraction`` / ``rate_limited_fraction`` (docs/model.md section 10);
* ``event_counts`` (len(EVENT_KINDS),) the actuator switches the integrator located, per kind
  (docs/model.md section 19), also as the dict ``events``.
"""

from __future__ import annotations

import os
import zipfile
from typing import Any, Callable, Dict, Optional, Tuple

import numpy as np

from .. import _core
from ..config.checks import invalid as _err
from ..errors import ConfigurationError
from .._optional import require
from ..config.controllers import CEGains
from ..config.scenario import THETA_LABELS, Scenario
from ..plot.figures import plot_overview

__all__ = ["SimulationResult", "STATE_LABELS", "RATE_LABELS", "U_LABELS", "ACTUATOR_LABELS", "SIGNALS",
           "ARRAY_NAMES", "ARRAY_WIDTHS", "SIGNAL_UNITS", "SIGNAL_LABELS", "BYTES_PER_SAMPLE", "EVENT_KINDS"]

STATE_LABELS: Tuple[str, ...] = ("phi", "theta", "psi", "x_n", "y_e", "z_d")
RATE_LABELS: Tuple[str, ...] = ("p", "q", "r", "u", "v", "w")
STATE_UNITS: Tuple[str, ...] = ("rad", "rad", "rad", "m", "m", "m")
RATE_UNITS: Tuple[str, ...] = ("rad/s", "rad/s", "rad/s", "m/s", "m/s", "m/s")
U_LABELS: Tuple[str, ...] = ("u1", "u2", "u3", "u4", "u5", "u6")
ACTUATOR_LABELS: Tuple[str, ...] = ("F_1", "F_2", "mu_1", "mu_2", "delta_R", "delta_E")
ACTUATOR_UNITS: Tuple[str, ...] = ("N", "N", "rad", "rad", "-", "-")
#: The recorded signals as the core's table gives them (rust/simulator/signals.rs): ``(name,
#: width, unit, label)`` in record order. The result's array attributes, :data:`ARRAY_NAMES`,
#: :data:`ARRAY_WIDTHS` and the bytes per sample come from it.
SIGNALS: Tuple[Tuple[str, int, str, str], ...] = tuple(_core.SIGNALS)
ARRAY_NAMES: Tuple[str, ...] = tuple(name for name, _, _, _ in SIGNALS)
#: Columns of each recorded array (0: one-dimensional, as ``t``).
ARRAY_WIDTHS: Dict[str, int] = {name: 0 if width == 1 else width for name, width, _, _ in SIGNALS}
#: Units of each signal's components (comma-separated) and what it holds.
SIGNAL_UNITS: Dict[str, str] = {name: unit for name, _, unit, _ in SIGNALS}
SIGNAL_LABELS: Dict[str, str] = {name: label for name, _, _, label in SIGNALS}
#: Bytes one recorded sample takes (the sum of the widths, float64).
BYTES_PER_SAMPLE: int = 8 * sum(width for _, width, _, _ in SIGNALS)
AIR_LABELS: Tuple[str, ...] = ("airspeed", "alpha", "beta")
WIND_LABELS: Tuple[str, ...] = ("n", "e", "d")
#: Per-run counters (integers): accepted steps and, per actuator channel, the steps that
#: started at a position / rate limit.
COUNT_NAMES: Tuple[str, ...] = ("steps", "position_limited_steps", "rate_limited_steps")
#: The kinds of located state events (docs/model.md section 19), in the order of
#: :attr:`SimulationResult.event_counts`.
EVENT_KINDS: Tuple[str, ...] = tuple(_core.EVENT_KINDS)
#: Labels of the columns of each signal of width > 1 (:meth:`SimulationResult.columns`).
COLUMN_LABELS: Dict[str, Tuple[str, ...]] = {
    "x": STATE_LABELS, "y": RATE_LABELS, "x_ref": STATE_LABELS, "y_ref": RATE_LABELS, "z1": STATE_LABELS,
    "z2": STATE_LABELS, "theta_est": THETA_LABELS, "u": U_LABELS, "u_cmd": U_LABELS,
    "tau": tuple(f"tau{i + 1}" for i in range(6)), "actuators_cmd": ACTUATOR_LABELS, "actuators": ACTUATOR_LABELS,
    "wind": WIND_LABELS, "air": AIR_LABELS,
}
# Signals of the realism options (docs/model.md sections 10-11): the core always records them;
# arrays built by hand without them get the values of ideal actuators in still air (in this order).
_DEFAULTS: Dict[str, Callable[["SimulationResult"], np.ndarray]] = {
    "u_cmd": lambda r: r.u,
    "actuators": lambda r: _core.actuators(np.ascontiguousarray(r.u)),
    "actuators_cmd": lambda r: r.actuators,
    "wind": lambda r: np.zeros((r.t.shape[0], 3)),
    "air": lambda r: _air_data(r.y),
}


class SimulationResult:
    """Recorded signals of one run (see the module documentation for the arrays)."""

    state_labels = STATE_LABELS
    rate_labels = RATE_LABELS
    theta_labels = THETA_LABELS
    u_labels = U_LABELS
    actuator_labels = ACTUATOR_LABELS

    # The recorded signals: one attribute per entry of SIGNALS, set in __init__ (declared here
    # for type checkers; a test checks that they are the table's names).
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    x_ref: np.ndarray
    y_ref: np.ndarray
    z1: np.ndarray
    z2: np.ndarray
    theta_est: np.ndarray
    u: np.ndarray
    u_cmd: np.ndarray
    tau: np.ndarray
    actuators_cmd: np.ndarray
    actuators: np.ndarray
    wind: np.ndarray
    air: np.ndarray

    def __init__(self, arrays: Dict[str, np.ndarray], scenario: Optional[Scenario], dt_s: float, record_every: int,
                 wall_time_s: float = float("nan"), status: str = "ok", t_final_s: Optional[float] = None,
                 name: Optional[str] = None, *, integrator: Optional[str] = None,
                 step_stats: Optional[Dict[str, int]] = None, step_t: Optional[np.ndarray] = None,
                 step_h: Optional[np.ndarray] = None, error: Optional[BaseException] = None):
        for signal in ARRAY_NAMES:
            if signal in arrays:
                setattr(self, signal, arrays[signal])
            elif signal not in _DEFAULTS:
                raise KeyError(signal)
        for signal, default in _DEFAULTS.items():
            if signal not in arrays:
                setattr(self, signal, default(self))
        #: Accepted steps; per channel the steps that started at a position / rate limit.
        self.steps = int(arrays.get("steps", 0))
        self.position_limited_steps = np.asarray(arrays.get("position_limited_steps", np.zeros(6)), dtype=np.int64)
        self.rate_limited_steps = np.asarray(arrays.get("rate_limited_steps", np.zeros(6)), dtype=np.int64)
        #: The actuator switches located, per kind of :data:`EVENT_KINDS` (zero without physical
        #: actuators, or for a file written before events were counted).
        self.event_counts = np.asarray(arrays.get("event_counts", np.zeros(len(EVENT_KINDS))), dtype=np.int64)
        #: The scenario that was run; None for a result read from a file without one.
        self.scenario = scenario
        #: The requested horizon (s), if known; ``t[-1]`` is the last recorded sample.
        self.t_final_s = None if t_final_s is None else float(t_final_s)
        self._name = name
        self.dt_s = float(dt_s)
        self.record_every = int(record_every)
        self.wall_time_s = float(wall_time_s)
        #: "ok", or the message of the error that stopped the run early.
        self.status = status
        #: The exception that stopped the run early, else None.
        self.error: Optional[BaseException] = error
        #: Which integrator ran: ``"rk4"`` or ``"adaptive"`` (None: not known, e.g. read from a file).
        self.integrator: Optional[str] = integrator
        #: Step counters ``{"accepted", "rejected", "rhs_evals"}`` of the run (None: not known).
        self.step_stats: Optional[Dict[str, int]] = None if step_stats is None else dict(step_stats)
        #: End time and size (s) of every accepted step, kept on request
        #: (``Adaptive(keep_steps=True)``); empty otherwise.
        self.step_t: np.ndarray = np.zeros(0) if step_t is None else np.asarray(step_t, dtype=np.float64)
        self.step_h: np.ndarray = np.zeros(0) if step_h is None else np.asarray(step_h, dtype=np.float64)

    # ------------------------------------------------------------------ derived signals
    @property
    def success(self) -> bool:
        return self.status == "ok"

    @property
    def n(self) -> int:
        return int(self.t.shape[0])

    @property
    def name(self) -> str:
        """The scenario's name (also kept for a result read from a file)."""
        if self.scenario is not None:
            return self.scenario.name
        return self._name if self._name is not None else "unknown"

    def _scenario(self, what: str) -> Scenario:
        if self.scenario is None:
            raise ValueError(f"{what} needs the scenario, which this result does not have (read from a file "
                             "without it): pass it, SimulationResult.from_npz(path, scenario=...)")
        return self.scenario

    @property
    def theta_true(self) -> np.ndarray:
        """True parameter vector of the plant (8,)."""
        return np.asarray(self._scenario("theta_true").plant.theta())

    @property
    def airspeed_m_s(self) -> np.ndarray:
        """Airspeed |v_r| (n,), m/s."""
        return self.air[:, 0]

    @property
    def alpha_rad(self) -> np.ndarray:
        """Angle of attack atan2(w_r, u_r) (n,), rad."""
        return self.air[:, 1]

    @property
    def beta_rad(self) -> np.ndarray:
        """Sideslip (n,), rad."""
        return self.air[:, 2]

    @property
    def events(self) -> Dict[str, int]:
        """The actuator switches the integrator located (docs/model.md section 19), per kind:
        ``position_entered``, ``position_left``, ``rate_entered``, ``rate_left``,
        ``weight_saturated``, ``weight_linear``, ``branch_flip``, ``freeze_on``, ``freeze_off``."""
        return {k: int(c) for k, c in zip(EVENT_KINDS, self.event_counts)}

    @property
    def position_limited_fraction(self) -> np.ndarray:
        """Per actuator channel, the fraction of accepted steps that started with the command
        clipped by a position limit (6,); zero without physical actuators."""
        return self.position_limited_steps / max(self.steps, 1)

    @property
    def rate_limited_fraction(self) -> np.ndarray:
        """Per actuator channel, the fraction of accepted steps that started with the lag's
        rate clipped (6,)."""
        return self.rate_limited_steps / max(self.steps, 1)

    def energy(self, t_end_s: float = 10.0, signal: str = "u") -> float:
        """Control energy ``E = int_0^T |s(t)|^2 dt`` of ``signal`` (``"u"``: actuator vector,
        ``"tau"``: raw controller output) by the trapezoidal rule over the recorded samples,
        with linear interpolation at ``t_end_s``. Its accuracy is that of the recording
        cadence: record densely (small ``record_every``) for an accurate figure."""
        if signal not in ("u", "tau"):
            raise ValueError(f"invalid signal = {signal!r}: must be 'u' or 'tau'")
        t_end_s = float(t_end_s)
        if not (t_end_s >= 0.0) or t_end_s > self.t[-1] + 1e-12:
            raise ValueError(f"invalid t_end_s = {t_end_s}: must lie in [0, {self.t[-1]}] (the recorded span)")
        s = self.u if signal == "u" else self.tau
        p = np.einsum("ij,ij->i", s, s)
        k = int(np.searchsorted(self.t, t_end_s, side="right"))
        t = self.t[:k]
        p_k = p[:k]
        if t[-1] < t_end_s:
            p_end = np.interp(t_end_s, self.t, p)
            t = np.append(t, t_end_s)
            p_k = np.append(p_k, p_end)
        return float(np.sum(0.5 * (p_k[1:] + p_k[:-1]) * np.diff(t)))

    @property
    def sliding(self) -> Optional[np.ndarray]:
        """Sliding variable ``s = z2 + lambda z1`` (n, 6) of the certainty-equivalence
        controller (:class:`~stratotrack.CEGains`; rad/s and m/s, x coordinates); ``None`` for
        the other controllers."""
        c = None if self.scenario is None else self.scenario.controller
        if not isinstance(c, CEGains):
            return None
        return self.z2 + c.lambda_per_s * self.z1

    # ------------------------------------------------------------------ export
    def to_dict(self) -> Dict[str, Any]:
        """The recorded arrays and the per-run counters."""
        return {name: getattr(self, name) for name in ARRAY_NAMES + COUNT_NAMES + ("event_counts",)}

    def columns(self) -> Dict[str, np.ndarray]:
        """Flat, labelled columns (``x.phi``, ``z1.x_n``, ``theta_est.I_x``, ...)."""
        cols: Dict[str, np.ndarray] = {"t": self.t}
        groups = [(name, COLUMN_LABELS[name]) for name in ARRAY_NAMES if name != "t"]
        for name, labels in groups:
            arr = getattr(self, name)
            for j, lab in enumerate(labels):
                cols[f"{name}.{lab}"] = arr[:, j]
        return cols

    def to_dataframe(self):
        """A pandas DataFrame indexed by ``t`` with one labelled column per signal (needs
        pandas: ``pip install "stratotrack[pandas]"``)."""
        pd = require("pandas", extra="pandas", feature="to_dataframe()")

        cols = self.columns()
        t = cols.pop("t")
        return pd.DataFrame(cols, index=pd.Index(t, name="t"))

    def to_csv(self, path) -> None:
        """Write every column (full float precision) to a CSV file."""
        cols = self.columns()
        names = list(cols)
        data = np.column_stack([cols[n] for n in names])
        np.savetxt(path, data, delimiter=",", header=",".join(names), comments="", fmt="%.17g")

    def to_npz(self, path) -> None:
        """Write the arrays and the run settings to a ``.npz`` archive (see :meth:`from_npz`)
        at exactly ``path`` (a path or a binary file object): unlike ``numpy.savez``, no
        ``.npz`` is appended, so ``from_npz(path)`` reads what ``to_npz(path)`` wrote whatever
        the name. The scenario itself is not stored, only its name."""
        entries: Dict[str, Any] = dict(self.to_dict(), dt_s=self.dt_s, record_every=self.record_every, status=self.status,
                                       name=self.name, t_final_s=np.nan if self.t_final_s is None else self.t_final_s)
        if isinstance(path, (str, bytes, os.PathLike)):
            with open(path, "wb") as fh:
                np.savez(fh, **entries)
        else:
            np.savez(path, **entries)

    @classmethod
    def from_npz(cls, path, scenario: Optional[Scenario] = None) -> "SimulationResult":
        """Read a file written by :meth:`to_npz`, checking every array (name, dtype, shape,
        length, finiteness) on load; a file that is missing something, truncated, corrupted
        or not such a file raises a ``ConfigurationError`` (``param = "path"``) naming the
        file and the array. The file holds no scenario: ``scenario`` is attached as given
        (``None``: the result has no scenario; ``theta_true`` then needs one)."""
        if scenario is not None and not isinstance(scenario, Scenario):
            raise _err("scenario", scenario, "must be a stratotrack.Scenario or None")
        where = os.fspath(path) if isinstance(path, (str, bytes, os.PathLike)) else repr(path)

        def bad(reason: str) -> Exception:
            return _err("path", where, f"not a stratotrack result file: {reason}")

        try:
            f = np.load(path, allow_pickle=False)
        except FileNotFoundError:
            raise
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as e:
            raise bad(f"cannot be read as .npz ({type(e).__name__}: {e})") from None
        if not isinstance(f, np.lib.npyio.NpzFile):
            raise bad("holds a single array, not an .npz archive")
        with f:
            missing = [k for k in _REQUIRED_ENTRIES if k not in f.files]
            if missing:  # every one named (not "truncated or corrupted")
                kind = "entry" if missing[0] in _SCALAR_ENTRIES else "array"
                more = f", and {len(missing) - 1} more: {', '.join(missing[1:])}" if len(missing) > 1 else ""
                holds = f" (the file holds {sorted(f.files)[:12]})" if len(missing) == len(_REQUIRED_ENTRIES) else ""
                raise bad(f"{kind} {missing[0]!r} is missing{more}{holds}")
            try:
                arrays: Dict[str, Any] = {name: _load_array(f, name, bad) for name in ARRAY_NAMES}
                arrays["steps"] = int(_load_scalar(f, "steps", "i", bad))
                for cname in COUNT_NAMES[1:]:
                    if cname not in f.files:
                        raise bad(f"array {cname!r} is missing")
                    c = f[cname]
                    if c.shape != (6,) or c.dtype.kind not in "iu" or (c < 0).any():
                        raise bad(f"array {cname!r} must hold 6 non-negative integers")
                    arrays[cname] = c
                if "event_counts" in f.files:  # optional: files written before events were counted
                    c = f["event_counts"]
                    if c.shape != (len(EVENT_KINDS),) or c.dtype.kind not in "iu" or (c < 0).any():
                        raise bad(f"array 'event_counts' must hold {len(EVENT_KINDS)} non-negative integers")
                    arrays["event_counts"] = c
                dt_s = float(_load_scalar(f, "dt_s", "f", bad))
                record_every = int(_load_scalar(f, "record_every", "i", bad))
                status = str(_load_scalar(f, "status", "U", bad))
                name = str(_load_scalar(f, "name", "U", bad)) if "name" in f.files else None
                t_final = float(_load_scalar(f, "t_final_s", "f", bad)) if "t_final_s" in f.files else float("nan")
            except ConfigurationError:
                raise
            except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as e:
                raise bad(f"truncated or corrupted ({type(e).__name__}: {e})") from None
        n = arrays["t"].shape[0]
        for arr_name in ARRAY_NAMES:
            a = arrays[arr_name]
            w = ARRAY_WIDTHS[arr_name]
            want = (n,) if w == 0 else (n, w)
            if a.shape != want:
                raise bad(f"array {arr_name!r} has shape {a.shape}, expected {want} (n = len(t) = {n})")
            if not np.isfinite(a).all():
                raise bad(f"array {arr_name!r} holds NaN or infinite values")
        t = arrays["t"]
        if n and (t[0] != 0.0 or not np.all(np.diff(t) > 0)):
            raise bad("array 't' must start at 0 and increase")
        if not (dt_s > 0.0 and np.isfinite(dt_s)) or record_every < 1:
            raise bad(f"dt_s = {dt_s!r} and record_every = {record_every!r} must be positive")
        return cls(arrays, scenario, dt_s, record_every, status=status,
                   t_final_s=t_final if np.isfinite(t_final) else None, name=name)

    # ------------------------------------------------------------------ display
    def plot(self, **kwargs):
        """Overview figure (path, errors, estimates); see :mod:`stratotrack.plot.figures`."""
        return plot_overview(self, **kwargs)

    def thinned(self, max_points: int) -> "SimulationResult":
        """The run seen through every k-th sample (and the last), at most about ``max_points``
        samples (for drawing); this result when it has no more."""
        if self.n <= max_points:
            return self
        k = -(-self.n // max_points)
        idx = np.arange(0, self.n, k)
        if idx[-1] != self.n - 1:
            idx = np.append(idx, self.n - 1)
        arrays: Dict[str, Any] = {name: getattr(self, name)[idx] for name in ARRAY_NAMES}
        arrays.update({name: getattr(self, name) for name in COUNT_NAMES + ("event_counts",)})
        return SimulationResult(arrays, self.scenario, self.dt_s, self.record_every * k, self.wall_time_s, self.status,
                                t_final_s=self.t_final_s, name=self.name)

    def summary(self) -> Dict[str, Any]:
        """Status and final errors. ``t_end_s`` is the last recorded sample; the ``final_*``
        errors are taken there (a run that went to the end recorded its final state at
        ``t_final_s``, whatever ``record_every``). When a run stopped before its first sample
        after t = 0, there is no final state: they are NaN and ``note`` says why."""
        out: Dict[str, Any] = {
            "scenario": self.name,
            "status": self.status,
            "t_end_s": float(self.t[-1]) if self.n else 0.0,
            "t_final_s": self.t_final_s,
            "final_attitude_error_rad": float(np.max(np.abs(self.z1[-1, :3]))) if self.n else float("nan"),
            "final_position_error_m": float(np.linalg.norm(self.z1[-1, 3:])) if self.n else float("nan"),
        }
        simulated = self.t_final_s if self.success else getattr(self.error, "t_s", None)
        if self.n == 1 and simulated is not None and simulated > 0.0:
            out["final_attitude_error_rad"] = out["final_position_error_m"] = float("nan")
            out["note"] = (f"only the t = 0 sample was recorded (record_every = {self.record_every} steps of "
                           f"{self.dt_s:g} s, the run stopped at {simulated:g} s, before its next sample): no "
                           "final state; record more often")
        elif self.n == 0:
            out["note"] = "nothing was recorded"
        return out

    def __repr__(self) -> str:
        span = f"t = 0 .. {self.t[-1]:g} s" if self.n else "empty"
        return f"<SimulationResult {self.name!r}: {self.n} samples, {span}, dt = {self.dt_s:g} s, status: {self.status}>"

    def __eq__(self, other) -> bool:
        if not isinstance(other, SimulationResult):
            return NotImplemented
        return all(np.array_equal(getattr(self, n), getattr(other, n)) for n in ARRAY_NAMES + COUNT_NAMES + ("event_counts",)) and \
            self.dt_s == other.dt_s and self.record_every == other.record_every

    __hash__ = None  # type: ignore[assignment]


def _air_data(y: np.ndarray) -> np.ndarray:
    """Airspeed, angle of attack and sideslip (n, 3) of body velocities ``y`` in still air."""
    u, v, w = y[:, 3], y[:, 4], y[:, 5]
    alpha = np.arctan2(w, u)
    return np.column_stack([np.sqrt(u * u + v * v + w * w), alpha, np.arctan2(v * np.cos(alpha), u)])


#: The entries :meth:`SimulationResult.from_npz` needs (``name`` and ``t_final_s`` are optional).
_SCALAR_ENTRIES = ("steps", "dt_s", "record_every", "status")
_REQUIRED_ENTRIES = tuple(ARRAY_NAMES) + ("steps",) + tuple(COUNT_NAMES[1:]) + ("dt_s", "record_every", "status")


def _load_array(f: Any, name: str, bad: Any) -> np.ndarray:
    """Array ``name`` of an open .npz file, float64, or the error naming it."""
    if name not in f.files:
        raise bad(f"array {name!r} is missing (holds {sorted(f.files)[:12]})")
    a = f[name]
    if a.dtype.kind not in "fiu":
        raise bad(f"array {name!r} has dtype {a.dtype}, expected float64")
    return np.ascontiguousarray(a, dtype=np.float64)


def _load_scalar(f: Any, name: str, kinds: str, bad: Any) -> Any:
    """Scalar entry ``name`` of an open .npz file (numpy dtype kind in ``kinds``)."""
    if name not in f.files:
        raise bad(f"entry {name!r} is missing")
    a = f[name]
    ok = a.dtype.kind in kinds or (kinds == "f" and a.dtype.kind in "iu")
    if a.shape != () or not ok:
        raise bad(f"entry {name!r} must be a scalar of kind {kinds!r}, got shape {a.shape} dtype {a.dtype}")
    return a[()]
