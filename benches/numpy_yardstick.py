"""numpy yardstick: an independent, plain-numpy implementation of the stratotrack closed loop.

This is the "usual alternative" to the Rust core, written the way a control researcher would write
it in Python: numpy 6x6 / 6x8 matrices, ``np.linalg.solve`` for B and M, one Python function for
the right-hand side of the 80-state closed loop and a hand-written fixed-step classic RK4.
No numba, no scipy.  It is used (a) as the timing baseline in the benchmark and (b) as the
reference in the parity test against the Rust core.

Model: docs/model.md, sections 2-6, 8 and 13.

Closed-loop state vector X (80 numbers), in this order:
    x        = [phi, theta, psi, xN, yE, zD]          X[0:6]
    y        = [p, q, r, u, v, w]                     X[6:12]
    zf1                                              X[12:18]
    zf2                                              X[18:24]
    Yf       (6x8, row-major, Yf.reshape(-1))         X[24:72]
    thetahat                                         X[72:80]

Public API
    simulate(gains="A", t_final_s=1.0, dt_s=1e-3, record_every=1, theta_hat0=None) -> dict
    rhs(t, X, psi_prev=None, gains="A") -> Xdot (80,)
    initial_state(gains="A", theta_hat0=None) -> X0 (80,)
    THETA_TRUE, PARAMS, GAINS
    helpers: R_gamma, R_gamma_inv, R_g, S, kin_R, kin_P, kin_Rdot, Rdot_gamma, L_matrix,
             mass_matrix, T_matrix, aero, B_matrix, helix, reference, regressor, controller
    certainty-equivalence baseline (docs/model.md section 13, 20 states x, y, thetahat):
    simulate_ce(gains="tuned", ...), ce_controller, ce_regressor, error_dynamics_terms, CE_GAINS

Unwrapping of psi_c (docs/model.md section 4): ``reference(t, psi_prev)`` returns the 2*pi branch of
atan2(r21, r11) nearest to ``psi_prev``; ``simulate`` passes the psi_c accepted at the start of the
current RK4 step to all four stages and updates it after each step.  ``psi_prev=None`` returns the
principal value (for the paper helix psi_c = -0.01 t, which stays in (-pi, pi] for t < 314 s, so
this only matters for long runs).
"""

import math
import time

import numpy as np

# --------------------------------------------------------------------------------------------
# Parameters (docs/model.md section 3.1) and the true parameter vector (docs/model.md section 3.2)
# --------------------------------------------------------------------------------------------
PARAMS = dict(
    m=5.6e4, Vol=7.4e5, rho=0.089, x_g=5.0, z_g=15.0,
    x_p=4.0, y_p=10.0, z_p=40.0,
    I_x=5e7, I_y=2.9e8, I_z=2.9e8, I_xz=-6e4,
    xi=math.pi / 6.0,
    k1=0.17, k2=0.83, k3=0.52,
    C_l1=2.4e4,
    C_m1=7.7e4, C_m2=7.7e4, C_m3=7.7e4, C_m4=7.7e4,
    C_n1=7.7e4, C_n2=7.7e4, C_n3=7.7e4, C_n4=7.7e4,
    C_x1=657.0, C_x2=657.0,
    C_y1=657.0, C_y2=657.0, C_y3=657.0, C_y4=657.0,
    C_z1=657.0, C_z2=657.0, C_z3=657.0, C_z4=657.0,
    g=9.81,
)


def theta_from_params(p=PARAMS):
    rvol = p["rho"] * p["Vol"]
    return np.array([
        p["I_x"],
        p["I_y"] + rvol * p["k3"],
        p["I_z"] + rvol * p["k3"],
        p["I_xz"],
        p["m"] + rvol * p["k1"],
        p["m"] + rvol * p["k2"],
        p["m"] * p["x_g"],
        p["m"] * p["z_g"],
    ])


THETA_TRUE = theta_from_params(PARAMS)

THETA_HAT0_PAPER = np.array([5e7, 3e8, 3e8, -6e4, 6.5e4, 1.1e5, 3e5, 9e5])

GAINS = {
    "A": dict(k_p=3.0, k_d=3.0, k_z=10.0, delta=100.0),
    "B": dict(k_p=1.0, k_d=1.0, k_z=3.0, delta=10.0),
}

