"""A Python port of the built-in PID (docs/model.md section 7; ``rust/control/pid.rs``), as a
sampled controller of the :class:`~stratotrack.Controller` protocol.

At every sample ``t_k`` (period ``Ts = scenario.sample_period_s``), with ``x = [attitude,
position]`` and ``y = [rates, ground-relative body velocity]`` of the measurement and the
desired ``x_c``, ``xdot_c = R_c y_c``, ``xddot_c`` (section 4)::

    z1 = x - x_c,   z2 = R y - xdot_c                         (section 5)
    u_pid = -K_p z1 - K_i I_k - K_d z2,    I_{k+1} = I_k + Ts z1     (I_0 = 0)

which is the built-in PID's discrete form: its integral state ``int z1 dt`` integrated over
the period with the sampled ``z1`` held. The command by ``mode`` (the built-in's modes):

* ``"actuator"``: ``output = "u"``, ``u = u_pid``;
* ``"force"``: ``output = "tau"``, body wrench ``R^T u_pid``;
* ``"acceleration"`` (default): ``output = "tau"``, computed torque with the nominal
  parameters ``theta_nom = scenario.theta_hat0``: body wrench ``R^T tau``,
  ``tau = P^T (M_nom (P u_pid - w) - T(gamma, y) theta_nom)``.
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from ..config.controllers import PidGains
from .kinematics import computed_torque, mass_matrix_of_theta
from .tracking import TrackingErrors, tracking_errors

__all__ = ["PID"]

_OUTPUT = {"actuator": "u", "force": "tau", "acceleration": "tau"}


class PID:
    """The built-in PID in Python (see the module documentation). ``gains``: a
    :class:`~stratotrack.PidGains` (default the paper's, acceleration mode). The integral
    ``integral`` (rad s, m s) is the controller's state, cleared by :meth:`reset`."""

    def __init__(self, gains: Optional[PidGains] = None):
        self.gains = PidGains() if gains is None else gains
        if not isinstance(self.gains, PidGains):
            raise TypeError("gains must be a stratotrack.PidGains")
        self.output = _OUTPUT[self.gains.mode]
        self._k_p = np.asarray(self.gains.k_p, dtype=float)
        self._k_i = np.asarray(self.gains.k_i, dtype=float)
        self._k_d = np.asarray(self.gains.k_d, dtype=float)
        self.integral = np.zeros(6)
        self._ts = 0.0
        self._scenario: Any = None

    def reset(self, scenario, t0_s: float) -> None:
        """Clear the integral; take the sample period, ``theta_hat0`` and the plant's ``g``
        (for ``T``) from ``scenario``."""
        self.integral = np.zeros(6)
        self._ts = float(scenario.sample_period_s)
        self._scenario = scenario
        self._theta_nom = np.asarray(scenario.theta_hat0, dtype=float)
        self._m_nom = mass_matrix_of_theta(self._theta_nom)

    def u_pid(self, e: TrackingErrors) -> np.ndarray:
        """``-K_p z1 - K_i I - K_d z2`` (the built-in's sum order)."""
        return -(self._k_p * e.z1 + self._k_i * self.integral + self._k_d * e.z2)

    def update(self, t_s: float, measurement) -> np.ndarray:
        e = tracking_errors(measurement)
        u = self.u_pid(e)
        self.integral = self.integral + self._ts * e.z1
        if self.gains.mode == "actuator":
            return u
        if self.gains.mode == "force":
            return e.frame.r_tr_times(u)
        from ..model import coriolis_gravity

        _, t_mat = coriolis_gravity(self._scenario.plant, e.gamma, e.y, munk=self._scenario.munk, matrix=True)
        tau = computed_torque(e.frame, e.y, e.xddot_c, self._m_nom, t_mat @ self._theta_nom, u)
        return e.frame.r_tr_times(tau)

    def __repr__(self) -> str:
        return f"stratotrack.controllers.PID({self.gains!r})"
