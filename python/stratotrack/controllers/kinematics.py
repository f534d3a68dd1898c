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

__all__ = ["Frame", "r_gamma", "r_g", "r_matrix", "p_matrix", "rdot_times", "mass_matrix_of_theta", "computed_torque"]


class Frame:
    """``R_gamma``, ``R_g`` and their inverses at one attitude ``gamma``, the sines and cosines
    computed once (section 2)."""

    def __init__(self, gamma):
        phi, theta, psi = float(gamma[0]), float(gamma[1]), float(gamma[2])
        self.sphi, self.cphi = math.sin(phi), math.cos(phi)
        self.sth, self.cth = math.sin(theta), math.cos(theta)
        sphi, cphi, sth, cth = self.sphi, self.cphi, self.sth, self.cth
        spsi, cpsi = math.sin(psi), math.cos(psi)
        t = sth / cth
        self.r_gamma = np.array([[1.0, sphi * t, cphi * t], [0.0, cphi, -sphi], [0.0, sphi / cth, cphi / cth]])
        self.r_gamma_inv = np.array([[1.0, 0.0, -sth], [0.0, cphi, sphi * cth], [0.0, -sphi, cphi * cth]])
        self.r_g = np.array([
            [cth * cpsi, sth * cpsi * sphi - spsi * cphi, sth * cpsi * cphi + spsi * sphi],
            [cth * spsi, sth * spsi * sphi + cpsi * cphi, sth * spsi * cphi - cpsi * sphi],
            [-sth, cth * sphi, cth * cphi],
        ])

    def r_times(self, v) -> np.ndarray:
        """``R v``."""
        return np.concatenate((self.r_gamma @ v[:3], self.r_g @ v[3:]))

    def r_tr_times(self, v) -> np.ndarray:
        """``R^T v``."""
        return np.concatenate((self.r_gamma.T @ v[:3], self.r_g.T @ v[3:]))

    def p_times(self, v) -> np.ndarray:
        """``P v = R^-1 v``."""
        return np.concatenate((self.r_gamma_inv @ v[:3], self.r_g.T @ v[3:]))

    def p_tr_times(self, v) -> np.ndarray:
        """``P^T v``."""
        return np.concatenate((self.r_gamma_inv.T @ v[:3], self.r_g @ v[3:]))

    def rdot_times(self, y, v) -> np.ndarray:
        """``Rdot v`` along the motion with body rates ``y[0:3]``: ``[Rdot_gamma v[0:3];
        R_g (omega x v[3:6])]``, ``Rdot_gamma`` from ``phidot, thetadot`` of
        ``gammadot = R_gamma omega``."""
        sphi, cphi, cth = self.sphi, self.cphi, self.cth
        tth = self.sth / cth
        p, q, r = float(y[0]), float(y[1]), float(y[2])
        phid = p + sphi * tth * q + cphi * tth * r
        thd = cphi * q - sphi * r
        c2 = cth * cth
        rd = np.array([
            [0.0, cphi * tth * phid + sphi * thd / c2, -sphi * tth * phid + cphi * thd / c2],
            [0.0, -sphi * phid, -cphi * phid],
            [0.0, (cphi * phid + sphi * tth * thd) / cth, (-sphi * phid + cphi * tth * thd) / cth],
        ])
        a, b, c = float(v[3]), float(v[4]), float(v[5])
        cross = np.array([q * c - r * b, r * a - p * c, p * b - q * a])
        return np.concatenate((rd @ v[:3], self.r_g @ cross))


def r_gamma(phi: float, theta: float) -> np.ndarray:
    """``R_gamma``: body rates -> Euler-angle rates (section 2)."""
    return Frame((phi, theta, 0.0)).r_gamma


def r_g(phi: float, theta: float, psi: float) -> np.ndarray:
    """``R_g``: body -> NED rotation (section 2)."""
    return Frame((phi, theta, psi)).r_g


def _blk(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros((6, 6))
    out[:3, :3] = a
    out[3:, 3:] = b
    return out


def r_matrix(gamma) -> np.ndarray:
    """``R(gamma) = blockdiag(R_gamma, R_g)`` (6 x 6): ``xdot = R y``."""
    f = Frame(gamma)
    return _blk(f.r_gamma, f.r_g)


def p_matrix(gamma) -> np.ndarray:
    """``P = R^-1 = blockdiag(R_gamma^-1, R_g^T)`` (6 x 6)."""
    f = Frame(gamma)
    return _blk(f.r_gamma_inv, f.r_g.T)


def rdot_times(gamma, y, v) -> np.ndarray:
    """``Rdot v`` along the motion with body rates ``y[0:3]`` (:meth:`Frame.rdot_times`)."""
    return Frame(gamma).rdot_times(y, np.asarray(v, dtype=float))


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


def computed_torque(frame: Frame, y, xddot_c, m_nom: np.ndarray, t_theta_nom: np.ndarray, accel) -> np.ndarray:
    """``tau = P^T (M_nom (P a - w) - T theta_nom)``, ``w = P (Rdot y - xddot_c)``: the
    generalised force in error coordinates that gives the error acceleration ``a`` on the
    model ``M_nom``, ``T theta_nom`` (section 5; ``frame``: the :class:`Frame` of the attitude,
    ``t_theta_nom`` = ``T(gamma, y) theta_nom``)."""
    w = frame.p_times(frame.rdot_times(y, y) - xddot_c)
    return frame.p_tr_times(m_nom @ (frame.p_times(np.asarray(accel, dtype=float)) - w) - t_theta_nom)