# Euler-singularity guard: stop before |theta| reaches pi/2.
THETA_LIMIT = 0.5 * math.pi - 1e-3


def _gains(gains):
    if isinstance(gains, str):
        g = GAINS[gains]
    else:
        g = dict(gains)
    k_p, k_d, k_z, delta = g["k_p"], g["k_d"], g["k_z"], g["delta"]
    if not (k_p > 0 and k_d > 0 and k_z > 0):
        raise ValueError("gains k_p, k_d, k_z must be positive")
    if not (delta >= 1.0 / k_d):
        raise ValueError("gain delta must satisfy delta >= 1/k_d")
    if k_z * k_z - k_z * k_d + k_p == 0:
        raise ValueError("gains must satisfy k_z^2 - k_z k_d + k_p != 0")
    return k_p, k_d, k_z, delta


# --------------------------------------------------------------------------------------------
# Kinematics (docs/model.md section 2)
# --------------------------------------------------------------------------------------------
def S(a):
    """Skew matrix, S(a) b = a x b."""
    return np.array([[0.0, -a[2], a[1]],
                     [a[2], 0.0, -a[0]],
                     [-a[1], a[0], 0.0]])


def R_gamma(gamma):
    sphi, cphi = math.sin(gamma[0]), math.cos(gamma[0])
    cth, tth = math.cos(gamma[1]), math.tan(gamma[1])
    return np.array([[1.0, sphi * tth, cphi * tth],
                     [0.0, cphi, -sphi],
                     [0.0, sphi / cth, cphi / cth]])


def R_gamma_inv(gamma):
    sphi, cphi = math.sin(gamma[0]), math.cos(gamma[0])
    sth, cth = math.sin(gamma[1]), math.cos(gamma[1])
    return np.array([[1.0, 0.0, -sth],
                     [0.0, cphi, sphi * cth],
                     [0.0, -sphi, cphi * cth]])


def R_g(gamma):
    sphi, cphi = math.sin(gamma[0]), math.cos(gamma[0])
    sth, cth = math.sin(gamma[1]), math.cos(gamma[1])
    spsi, cpsi = math.sin(gamma[2]), math.cos(gamma[2])
    return np.array([
        [cth * cpsi, sth * cpsi * sphi - spsi * cphi, sth * cpsi * cphi + spsi * sphi],
        [cth * spsi, sth * spsi * sphi + cpsi * cphi, sth * spsi * cphi - cpsi * sphi],
        [-sth, cth * sphi, cth * cphi],
    ])


def Rdot_gamma(gamma, gammadot):
    """dR_gamma/dt = dR_gamma/dphi * phidot + dR_gamma/dtheta * thetadot."""
    sphi, cphi = math.sin(gamma[0]), math.cos(gamma[0])
    sth, cth = math.sin(gamma[1]), math.cos(gamma[1])
    tth = sth / cth
    c2 = cth * cth
    dphi = np.array([[0.0, cphi * tth, -sphi * tth],
                     [0.0, -sphi, -cphi],
                     [0.0, cphi / cth, -sphi / cth]])
    dth = np.array([[0.0, sphi / c2, cphi / c2],
                    [0.0, 0.0, 0.0],
                    [0.0, sphi * sth / c2, cphi * sth / c2]])
    return dphi * gammadot[0] + dth * gammadot[1]


def blockdiag(A, B):
    out = np.zeros((6, 6))
    out[0:3, 0:3] = A
    out[3:6, 3:6] = B
    return out


def kin_R(gamma):
    return blockdiag(R_gamma(gamma), R_g(gamma))


def kin_P(gamma):
    return blockdiag(R_gamma_inv(gamma), R_g(gamma).T)


def kin_Rdot(gamma, omega):
    """Exact dR/dt along the motion with body rate omega (gammadot = R_gamma omega)."""
    gammadot = R_gamma(gamma) @ omega
    return blockdiag(Rdot_gamma(gamma, gammadot), R_g(gamma) @ S(omega))


