"""The kinematics and error dynamics a Python tracking law needs, in numpy (docs/model.md
sections 2, 3.3 and 5), for one state at a time.

* ``gamma = [phi, theta, psi]``: Z-Y-X Euler angles (rad) of the body relative to NED;
  ``y = [p, q, r, u, v, w]``: body rates (rad/s) and ground-relative body velocity (m/s).
* :func:`r_matrix` is ``R = blockdiag(R_gamma, R_g)`` with ``xdot = R y`` (section 2),
  :func:`p_matrix` its inverse ``P = blockdiag(R_gamma^-1, R_g^T)`` (valid while
  ``|theta| < pi/2``), :func:`rdot_times` the product ``Rdot v`` along the motion
  (``Rdot v = [Rdot_gamma v_ang; R_g (omega x v_lin)]``).
* :func:`mass_matrix_of_theta` is ``M(theta)`` of section 3.3 (rows and columns
  ``p q r u v w``), :func:`computed_torque` the generalised force in error coordinates
  ``tau = H a + C1 z2 + C2 = P^T (M (P a - w) - T theta)`` with ``w = P (Rdot y - xddot_c)``
  (section 5, "the form the code uses"); the body wrench is ``R^T tau``.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["r_gamma", "r_g", "r_matrix", "p_matrix", "rdot_times", "mass_matrix_of_theta", "computed_torque"]


def r_gamma(phi: float, theta: float) -> np.ndarray:
    """``R_gamma``: body rates -> Euler-angle rates (section 2)."""
    sphi, cphi, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    t = sth / cth
    return np.array([[1.0, sphi * t, cphi * t], [0.0, cphi, -sphi], [0.0, sphi / cth, cphi / cth]])


def r_g(phi: float, theta: float, psi: float) -> np.ndarray:
    """``R_g``: body -> NED rotation (section 2)."""
    sphi, cphi = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(theta), math.cos(theta)
    spsi, cpsi = math.sin(psi), math.cos(psi)
    return np.array([
        [cth * cpsi, sth * cpsi * sphi - spsi * cphi, sth * cpsi * cphi + spsi * sphi],
        [cth * spsi, sth * spsi * sphi + cpsi * cphi, sth * spsi * cphi - cpsi * sphi],
        [-sth, cth * sphi, cth * cphi],
    ])


def _blk(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros((6, 6))
    out[:3, :3] = a
    out[3:, 3:] = b
    return out


def r_matrix(gamma) -> np.ndarray:
    """``R(gamma) = blockdiag(R_gamma, R_g)`` (6 x 6): ``xdot = R y``."""
    phi, theta, psi = (float(v) for v in gamma)
    return _blk(r_gamma(phi, theta), r_g(phi, theta, psi))


def p_matrix(gamma) -> np.ndarray:
    """``P = R^-1 = blockdiag(R_gamma^-1, R_g^T)`` (6 x 6)."""
    phi, theta, psi = (float(v) for v in gamma)
    sphi, cphi, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    rg_inv = np.array([[1.0, 0.0, -sth], [0.0, cphi, sphi * cth], [0.0, -sphi, cphi * cth]])
    return _blk(rg_inv, r_g(phi, theta, psi).T)


def rdot_times(gamma, y, v) -> np.ndarray:
    """``Rdot v`` along the motion with body rates ``y[0:3]`` (section 2):
    ``[Rdot_gamma v[0:3]; R_g (omega x v[3:6])]``, ``Rdot_gamma`` from ``phidot, thetadot`` of
    ``gammadot = R_gamma omega``."""
    phi, theta, psi = (float(c) for c in gamma)
    omega = np.asarray(y[:3], dtype=float)
    v = np.asarray(v, dtype=float)
    sphi, cphi, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    tth = sth / cth
    gd = r_gamma(phi, theta) @ omega
    phid, thd = gd[0], gd[1]
    c2 = cth * cth
    rd = np.array([
        [0.0, cphi * tth * phid + sphi * thd / c2, -sphi * tth * phid + cphi * thd / c2],
        [0.0, -sphi * phid, -cphi * phid],
        [0.0, (cphi * phid + sphi * tth * thd) / cth, (-sphi * phid + cphi * tth * thd) / cth],
    ])
    return np.concatenate((rd @ v[:3], r_g(phi, theta, psi) @ np.cross(omega, v[3:])))


def mass_matrix_of_theta(theta) -> np.ndarray:
    """``M(theta)`` of section 3.3 (the rigid body about the CV plus the added mass)."""
    th = [float(v) for v in theta]
    t1, t2, t3, t4, t5, t6, t7, t8 = th
    return np.array([
        [t1, 0.0, -t4, 0.0, -t8, 0.0],
        [0.0, t2, 0.0, t8, 0.0, -t7],
        [-t4, 0.0, t3, 0.0, t7, 0.0],
        [0.0, t8, 0.0, t5, 0.0, 0.0],
        [-t8, 0.0, t7, 0.0, t6, 0.0],
        [0.0, -t7, 0.0, 0.0, 0.0, t6],
    ])


def computed_torque(gamma, y, xddot_c, m_nom: np.ndarray, t_theta_nom: np.ndarray, accel) -> np.ndarray:
    """``tau = P^T (M_nom (P a - w) - T theta_nom)``, ``w = P (Rdot y - xddot_c)``: the
    generalised force in error coordinates that gives the error acceleration ``a`` on the
    model ``M_nom``, ``T theta_nom`` (section 5; ``t_theta_nom`` = ``T(gamma, y) theta_nom``)."""
    p = p_matrix(gamma)
    w = p @ (rdot_times(gamma, y, y) - np.asarray(xddot_c, dtype=float))
    return p.T @ (m_nom @ (p @ np.asarray(accel, dtype=float) - w) - t_theta_nom)
