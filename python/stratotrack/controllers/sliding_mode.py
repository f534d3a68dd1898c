"""A sliding-mode tracking law with a boundary layer, as a sampled Python controller (an
example of the :class:`~stratotrack.Controller` protocol).

With the tracking errors of docs/model.md section 5 (``z1 = x - x_c``, ``z2 = R y - xdot_c``)
and the sliding variable ``s = z2 + lambda z1`` (rad/s, m/s), the law asks for the error
acceleration ::

    a = -lambda z2 - k_s s - eta sat(s / phi)          (sat: clip to [-1, 1], per axis)

and realises it by computed torque on the nominal model (``theta_nom = scenario.theta_hat0``,
as the built-in PID's acceleration mode): ``tau = P^T (M_nom (P a - w) - T theta_nom)``, body
wrench ``R^T tau`` (``output = "tau"``). On the nominal model, ``sdot = -k_s s - eta sat(s /
phi)``: ``s`` decays at ``k_s`` (1/s), and outside the boundary layer ``|s_i| > phi_i`` at
least at the rate ``eta`` (rad/s^2, m/s^2) more, which makes the law robust to a model error
bounded by ``eta``. Gains are per axis (attitude block first) or one number for all.
Stateless: ``reset`` only reads the scenario.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .kinematics import computed_torque, mass_matrix_of_theta
from .tracking import tracking_errors

__all__ = ["SlidingMode"]


def _gain(name: str, v: Any, strict: bool) -> np.ndarray:
    a = np.broadcast_to(np.asarray(v, dtype=float), (6,)).copy()
    if not np.all(np.isfinite(a)) or np.any(a <= 0.0 if strict else a < 0.0):
        raise ValueError(f"invalid {name} = {v!r}: must be finite and {'> 0' if strict else '>= 0'}")
    return a


class SlidingMode:
    """``lambda_per_s`` (1/s, > 0), ``k_s_per_s`` (1/s, >= 0), ``eta`` (rad/s^2 and m/s^2,
    >= 0) and ``phi`` (the boundary layer of ``s``, rad/s and m/s, > 0): see the module
    documentation."""

    output = "tau"

    def __init__(self, lambda_per_s: Any = 0.5, k_s_per_s: Any = 0.5, eta: Any = 0.0, phi: Any = 1.0):
        self.lambda_per_s = _gain("lambda_per_s", lambda_per_s, True)
        self.k_s_per_s = _gain("k_s_per_s", k_s_per_s, False)
        self.eta = _gain("eta", eta, False)
        self.phi = _gain("phi", phi, True)
        self._scenario: Any = None

    def reset(self, scenario, t0_s: float) -> None:
        self._scenario = scenario
        self._theta_nom = np.asarray(scenario.theta_hat0, dtype=float)
        self._m_nom = mass_matrix_of_theta(self._theta_nom)

    def update(self, t_s: float, measurement) -> np.ndarray:
        from ..model import coriolis_gravity

        e = tracking_errors(measurement)
        s = e.z2 + self.lambda_per_s * e.z1
        a = -self.lambda_per_s * e.z2 - self.k_s_per_s * s - self.eta * np.clip(s / self.phi, -1.0, 1.0)
        _, t_mat = coriolis_gravity(self._scenario.plant, e.gamma, e.y, munk=self._scenario.munk, matrix=True)
        tau = computed_torque(e.frame, e.y, e.xddot_c, self._m_nom, t_mat @ self._theta_nom, a)
        return e.frame.r_tr_times(tau)