# --------------------------------------------------------------------------------------------
# Dynamics (docs/model.md section 3)
# --------------------------------------------------------------------------------------------
def L_matrix(a):
    """6x8 matrix with M a = L(a) theta (docs/model.md section 3.3)."""
    a1, a2, a3, a4, a5, a6 = a
    return np.array([
        [a1, 0.0, 0.0, -a3, 0.0, 0.0, 0.0, -a5],
        [0.0, a2, 0.0, 0.0, 0.0, 0.0, -a6, a4],
        [0.0, 0.0, a3, -a1, 0.0, 0.0, a5, 0.0],
        [0.0, 0.0, 0.0, 0.0, a4, 0.0, 0.0, a2],
        [0.0, 0.0, 0.0, 0.0, 0.0, a5, a3, -a1],
        [0.0, 0.0, 0.0, 0.0, 0.0, a6, -a2, 0.0],
    ])


def mass_matrix(theta):
    """M with column j = L(e_j) theta."""
    M = np.empty((6, 6))
    eye = np.eye(6)
    for j in range(6):
        M[:, j] = L_matrix(eye[j]) @ theta
    return M


M_TRUE = mass_matrix(THETA_TRUE)


def T_matrix(gamma, y, g=PARAMS["g"]):
    """N1 + N2 = T(gamma, y) theta (docs/model.md section 3.4, paper form without Munk terms)."""
    phi, th = gamma[0], gamma[1]
    sphi, cphi = math.sin(phi), math.cos(phi)
    sth, cth = math.sin(th), math.cos(th)
    p, q, r, u, v, w = y
    return np.array([
        [0.0, q * r, -q * r, p * q, 0.0, 0.0, 0.0, u * r - w * p - g * cth * sphi],
        [-p * r, 0.0, p * r, r * r - p * p, 0.0, 0.0, v * p - u * q - g * cth * cphi,
         v * r - w * q - g * sth],
        [p * q, -p * q, 0.0, -q * r, 0.0, 0.0, w * p - u * r + g * cth * sphi, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, v * r - w * q, q * q + r * r, -p * r],
        [0.0, 0.0, 0.0, 0.0, -u * r, w * p, -p * q, -q * r],
        [0.0, 0.0, 0.0, 0.0, u * q, -v * p, -p * r, p * p + q * q],
    ])


def dynamic_pressure(y, p=PARAMS):
    u, v, w = y[3], y[4], y[5]
    V2 = u * u + v * v + w * w
    return 0.5 * p["rho"] * V2


def aero(y, p=PARAMS):
    """N3 = [L_a, M_a, N_a, X_a, Y_a, Z_a] (docs/model.md section 3.5)."""
    u, v, w = y[3], y[4], y[5]
    Q = dynamic_pressure(y, p)
    alpha = math.atan2(w, u)
    beta = math.atan2(v * math.cos(alpha), u)
    sa, sb = math.sin(alpha), math.sin(beta)
    ca, cb = math.cos(alpha), math.cos(beta)
    s2a, s2b = math.sin(2.0 * alpha), math.sin(2.0 * beta)
    ca2, cb2 = math.cos(0.5 * alpha), math.cos(0.5 * beta)
    L_a = Q * p["C_l1"] * sb * abs(sb)
    M_a = -Q * (p["C_m1"] * ca2 * s2a + p["C_m2"] * s2a + p["C_m3"] * sa * abs(sa))
    N_a = Q * (p["C_n1"] * cb2 * s2b + p["C_n2"] * s2b + p["C_n3"] * sb * abs(sb))
    X_a = -Q * (p["C_x1"] * ca * ca * cb * cb + p["C_x2"] * s2a * math.sin(0.5 * alpha))
    Y_a = -Q * (p["C_y1"] * cb2 * s2b + p["C_y2"] * s2b + p["C_y3"] * sb * abs(sb))
    Z_a = -Q * (p["C_z1"] * ca2 * s2a + p["C_z2"] * s2a + p["C_z3"] * sa * abs(sa))
    return np.array([L_a, M_a, N_a, X_a, Y_a, Z_a])


