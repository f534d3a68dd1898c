"""The observation of :class:`~stratotrack.gym.AirshipTrackingEnv` from a measurement:
``[z1, z2, y, gamma]`` (21 numbers; docs/model.md section 5) with ``z1 = x - x_c`` (rad, m),
``z2 = R y - xdot_c`` (rad/s, m/s; ``xdot_c = R_c y_c``), ``y = [p, q, r, u, v, w]`` (rad/s, m/s) and the attitude
``gamma = [phi, theta, psi]`` (rad; a law in the body frame needs it to rotate the errors), and
the two error norms of the reward: ``|z1[3:6]|`` (m) and ``max |z1[0:3]|`` (rad)."""

from __future__ import annotations

import math
from typing import Tuple

import numpy as np

__all__ = ["observe", "xdot"]


def xdot(gamma, y) -> np.ndarray:
    """``R(gamma) y = [R_gamma omega; R_g v]`` (docs/model.md section 2), without 6 x 6 products."""
    return np.array(_xdot(list(gamma), list(y)))


def _xdot(gamma, y):
    phi, theta, psi = gamma
    p, q, r, u, v, w = y
    sphi, cphi, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    t = sth / cth
    return (
        p + sphi * t * q + cphi * t * r,
        cphi * q - sphi * r,
        (sphi * q + cphi * r) / cth,
        cth * cpsi * u + (sth * cpsi * sphi - spsi * cphi) * v + (sth * cpsi * cphi + spsi * sphi) * w,
        cth * spsi * u + (sth * spsi * sphi + cpsi * cphi) * v + (sth * spsi * cphi - cpsi * sphi) * w,
        -sth * u + cth * sphi * v + cth * cphi * w,
    )


def observe(m) -> Tuple[np.ndarray, float, float]:
    """``(observation, position error m, attitude error rad)`` of the measurement ``m``
    (``xdot_c = desired_xdot``)."""
    gamma = m.attitude_rad.tolist()
    y = m.rates_rad_s.tolist() + m.velocity_m_s.tolist()
    obs = np.empty(21)
    obs[0:3] = gamma
    obs[3:6] = m.position_m
    obs[0:6] -= m.desired_x
    obs[6:12] = _xdot(gamma, y)
    obs[6:12] -= m.desired_xdot
    obs[12:18] = y
    obs[18:21] = gamma
    e = obs[0:6].tolist()
    return obs, math.sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]), max(abs(e[0]), abs(e[1]), abs(e[2]))
