"""Angles of the recorded actuators: the vectoring angles ``mu_1``, ``mu_2`` (columns 2 and 3
of ``res.actuators`` and ``res.actuators_cmd``).

Convention of the recorded arrays: the angle **as the actuator holds it**. With ideal
actuators that is the ``atan2`` of the input, in ``(-pi, pi]``; with physical actuators
(lags, rates, limits: docs/model.md section 10) it is the lag's state, which is continuous and
**unwrapped**: a vectoring servo that has turned twice around reads about 4 pi (19 or 52 rad on
a long circling run), because that is the state the lag and the rate limit act on. The arrays
are kept as recorded (bit-identical records); both views are one call away for any result:

* :func:`wrapped_actuators`: the angles wrapped into ``(-pi, pi]`` (:func:`wrap_angle`);
* :func:`unwrapped_actuators`: the angles continuous in time (no jump of 2 pi between samples).

The figures draw wrapped angles in degrees, the line broken where it wraps
(:func:`wrapped_degrees_for_plot`), never a vertical spike across the panel.
"""

from __future__ import annotations

import numpy as np

__all__ = ["VECTORING_COLUMNS", "wrap_angle", "wrapped_actuators", "unwrapped_actuators", "wrapped_degrees_for_plot"]

#: Columns of the actuator arrays that are angles on the circle (mu_1, mu_2).
VECTORING_COLUMNS = (2, 3)


def wrap_angle(a):
    """``a`` (rad, any shape) wrapped into ``(-pi, pi]``."""
    a = np.asarray(a, dtype=float)
    w = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def wrapped_actuators(actuators):
    """A copy of an ``(n, 6)`` actuator array (``res.actuators`` or ``res.actuators_cmd``) with
    the vectoring angles wrapped into ``(-pi, pi]``; the other channels unchanged."""
    out = np.array(actuators, dtype=float, copy=True)
    for j in VECTORING_COLUMNS:
        out[..., j] = wrap_angle(out[..., j])
    return out


def unwrapped_actuators(actuators):
    """A copy of an ``(n, 6)`` actuator array with the vectoring angles made continuous along
    the samples (``numpy.unwrap``: no step of more than pi between consecutive samples); the
    other channels unchanged. Unwrapped angles (physical actuators) stay as they are."""
    out = np.array(actuators, dtype=float, copy=True)
    for j in VECTORING_COLUMNS:
        if out.shape[0]:
            out[:, j] = np.unwrap(out[:, j])
    return out


def wrapped_degrees_for_plot(t, a):
    """``(t, degrees)`` of angle ``a`` (rad) wrapped into (-180, 180], with a NaN inserted
    wherever consecutive samples wrap around, so a line plot breaks there instead of drawing
    a vertical spike."""
    t = np.asarray(t, dtype=float)
    d = np.degrees(wrap_angle(a))
    if d.size < 2:
        return t, d
    jumps = np.nonzero(np.abs(np.diff(d)) > 180.0)[0] + 1
    if not jumps.size:
        return t, d
    return np.insert(t, jumps, np.nan), np.insert(d, jumps, np.nan)