def B_matrix(y, p=PARAMS, y_p=None):
    """Input matrix B (docs/model.md section 3.6); default y_p = 10 m (choice)."""
    x_p, z_p = p["x_p"], p["z_p"]
    yp = p["y_p"] if y_p is None else y_p
    s, c = math.sin(p["xi"]), math.cos(p["xi"])
    Q = dynamic_pressure(y, p)
    return np.array([
        [-z_p * s, z_p * s, yp, -yp, 0.0, 0.0],
        [z_p * c, z_p * c, -x_p, -x_p, 0.0, -2.0 * Q * p["C_m4"]],
        [x_p * s - yp * c, -x_p * s + yp * c, 0.0, 0.0, -2.0 * Q * p["C_n4"], 0.0],
        [c, c, 0.0, 0.0, 0.0, 0.0],
        [s, -s, 0.0, 0.0, 2.0 * Q * p["C_y4"], 0.0],
        [0.0, 0.0, 1.0, 1.0, 0.0, -2.0 * Q * p["C_z4"]],
    ])


# --------------------------------------------------------------------------------------------
# Reference (docs/model.md section 4): paper helix and Frenet-Serret desired states
# --------------------------------------------------------------------------------------------
def helix(t):
    """Paper helix zeta_c = [500 sin(0.01t), 500 cos(0.01t), -2t - 20000] and 4 derivatives."""
    w = 0.01
    a = 500.0
    s, c = math.sin(w * t), math.cos(w * t)
    z0 = np.array([a * s, a * c, -2.0 * t - 20000.0])
    z1 = np.array([a * w * c, -a * w * s, -2.0])
    z2 = np.array([-a * w ** 2 * s, -a * w ** 2 * c, 0.0])
    z3 = np.array([-a * w ** 3 * c, a * w ** 3 * s, 0.0])
    z4 = np.array([a * w ** 4 * s, a * w ** 4 * c, 0.0])
    return z0, z1, z2, z3, z4


