"""The tracking errors of a measurement (docs/model.md sections 4-5), for Python control laws.

From a :class:`~stratotrack.Measurement`: ``x = [attitude_rad, position_m]``,
``y = [rates_rad_s, velocity_m_s]`` (ground-relative body velocity), the desired
``x_c = desired_x``, ``y_c = desired_y`` and ``ydot_c`` (section 4). Then
``xdot_c = R_c y_c``, ``xddot_c = Rdot_c y_c + R_c ydot_c`` (``R_c = R(gamma_c)``, ``Rdot_c``
along the reference), ``z1 = x - x_c`` (rad, m) and ``z2 = R y - xdot_c`` (rad/s, m/s).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .kinematics import r_matrix, rdot_times

__all__ = ["TrackingErrors", "tracking_errors"]


class TrackingErrors(NamedTuple):
    """``gamma`` (3), ``y`` (6), ``z1``, ``z2``, ``xdot_c``, ``xddot_c`` (6 each)."""

    gamma: np.ndarray
    y: np.ndarray
    z1: np.ndarray
    z2: np.ndarray
    xdot_c: np.ndarray
    xddot_c: np.ndarray


def _desired_ydot(m) -> np.ndarray:
    for name in ("desired_ydot", "desired_y_dot", "desired_ydot_c"):
        v = getattr(m, name, None)
        if v is not None:
            return np.asarray(v, dtype=float)
    raise AttributeError("the measurement has no desired_ydot (the derivative of the desired body velocity)")


def tracking_errors(m) -> TrackingErrors:
    """The errors of section 5 at the measurement ``m``."""
    gamma = np.asarray(m.attitude_rad, dtype=float)
    x = np.concatenate((gamma, np.asarray(m.position_m, dtype=float)))
    y = np.concatenate((np.asarray(m.rates_rad_s, dtype=float), np.asarray(m.velocity_m_s, dtype=float)))
    x_c = np.asarray(m.desired_x, dtype=float)
    y_c = np.asarray(m.desired_y, dtype=float)
    r_c = r_matrix(x_c[:3])
    xdot_c = r_c @ y_c
    xddot_c = rdot_times(x_c[:3], y_c, y_c) + r_c @ _desired_ydot(m)
    return TrackingErrors(gamma, y, x - x_c, r_matrix(gamma) @ y - xdot_c, xdot_c, xddot_c)
