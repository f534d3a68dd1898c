"""The tracking errors of a measurement (docs/model.md sections 4-5), for Python control laws.

From a :class:`~stratotrack.Measurement`: ``x = [attitude_rad, position_m]``,
``y = [rates_rad_s, velocity_m_s]`` (ground-relative body velocity) and the desired
``x_c = desired_x``, ``xdot_c = desired_xdot`` (``= R_c y_c``), ``xddot_c = desired_xddot``
(section 4): ``z1 = x - x_c`` (rad, m) and ``z2 = R y - xdot_c`` (rad/s, m/s).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .kinematics import Frame

__all__ = ["TrackingErrors", "tracking_errors"]


class TrackingErrors(NamedTuple):
    """``gamma`` (3), ``y`` (6), ``z1``, ``z2``, ``xdot_c``, ``xddot_c`` (6 each) and the
    :class:`~stratotrack.controllers.kinematics.Frame` of the attitude."""

    gamma: np.ndarray
    y: np.ndarray
    z1: np.ndarray
    z2: np.ndarray
    xdot_c: np.ndarray
    xddot_c: np.ndarray
    frame: Frame


def tracking_errors(m) -> TrackingErrors:
    """The errors of section 5 at the measurement ``m`` (a :class:`~stratotrack.Measurement`)."""
    gamma = m.attitude_rad
    x = np.concatenate((gamma, m.position_m))
    y = np.concatenate((m.rates_rad_s, m.velocity_m_s))
    frame = Frame(gamma)
    return TrackingErrors(gamma, y, x - m.desired_x, frame.r_times(y) - m.desired_xdot, m.desired_xdot,
                          m.desired_xddot, frame)