def _cross(a, b):
    return np.array([a[1] * b[2] - a[2] * b[1],
                     a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def reference(t, psi_prev=None, traj=helix):
    """Desired states at time t (docs/model.md section 4), rates by the Frenet-Serret route.

    Returns dict with x_c, y_c, ydot_c (6,), R_c, Rdot_c (6x6), gamma_c, gammadot_c, sigma.
    """
    zeta, zd, zdd, zddd, zdddd = traj(t)
    s = math.sqrt(zd @ zd)
    c = _cross(zd, zdd)                  # zd x zdd
    cd = _cross(zd, zddd)                # d/dt (zd x zdd)
    cn2 = c @ c
    cn = math.sqrt(cn2)
    if cn == 0.0:
        raise ValueError("reference has zero curvature: Frenet frame undefined")
    e_t = zd / s
    e_b = c / cn
    e_n = _cross(e_b, e_t)
    if abs(e_b[2]) < 1e-12:
        raise ValueError("reference binormal e_b3 ~ 0: sigma undefined")
    sigma = 1.0 if e_b[2] > 0 else -1.0
    Rgc = np.column_stack((e_t, sigma * e_n, sigma * e_b))
    phi_c = math.atan2(Rgc[2, 1], Rgc[2, 2])
    theta_c = math.atan2(-Rgc[2, 0], math.hypot(Rgc[0, 0], Rgc[1, 0]))
    psi_c = math.atan2(Rgc[1, 0], Rgc[0, 0])
    if psi_prev is not None:
        psi_c = psi_c + 2.0 * math.pi * round((psi_prev - psi_c) / (2.0 * math.pi))
    gamma_c = np.array([phi_c, theta_c, psi_c])

    # speed, curvature, torsion and their exact time derivatives
    sdot = (zd @ zdd) / s
    cndot = (c @ cd) / cn
    kappa = cn / s ** 3
    kappadot = cndot / s ** 3 - 3.0 * cn * sdot / s ** 4
    num = c @ zddd
    numdot = cd @ zddd + c @ zdddd
    tau_t = num / cn2
    taudot = numdot / cn2 - 2.0 * num * (c @ cd) / (cn2 * cn2)

    omega_c = np.array([s * tau_t, 0.0, sigma * s * kappa])
    omegadot_c = np.array([sdot * tau_t + s * taudot, 0.0,
                           sigma * (sdot * kappa + s * kappadot)])
    v_c = np.array([s, 0.0, 0.0])
    vdot_c = np.array([sdot, 0.0, 0.0])

    gammadot_c = R_gamma(gamma_c) @ omega_c
    R_c = blockdiag(R_gamma(gamma_c), R_g(gamma_c))
    Rdot_c = blockdiag(Rdot_gamma(gamma_c, gammadot_c), R_g(gamma_c) @ S(omega_c))
    return dict(
        x_c=np.concatenate((gamma_c, zeta)),
        y_c=np.concatenate((omega_c, v_c)),
        ydot_c=np.concatenate((omegadot_c, vdot_c)),
        R_c=R_c, Rdot_c=Rdot_c, gamma_c=gamma_c, gammadot_c=gammadot_c, sigma=sigma,
    )


# --------------------------------------------------------------------------------------------
# Controller (docs/model.md section 5-6)
# --------------------------------------------------------------------------------------------
def regressor(x, y, z1, z2, b, ref, k_p, k_d, kin=None, T=None):
    """Y(6x8), written term by term as in docs/model.md section 6.

    kin = (R, P, Rdot) and T = T_matrix(gamma, y) may be passed to avoid recomputation.
    """
    gamma = x[0:3]
    if kin is None:
        kin = (kin_R(gamma), kin_P(gamma), kin_Rdot(gamma, y[0:3]))
    R, P, Rdot = kin
    if T is None:
        T = T_matrix(gamma, y)
    PT = P.T
    R_c, Rdot_c, y_c, ydot_c = ref["R_c"], ref["Rdot_c"], ref["y_c"], ref["ydot_c"]
    PRdP = P @ Rdot @ P
    Y = (PT @ L_matrix(P @ (k_d * z2 + k_p * z1))
         - PT @ Rdot.T @ PT @ L_matrix(P @ b) - PT @ L_matrix(PRdP @ b)
         + PT @ L_matrix(PRdP @ z2)
         - PT @ L_matrix(PRdP @ ((R - R_c) @ y_c))
         + PT @ L_matrix(P @ ((Rdot - Rdot_c) @ y_c + (R - R_c) @ ydot_c))
         - PT @ L_matrix(ydot_c)
         + PT @ T)
    return Y


def unpack(X):
    x = X[0:6]
    y = X[6:12]
    zf1 = X[12:18]
    zf2 = X[18:24]
    Yf = X[24:72].reshape(6, 8)
    thetahat = X[72:80]
    return x, y, zf1, zf2, Yf, thetahat


def controller(t, X, gains="A", psi_prev=None, ref=None):
    """Evaluate the closed loop at (t, X).

    Returns (Xdot (80,), aux dict with z1, z2, tau, u, theta_est, x_ref, y_ref, ...).
    """
    k_p, k_d, k_z, delta = _gains(gains)
    x, y, zf1, zf2, Yf, thetahat = unpack(X)
    gamma = x[0:3]
    if not abs(gamma[1]) < THETA_LIMIT:
        raise FloatingPointError(
            f"Euler singularity: |theta| = {abs(gamma[1]):.6f} rad reached the limit "
            f"{THETA_LIMIT:.6f} (pi/2 - 1e-3) at t = {t:.6f} s")
    if ref is None:
        ref = reference(t, psi_prev)
    R = kin_R(gamma)
    P = kin_P(gamma)
    Rdot = kin_Rdot(gamma, y[0:3])
    T = T_matrix(gamma, y)

    # errors
    z1 = x - ref["x_c"]
    z2 = R @ y - ref["R_c"] @ ref["y_c"]

    # controller
    b = (k_d - k_z) * zf2 + k_p * zf1 + z2
    Y = regressor(x, y, z1, z2, b, ref, k_p, k_d, kin=(R, P, Rdot), T=T)
    kappa = delta * (Yf.T @ zf2)
    theta_est = thetahat + kappa
    tau = -Y @ theta_est - delta * (Yf @ (Yf.T @ b))
    thetahat_dot = delta * ((k_z * Yf - Y).T @ zf2) + delta * (Yf.T @ (k_d * zf2 + k_p * zf1))

    N3 = aero(y)
    B = B_matrix(y)
    u = np.linalg.solve(B, -N3 + R.T @ tau)

    # plant
    xdot = R @ y
    ydot = np.linalg.solve(M_TRUE, T @ THETA_TRUE + N3 + B @ u)

    # filters
    zf1dot = -k_z * zf1 + z1
    zf2dot = -k_z * zf2 + z2
    Yfdot = -k_z * Yf + Y

    Xdot = np.concatenate((xdot, ydot, zf1dot, zf2dot, Yfdot.reshape(-1), thetahat_dot))
    aux = dict(z1=z1, z2=z2, tau=tau, u=u, theta_est=theta_est, b=b, Y=Y,
               x_ref=ref["x_c"], y_ref=ref["y_c"], psi_c=ref["gamma_c"][2], sigma=ref["sigma"])
    return Xdot, aux


def rhs(t, X, psi_prev=None, gains="A"):
    """Right-hand side of the 80-state closed loop."""
    return controller(t, X, gains, psi_prev)[0]


def initial_state(gains="A", theta_hat0=None):
    """docs/model.md section 8 initial state; zf1(0), zf2(0) from (16), Yf(0) = 0."""
    k_p, k_d, k_z, delta = _gains(gains)
    x0 = np.array([0.0, 0.0, 0.0, -300.0, 0.0, -19800.0])
    y0 = np.array([0.0, 0.0, 0.0, 5.0, 0.0, 0.0])
    ref = reference(0.0)
    z1 = x0 - ref["x_c"]
    z2 = kin_R(x0[0:3]) @ y0 - ref["R_c"] @ ref["y_c"]
    D = k_z * (k_z - k_d) + k_p
    zf1 = ((k_z - k_d) * z1 - z2) / D
    zf2 = (k_p * z1 + k_z * z2) / D
    Yf = np.zeros(48)
    th = THETA_HAT0_PAPER if theta_hat0 is None else np.asarray(theta_hat0, dtype=float)
    if th.shape != (8,):
        raise ValueError("theta_hat0 must have 8 entries")
    return np.concatenate((x0, y0, zf1, zf2, Yf, th))


def simulate(gains="A", t_final_s=1.0, dt_s=1e-3, record_every=1, theta_hat0=None):
    """Fixed-step classic RK4 of the closed loop; records at step 0 and every record_every steps.

    Returns dict of numpy arrays: t (n,), x, y, z1, z2, u, tau, x_ref, y_ref (n,6),
    theta_est (n,8), with n = n_steps // record_every + 1, n_steps = round(t_final_s / dt_s).
    Time of step k is k * dt_s.
    """
    if dt_s <= 0 or t_final_s < 0 or record_every < 1:
        raise ValueError("need dt_s > 0, t_final_s >= 0, record_every >= 1")
    _gains(gains)
    n_steps = int(round(t_final_s / dt_s))
    n_rec = n_steps // record_every + 1
    out = {k: np.empty((n_rec, 6)) for k in ("x", "y", "z1", "z2", "u", "tau", "x_ref", "y_ref")}
    out["t"] = np.empty(n_rec)
    out["theta_est"] = np.empty((n_rec, 8))

    X = initial_state(gains, theta_hat0)
    psi_prev = reference(0.0)["gamma_c"][2]
    sigma0 = None
    h = dt_s
    i_rec = 0
    for k in range(n_steps + 1):
        t = k * h
        k1 = None
        if k % record_every == 0 and i_rec < n_rec:
            k1, aux = controller(t, X, gains, psi_prev)
            if sigma0 is None:
                sigma0 = aux["sigma"]
            out["t"][i_rec] = t
            out["x"][i_rec] = X[0:6]
            out["y"][i_rec] = X[6:12]
            for key in ("z1", "z2", "u", "tau", "theta_est", "x_ref", "y_ref"):
                out[key][i_rec] = aux[key]
            i_rec += 1
        if k == n_steps:
            break
        if k1 is None:
            k1 = rhs(t, X, psi_prev, gains)
        k2 = rhs(t + 0.5 * h, X + 0.5 * h * k1, psi_prev, gains)
        k3 = rhs(t + 0.5 * h, X + 0.5 * h * k2, psi_prev, gains)
        k4 = rhs(t + h, X + h * k3, psi_prev, gains)
        X = X + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if not np.all(np.isfinite(X)):
            raise FloatingPointError(f"non-finite state after step {k + 1} (t = {(k + 1) * h} s)")
        ref_next = reference((k + 1) * h, psi_prev)
        if sigma0 is not None and ref_next["sigma"] != sigma0:
            raise ValueError(f"reference Frenet frame flipped (sigma changed) at t = {(k + 1) * h} s")
        psi_prev = ref_next["gamma_c"][2]
    out["X_final"] = X
    return out


# --------------------------------------------------------------------------------------------
# Certainty-equivalence (Slotine-Li) baseline (docs/model.md section 13), closed-loop state X (20 numbers):
#     x X[0:6], y X[6:12], thetahat X[12:20]
# W is built column by column from its definition W theta = H Lambda z2 - C1 z2 - C2 + Hdot s / 2
# with H, Hdot, C1, C2 written out densely (docs/model.md section 5; all four are linear in theta), independently
# of the factored form the Rust core uses.
# --------------------------------------------------------------------------------------------
CE_GAINS = {
    "tuned": dict(lambda_per_s=1.5, k_s_per_s=2.0, gamma_per_j=1e-12, damping="inertial"),
    "diagonal": dict(lambda_per_s=1.0, k_s_per_s=2.0, gamma_per_j=1e-10, damping="diagonal"),
}


def _ce_gains(gains):
    g = CE_GAINS[gains] if isinstance(gains, str) else dict(gains)
    lam, k_s, gamma = g["lambda_per_s"], g["k_s_per_s"], g["gamma_per_j"]
    if not (lam > 0 and k_s > 0 and gamma >= 0):
        raise ValueError("CE gains need lambda_per_s > 0, k_s_per_s > 0, gamma_per_j >= 0")
    if g.get("damping", "inertial") not in ("inertial", "diagonal"):
        raise ValueError("CE damping must be 'inertial' or 'diagonal'")
    return lam, k_s, gamma, g.get("damping", "inertial")


def error_dynamics_terms(theta, ref, kin, T):
    """H, Hdot, C1, C2 of docs/model.md section 5 for the parameter vector theta (dense)."""
    R, P, Rdot = kin
    R_c, Rdot_c, y_c, ydot_c = ref["R_c"], ref["Rdot_c"], ref["y_c"], ref["ydot_c"]
    M = mass_matrix(theta)
    Pdot = -P @ Rdot @ P
    H = P.T @ M @ P
    Hdot = Pdot.T @ M @ P + P.T @ M @ Pdot
    C1 = -P.T @ M @ P @ Rdot @ P
    C2 = (P.T @ M @ P @ Rdot @ P @ ((R - R_c) @ y_c)
          - P.T @ M @ P @ ((Rdot - Rdot_c) @ y_c + (R - R_c) @ ydot_c)
          - P.T @ (T @ theta - M @ ydot_c))
    return H, Hdot, C1, C2


def ce_regressor(z1, z2, ref, lam, kin, T):
    """W (6x8): column j is the defining expression evaluated at theta = e_j."""
    s = z2 + lam * z1
    W = np.empty((6, 8))
    for j in range(8):
        e = np.zeros(8)
        e[j] = 1.0
        H, Hdot, C1, C2 = error_dynamics_terms(e, ref, kin, T)
        W[:, j] = H @ (lam * z2) - C1 @ z2 - C2 + 0.5 * (Hdot @ s)
    return W


def ce_controller(t, X, gains="tuned", psi_prev=None, theta_hat0=None):
    """Evaluate the CE closed loop at (t, X): (Xdot (20,), aux dict as in ``controller``)."""
    lam, k_s, gamma, damping = _ce_gains(gains)
    th0 = THETA_HAT0_PAPER if theta_hat0 is None else np.asarray(theta_hat0, dtype=float)
    x, y, thetahat = X[0:6], X[6:12], X[12:20]
    gamma_e = x[0:3]
    if not abs(gamma_e[1]) < THETA_LIMIT:
        raise FloatingPointError(f"Euler singularity at t = {t:.6f} s")
    ref = reference(t, psi_prev)
    kin = (kin_R(gamma_e), kin_P(gamma_e), kin_Rdot(gamma_e, y[0:3]))
    R = kin[0]
    T = T_matrix(gamma_e, y)
    z1 = x - ref["x_c"]
    z2 = R @ y - ref["R_c"] @ ref["y_c"]
    s = z2 + lam * z1
    W = ce_regressor(z1, z2, ref, lam, kin, T)
    if damping == "diagonal":
        K = k_s * np.diag(np.diag(mass_matrix(th0)))
    else:  # inertial: K = k_s H(thetahat(0)) = k_s P^T M(thetahat(0)) P
        P = kin[1]
        K = k_s * (P.T @ mass_matrix(th0) @ P)
    Gamma = gamma * th0 ** 2
    tau = -W @ thetahat - K @ s
    thetahat_dot = Gamma * (W.T @ s)
    N3 = aero(y)
    B = B_matrix(y)
    u = np.linalg.solve(B, -N3 + R.T @ tau)
    ydot = np.linalg.solve(M_TRUE, T @ THETA_TRUE + N3 + B @ u)
    Xdot = np.concatenate((R @ y, ydot, thetahat_dot))
    aux = dict(z1=z1, z2=z2, s=s, tau=tau, u=u, theta_est=thetahat.copy(), x_ref=ref["x_c"], y_ref=ref["y_c"])
    return Xdot, aux


def simulate_ce(gains="tuned", t_final_s=1.0, dt_s=1e-3, record_every=1, theta_hat0=None):
    """Fixed-step classic RK4 of the CE closed loop from the docs/model.md section 8 initial state, thetahat(0) =
    theta_hat0 (default: the paper's). Returns the arrays of ``simulate`` plus ``s`` (n, 6)."""
    _ce_gains(gains)
    th0 = THETA_HAT0_PAPER if theta_hat0 is None else np.asarray(theta_hat0, dtype=float)
    n_steps = int(round(t_final_s / dt_s))
    n_rec = n_steps // record_every + 1
    keys6 = ("x", "y", "z1", "z2", "s", "u", "tau", "x_ref", "y_ref")
    out = {k: np.empty((n_rec, 6)) for k in keys6}
    out["t"] = np.empty(n_rec)
    out["theta_est"] = np.empty((n_rec, 8))
    X = np.concatenate(([0.0, 0.0, 0.0, -300.0, 0.0, -19800.0], [0.0, 0.0, 0.0, 5.0, 0.0, 0.0], th0))
    psi_prev = reference(0.0)["gamma_c"][2]
    h = dt_s
    i_rec = 0

    def f(t, Z):
        return ce_controller(t, Z, gains, psi_prev, th0)[0]

    for k in range(n_steps + 1):
        t = k * h
        if k % record_every == 0:
            k1, aux = ce_controller(t, X, gains, psi_prev, th0)
            out["t"][i_rec] = t
            out["x"][i_rec] = X[0:6]
            out["y"][i_rec] = X[6:12]
            for key in ("z1", "z2", "s", "u", "tau", "theta_est", "x_ref", "y_ref"):
                out[key][i_rec] = aux[key]
            i_rec += 1
        else:
            k1 = f(t, X)
        if k == n_steps:
            break
        k2 = f(t + 0.5 * h, X + 0.5 * h * k1)
        k3 = f(t + 0.5 * h, X + 0.5 * h * k2)
        k4 = f(t + h, X + h * k3)
        X = X + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if not np.all(np.isfinite(X)):
            raise FloatingPointError(f"non-finite state after step {k + 1}")
        psi_prev = reference((k + 1) * h, psi_prev)["gamma_c"][2]
    out["X_final"] = X
    return out


if __name__ == "__main__":
    dt = 1e-3
    t_final = 1.0
    t0 = time.perf_counter()
    res = simulate("A", t_final_s=t_final, dt_s=dt)
    wall = time.perf_counter() - t0
    n_steps = int(round(t_final / dt))
    np.set_printoptions(precision=10, linewidth=140)
    print(f"gain set A, t_final = {t_final} s, dt = {dt} s, {n_steps} RK4 steps")
    print("final z1        =", res["z1"][-1])
    print("final z2        =", res["z2"][-1])
    print("final theta_est =", res["theta_est"][-1])
    print(f"wall time {wall:.3f} s  ->  {1e6 * wall / n_steps:.1f} us per RK4 step")
