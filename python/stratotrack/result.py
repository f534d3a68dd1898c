"""The result of a run, in the spirit of scipy's ``OdeResult`` and python-control's
``TimeResponseData``: time-major numpy arrays with labels, export to pandas / CSV / NPZ, and
``plot()``.

Arrays (n samples, t starting at 0 s):

* ``t`` (n,) s; ``x``, ``x_ref`` (n, 6) ``[phi, theta, psi (rad), x_n, y_e, z_d (m)]``;
  ``y``, ``y_ref`` (n, 6) ``[p, q, r (rad/s), u, v, w (m/s)]``;
* ``z1 = x - x_ref`` and ``z2 = R y - R_c y_c`` (n, 6) tracking errors (spec section 5);
* ``theta_est`` (n, 8) thetahat + kappa (the certainty-equivalence controller: thetahat; the PID
  holds the nominal thetahat(0)); ``sliding`` (n, 6) ``s = z2 + lambda z1`` of the
  certainty-equivalence controller (``None`` for the others);
* ``u`` (n, 6) actuator vector; ``tau`` (n, 6) raw controller output (adaptive: tau in the
  error coordinates; PID: u_pid); ``actuators`` (n, 6) thrusts F_1, F_2 (N), vectoring angles
  mu_1, mu_2 (rad), rudder and elevator deflections (Remark 3).
"""

from __future__ import annotations

from typing import Any, Dict, Optional, Tuple

import numpy as np

from . import _core
from .scenario import THETA_LABELS, Scenario

__all__ = ["SimulationResult", "STATE_LABELS", "RATE_LABELS", "U_LABELS", "ACTUATOR_LABELS"]

STATE_LABELS: Tuple[str, ...] = ("phi", "theta", "psi", "x_n", "y_e", "z_d")
RATE_LABELS: Tuple[str, ...] = ("p", "q", "r", "u", "v", "w")
STATE_UNITS: Tuple[str, ...] = ("rad", "rad", "rad", "m", "m", "m")
RATE_UNITS: Tuple[str, ...] = ("rad/s", "rad/s", "rad/s", "m/s", "m/s", "m/s")
U_LABELS: Tuple[str, ...] = ("u1", "u2", "u3", "u4", "u5", "u6")
ACTUATOR_LABELS: Tuple[str, ...] = ("F_1", "F_2", "mu_1", "mu_2", "delta_R", "delta_E")
ACTUATOR_UNITS: Tuple[str, ...] = ("N", "N", "rad", "rad", "-", "-")
ARRAY_NAMES: Tuple[str, ...] = ("t", "x", "y", "x_ref", "y_ref", "z1", "z2", "theta_est", "u", "tau")


