"""The observation of :class:`~stratotrack.gym.AirshipTrackingEnv` from a measurement:
``[z1, z2, y, gamma]`` (21 numbers; docs/model.md section 5) with ``z1 = x - x_c`` (rad, m),
``z2 = R y - R_c y_c`` (rad/s, m/s), ``y = [p, q, r, u, v, w]`` (rad/s, m/s) and the attitude
``gamma = [phi, theta, psi]`` (rad; a law in the body frame needs it to rotate the errors), and
the two error norms of the reward: ``|z1[3:6]|`` (m) and ``max |z1[0:3]|`` (rad)."""

from __future__ import annotations

import math
from typing import Tuple

import numpy as np

__all__ = ["observe", "xdot"]


def xdot(gamma, y) -> np.ndarray:
    """``R(gamma) y = [R_gamma omega; R_g v]`` (docs/model.md section 2), without 6 x 6 products."""
    phi, theta, psi = float(gamma[0]), float(gamma[1]), float(gamma[2])
    p, q, r, u, v, w = (float(c) for c in y)
    sphi, cphi, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    t = sth / cth
    return np.array([
        p + sphi * t * q + cphi * t * r,
        cphi * q - sphi * r,
        (sphi * q + cphi * r) / cth,
        cth * cpsi * u + (sth * cpsi * sphi - spsi * cphi) * v + (sth * cpsi * cphi + spsi * sphi) * w,
        cth * spsi * u + (sth * spsi * sphi + cpsi * cphi) * v + (sth * spsi * cphi - cpsi * sphi) * w,
        -sth * u + cth * sphi * v + cth * cphi * w,
    ])


def observe(m) -> Tuple[np.ndarray, float, float]:
    """``(observation, position error m, attitude error rad)`` of the measurement ``m``."""
    gamma = m.attitude_rad
    y = np.concatenate((m.rates_rad_s, m.velocity_m_s))
    x_c = np.asarray(m.desired_x, dtype=float)
    z1 = np.concatenate((gamma, m.position_m)) - x_c
    z2 = xdot(gamma, y) - xdot(x_c[:3], m.desired_y)
    obs = np.concatenate((z1, z2, y, gamma))
    return obs, math.sqrt(float(z1[3] ** 2 + z1[4] ** 2 + z1[5] ** 2)), float(np.max(np.abs(z1[:3])))
