"""PRIVATE stopgap (to be replaced by ``st.trim`` / ``st.linearize`` of issue 21): a level
straight trim and a central-difference linearisation of :func:`stratotrack.model.plant_rhs`.

Conventions (docs/model.md section 1): plant state ``[x; y]`` with ``x = [phi, theta, psi,
x_n, y_e, z_d]`` (rad, m NED) and ``y = [p, q, r, u, v, w]`` (rad/s, m/s, body frame); input
vector ``u`` of docs/model.md section 3.6 (N, rad). Still air.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from .. import model
from .._optional import require
from ..config.checks import invalid
from ..config.scenario import AirshipParams

Array = np.ndarray


class Trim(NamedTuple):
    """A steady flight: state ``x`` (6), ``y`` (6), input ``u`` (6) and the residual
    ``max |d[x_gamma; y]/dt|`` (rad/s, rad/s^2, m/s^2)."""

    x: Array
    y: Array
    u: Array
    residual: float


def _rhs(p: AirshipParams, x: Array, y: Array, u: Array) -> Array:
    xd, yd = model.plant_rhs(p, x, y, u)
    return np.concatenate([np.asarray(xd), np.asarray(yd)])


def level_trim(p: AirshipParams, speed_m_s: float, altitude_m: float = 2.0e4) -> Trim:
    """Level straight flight north at airspeed ``speed_m_s``: symmetric thrust (``u_1 = u_2``,
    ``u_3 = u_4``), rudder and elevator zero; solves pitch, forward and vertical thrust for
    ``qdot = udot = wdot = 0`` (the lateral equations hold by symmetry; checked)."""
    if not speed_m_s > 0.0:
        raise invalid("speed_m_s", speed_m_s, "must be > 0")

    def state(z: Array):
        th = z[0]
        x = np.array([0.0, th, 0.0, 0.0, 0.0, -altitude_m])
        y = np.array([0.0, 0.0, 0.0, speed_m_s * np.cos(th), 0.0, speed_m_s * np.sin(th)])
        u = np.array([z[1], z[1], z[2], z[2], 0.0, 0.0])
        return x, y, u

    def res(z: Array) -> Array:
        x, y, u = state(z)
        d = _rhs(p, x, y, u)
        return d[[7, 9, 11]]

    least_squares = require("scipy.optimize", extra="design", feature="st.lqr_design").least_squares
    sol = least_squares(res, np.array([0.0, 1.0e3, 0.0]), x_scale=np.array([0.1, 1e4, 1e4]),
                        xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=2000)
    x, y, u = state(sol.x)
    d = _rhs(p, x, y, u)
    residual = float(np.max(np.abs(np.concatenate([d[:3], d[6:]]))))
    if not residual <= 1e-9:
        raise invalid("speed_m_s", speed_m_s, f"no level straight trim found (residual {residual:.3e})")
    return Trim(x, y, u, residual)


def linearize(p: AirshipParams, trim: Trim) -> tuple:
    """``A = df/d[x; y]`` (12 x 12) and ``B = df/du`` (12 x 6) at the trim, central differences."""
    s0 = np.concatenate([trim.x, trim.y])
    hs = np.array([1e-6] * 3 + [1e-3] * 3 + [1e-7] * 3 + [1e-5] * 3)
    a = np.empty((12, 12))
    for j in range(12):
        e = np.zeros(12)
        e[j] = hs[j]
        fp = _rhs(p, (s0 + e)[:6], (s0 + e)[6:], trim.u)
        fm = _rhs(p, (s0 - e)[:6], (s0 - e)[6:], trim.u)
        a[:, j] = (fp - fm) / (2 * hs[j])
    b = np.empty((12, 6))
    for j in range(6):
        h = 1e-6 * max(abs(trim.u[j]), 1.0) if j < 4 else 1e-7
        e = np.zeros(6)
        e[j] = h
        b[:, j] = (_rhs(p, trim.x, trim.y, trim.u + e) - _rhs(p, trim.x, trim.y, trim.u - e)) / (2 * h)
    return a, b