class SimulationResult:
    """Recorded signals of one run (see the module documentation for the arrays)."""

    state_labels = STATE_LABELS
    rate_labels = RATE_LABELS
    theta_labels = THETA_LABELS
    u_labels = U_LABELS
    actuator_labels = ACTUATOR_LABELS

    def __init__(self, arrays: Dict[str, np.ndarray], scenario: Scenario, dt_s: float, record_every: int,
                 wall_time_s: float = float("nan"), status: str = "ok"):
        self.t = arrays["t"]
        self.x = arrays["x"]
        self.y = arrays["y"]
        self.x_ref = arrays["x_ref"]
        self.y_ref = arrays["y_ref"]
        self.z1 = arrays["z1"]
        self.z2 = arrays["z2"]
        self.theta_est = arrays["theta_est"]
        self.u = arrays["u"]
        self.tau = arrays["tau"] if "tau" in arrays else arrays["raw"]
        self.scenario = scenario
        self.dt_s = float(dt_s)
        self.record_every = int(record_every)
        self.wall_time_s = float(wall_time_s)
        #: "ok", or the message of the error that stopped the run early.
        self.status = status
        #: The exception that stopped the run early (batch runs), else None.
        self.error = None

    # ------------------------------------------------------------------ derived signals
    @property
    def success(self) -> bool:
        return self.status == "ok"

    @property
    def n(self) -> int:
        return int(self.t.shape[0])

    @property
    def theta_true(self) -> np.ndarray:
        """True parameter vector of the plant (8,)."""
        return np.asarray(self.scenario.plant.theta())

    @property
    def actuators(self) -> np.ndarray:
        """Remark 3 actuator outputs (n, 6): F_1, F_2 (N), mu_1, mu_2 (rad), delta_R, delta_E."""
        return _core.actuators(np.ascontiguousarray(self.u))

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
        from .scenario import CEGains

        c = self.scenario.controller
        if not isinstance(c, CEGains):
            return None
        return self.z2 + c.lambda_per_s * self.z1

    # ------------------------------------------------------------------ export
    def to_dict(self) -> Dict[str, np.ndarray]:
        return {name: getattr(self, name) for name in ARRAY_NAMES}

    def columns(self) -> Dict[str, np.ndarray]:
        """Flat, labelled columns (``x.phi``, ``z1.x_n``, ``theta_est.I_x``, ...)."""
        cols: Dict[str, np.ndarray] = {"t": self.t}
        groups = (
            ("x", STATE_LABELS), ("y", RATE_LABELS), ("x_ref", STATE_LABELS), ("y_ref", RATE_LABELS),
            ("z1", STATE_LABELS), ("z2", STATE_LABELS), ("theta_est", THETA_LABELS), ("u", U_LABELS),
            ("tau", tuple(f"tau{i + 1}" for i in range(6))),
        )
        for name, labels in groups:
            arr = getattr(self, name)
            for j, lab in enumerate(labels):
                cols[f"{name}.{lab}"] = arr[:, j]
        act = self.actuators
        for j, lab in enumerate(ACTUATOR_LABELS):
            cols[f"actuators.{lab}"] = act[:, j]
        return cols

    def to_dataframe(self):
        """A pandas DataFrame indexed by ``t`` with one labelled column per signal."""
        import pandas as pd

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
        """Write the arrays and the run settings to a ``.npz`` file (see :meth:`from_npz`)."""
        np.savez(path, **self.to_dict(), dt_s=self.dt_s, record_every=self.record_every, status=self.status)

    @classmethod
    def from_npz(cls, path, scenario: Optional[Scenario] = None) -> "SimulationResult":
        """Read a file written by :meth:`to_npz` (the scenario is not stored; pass it)."""
        from .scenario import paper_scenario

        with np.load(path) as f:
            arrays = {name: f[name] for name in ARRAY_NAMES}
            return cls(arrays, scenario or paper_scenario("A"), float(f["dt_s"]), int(f["record_every"]),
                       status=str(f["status"]))

    # ------------------------------------------------------------------ display
    def plot(self, **kwargs):
        """Overview figure (path, errors, estimates); see :mod:`stratotrack.plotting`."""
        from .plotting import plot_overview

        return plot_overview(self, **kwargs)

    def summary(self) -> Dict[str, Any]:
        return {
            "scenario": self.scenario.name,
            "status": self.status,
            "t_end_s": float(self.t[-1]) if self.n else 0.0,
            "final_attitude_error_rad": float(np.max(np.abs(self.z1[-1, :3]))) if self.n else float("nan"),
            "final_position_error_m": float(np.linalg.norm(self.z1[-1, 3:])) if self.n else float("nan"),
        }

    def __repr__(self) -> str:
        span = f"t = 0 .. {self.t[-1]:g} s" if self.n else "empty"
        return f"<SimulationResult {self.scenario.name!r}: {self.n} samples, {span}, dt = {self.dt_s:g} s, status: {self.status}>"

    def __eq__(self, other) -> bool:
        if not isinstance(other, SimulationResult):
            return NotImplemented
        return all(np.array_equal(getattr(self, n), getattr(other, n)) for n in ARRAY_NAMES) and \
            self.dt_s == other.dt_s and self.record_every == other.record_every

    __hash__ = None  # type: ignore[assignment]
