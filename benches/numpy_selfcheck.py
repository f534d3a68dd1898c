"""Self-checks of benches/numpy_yardstick.py against docs/model.md (plain script with asserts).

Run:  python3 benches/numpy_selfcheck.py
"""

import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy_yardstick as ny  # noqa: E402

rng = np.random.default_rng(20150101)
RESULTS = []


def report(name, value, tol):
    ok = value < tol
    RESULTS.append((name, value, tol, ok))
    print(f"[{'ok' if ok else 'FAIL'}] {name}: {value:.3e} (tol {tol:.0e})")
    assert ok, name


def relerr(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.linalg.norm(a - b) / max(np.linalg.norm(b), 1e-300)


def random_state(scale=1.0):
    gamma = rng.uniform(-0.6, 0.6, 3) * scale
    gamma[2] = rng.uniform(-3.0, 3.0)
    zeta = np.array([-300.0, 0.0, -19800.0]) + rng.normal(0, 200.0, 3)
    omega = rng.normal(0, 0.2, 3)
    vel = np.array([5.0, 0.0, 0.0]) + rng.normal(0, 2.0, 3)
    return np.concatenate((gamma, zeta)), np.concatenate((omega, vel))


def random_ref():
    """A synthetic but kinematically consistent desired state with nonzero ydot_c."""
    gamma_c = rng.uniform(-0.5, 0.5, 3)
    omega_c = rng.normal(0, 0.05, 3)
    y_c = np.concatenate((omega_c, rng.normal(0, 3.0, 3)))
    ydot_c = rng.normal(0, 0.1, 6)
    x_c = np.concatenate((gamma_c, rng.normal(0, 300.0, 3)))
    return dict(x_c=x_c, y_c=y_c, ydot_c=ydot_c, R_c=ny.kin_R(gamma_c),
                Rdot_c=ny.kin_Rdot(gamma_c, omega_c), gamma_c=gamma_c, sigma=1.0)


theta = ny.THETA_TRUE
M = ny.mass_matrix(theta)

# ---------------------------------------------------------------- 0. parameters
report("theta_true vs docs/model.md section 3.2 printed values",
       relerr(theta, [5.0e7, 290034247.2, 290034247.2, -6.0e4, 67196.2, 110663.8, 2.8e5, 8.4e5]),
       1e-12)

# ---------------------------------------------------------------- 1. mass matrix
report("M symmetric", np.max(np.abs(M - M.T)) / np.max(np.abs(M)), 1e-16)
eig = np.linalg.eigvalsh(M)
print(f"     eig(M) = {eig}")
assert np.all(eig > 0), "M not positive definite"
err = max(relerr(M @ a, ny.L_matrix(a) @ theta) for a in rng.normal(size=(100, 6)))
report("M a == L(a) theta (100 random a)", err, 1e-15)

# ---------------------------------------------------------------- 2. T theta == Kirchhoff - Munk + gravity couple
err = 0.0
for _ in range(100):
    x, y = random_state()
    gamma = x[0:3]
    omega, nu = y[0:3], y[3:6]
    My = M @ y
    h, plin = My[0:3], My[3:6]
    N1 = -np.concatenate((np.cross(omega, h) + np.cross(nu, plin), np.cross(omega, plin)))
    m1, m2 = theta[4], theta[5]
    u, v, w = nu
    N1[1] -= -(m1 - m2) * u * w          # remove the Munk moments the paper drops
    N1[2] -= -(m2 - m1) * u * v
    m, g = ny.PARAMS["m"], ny.PARAMS["g"]
    r_g = np.array([ny.PARAMS["x_g"], 0.0, ny.PARAMS["z_g"]])
    weight_body = ny.R_g(gamma).T @ np.array([0.0, 0.0, m * g])
    N2 = np.concatenate((np.cross(r_g, weight_body), np.zeros(3)))
    err = max(err, relerr(ny.T_matrix(gamma, y) @ theta, N1 + N2))
report("T theta == N1 (Kirchhoff w/o Munk) + N2 (100 random states)", err, 1e-13)

# ---------------------------------------------------------------- 3. kinematics
err_inv = err_rd = 0.0
for _ in range(50):
    x, y = random_state()
    gamma, omega = x[0:3], y[0:3]
    err_inv = max(err_inv, np.max(np.abs(ny.kin_P(gamma) @ ny.kin_R(gamma) - np.eye(6))))
    # Rdot vs 6th-order central finite difference along gamma(t) = gamma + t gammadot
    gdot = ny.R_gamma(gamma) @ omega
    hh = 1e-3
    # R_g part: need true rotation motion; use R_g(gamma(t)) with gammadot (first order exact at t=0)
    f = lambda s: ny.kin_R(gamma + s * gdot)  # noqa: E731
    fd = (-f(-3 * hh) + 9 * f(-2 * hh) - 45 * f(-hh) + 45 * f(hh) - 9 * f(2 * hh) + f(3 * hh)) / (60 * hh)
    err_rd = max(err_rd, np.max(np.abs(fd - ny.kin_Rdot(gamma, omega))) / np.max(np.abs(fd)))
report("P R == I", err_inv, 1e-14)
report("Rdot exact vs finite difference", err_rd, 1e-9)

# ---------------------------------------------------------------- 4. regressor identity (docs/model.md section 9.3)
k_p, k_d, k_z, delta = 3.0, 3.0, 10.0, 100.0
err = 0.0
err_dyn = 0.0
for trial in range(200):
    x, y = random_state()
    gamma = x[0:3]
    ref = ny.reference(rng.uniform(0, 300)) if trial % 2 == 0 else random_ref()
    zf1, zf2 = rng.normal(0, 1.0, 6), rng.normal(0, 1.0, 6)
    R, P, Rdot = ny.kin_R(gamma), ny.kin_P(gamma), ny.kin_Rdot(gamma, y[0:3])
    R_c, Rdot_c, y_c, ydot_c = ref["R_c"], ref["Rdot_c"], ref["y_c"], ref["ydot_c"]
    z1 = x - ref["x_c"]
    z2 = R @ y - R_c @ y_c
    b = (k_d - k_z) * zf2 + k_p * zf1 + z2
    Pdot = -P @ Rdot @ P
    H = P.T @ M @ P
    Hdot = Pdot.T @ M @ P + P.T @ M @ Pdot
    C1 = -P.T @ M @ P @ Rdot @ P
    N12 = ny.T_matrix(gamma, y) @ theta
    C2 = (P.T @ M @ P @ Rdot @ P @ (R - R_c) @ y_c
          - P.T @ M @ P @ ((Rdot - Rdot_c) @ y_c + (R - R_c) @ ydot_c)
          - P.T @ (N12 - M @ ydot_c))
    lhs = ny.regressor(x, y, z1, z2, b, ref, k_p, k_d) @ theta
    rhs_ = H @ (k_d * z2 + k_p * z1) + Hdot @ b - C1 @ z2 - C2
    err = max(err, relerr(lhs, rhs_))
    # error dynamics (docs/model.md section 5): H z2dot + C1 z2 + C2 == tau for the plant M ydot = N12 + R^T tau
    tau = rng.normal(0, 1e5, 6)
    ydot = np.linalg.solve(M, N12 + R.T @ tau)
    z2dot = Rdot @ y + R @ ydot - Rdot_c @ y_c - R_c @ ydot_c
    err_dyn = max(err_dyn, relerr(H @ z2dot + C1 @ z2 + C2, tau))
report("regressor identity Y theta == H(kd z2+kp z1)+Hdot b-C1 z2-C2 (200 random)", err, 1e-12)
report("error dynamics H z2dot + C1 z2 + C2 == tau (corrected C2 sign)", err_dyn, 1e-10)

# ---------------------------------------------------------------- 5. reference generator
# helix closed form (docs/model.md section 4)
err = 0.0
for t in (0.0, 17.3, 100.0, 250.0, 299.0):
    r = ny.reference(t)
    err = max(err, np.max(np.abs(r["gamma_c"] - [0.0, math.atan(0.4), -0.01 * t])))
    err = max(err, np.max(np.abs(r["y_c"] - [0.0037139, 0.0, -0.0092848, math.sqrt(29), 0, 0])) / 1e3)
    err = max(err, np.max(np.abs(r["ydot_c"])))
    assert r["sigma"] == -1.0
report("helix closed form (gamma_c, y_c to printed digits, ydot_c = 0)", err, 1e-9)


def general_traj(t):
    """A non-helix test curve with varying speed, curvature and torsion."""
    a, w1, w2 = 300.0, 0.02, 0.013
    z0 = np.array([a * math.sin(w1 * t) + 3 * t + 0.01 * t ** 2, 200 * math.cos(w2 * t),
                   -1.5 * t - 0.002 * t ** 3 / 3 - 20000])
    z1 = np.array([a * w1 * math.cos(w1 * t) + 3 + 0.02 * t, -200 * w2 * math.sin(w2 * t),
                   -1.5 - 0.002 * t ** 2])
    z2 = np.array([-a * w1 ** 2 * math.sin(w1 * t) + 0.02, -200 * w2 ** 2 * math.cos(w2 * t),
                   -0.004 * t])
    z3 = np.array([-a * w1 ** 3 * math.cos(w1 * t), 200 * w2 ** 3 * math.sin(w2 * t), -0.004])
    z4 = np.array([a * w1 ** 4 * math.sin(w1 * t), 200 * w2 ** 4 * math.cos(w2 * t), 0.0])
    return z0, z1, z2, z3, z4


def fd6(f, t, h):
    return (-f(t - 3 * h) + 9 * f(t - 2 * h) - 45 * f(t - h) + 45 * f(t + h)
            - 9 * f(t + 2 * h) + f(t + 3 * h)) / (60 * h)


e_route4 = e_gd = e_od = e_vd = e_Rd = 0.0
for t in (0.0, 5.0, 12.5, 30.0, 47.0):
    r = ny.reference(t, traj=general_traj)
    psi0 = r["gamma_c"][2]
    g = lambda s: ny.reference(s, psi0, general_traj)["gamma_c"]  # noqa: E731
    h = 1e-2
    gdot_fd = fd6(g, t, h)
    e_gd = max(e_gd, relerr(r["gammadot_c"], gdot_fd))
    # route (4): omega_c = R_gamma^-1 gammadot_c, v_c = R_g^T zd
    zd = general_traj(t)[1]
    y4 = np.concatenate((ny.R_gamma_inv(r["gamma_c"]) @ gdot_fd, ny.R_g(r["gamma_c"]).T @ zd))
    e_route4 = max(e_route4, relerr(r["y_c"], y4))
    yc = lambda s: ny.reference(s, psi0, general_traj)["y_c"]  # noqa: E731
    yd_fd = fd6(yc, t, h)
    e_od = max(e_od, relerr(r["ydot_c"][0:3], yd_fd[0:3]))
    e_vd = max(e_vd, relerr(r["ydot_c"][3:6], yd_fd[3:6]))
    Rc = lambda s: ny.reference(s, psi0, general_traj)["R_c"]  # noqa: E731
    e_Rd = max(e_Rd, relerr(r["Rdot_c"], fd6(Rc, t, h)))
report("general curve: gammadot_c vs FD", e_gd, 1e-9)
report("general curve: Frenet-Serret y_c == route (4) y_c", e_route4, 1e-9)
report("general curve: omegadot_c (sdot, kappadot, taudot) vs FD", e_od, 1e-8)
report("general curve: vdot_c vs FD", e_vd, 1e-8)
report("general curve: Rdot_c vs FD", e_Rd, 1e-9)

# ---------------------------------------------------------------- 6. derived start values (docs/model.md section 8)
X0 = ny.initial_state("A")
_, aux0 = ny.controller(0.0, X0, "A")
report("z1(0) == docs/model.md section 8", np.max(np.abs(aux0["z1"] - [0, -0.3805064, 0, -300, -500, 200])), 1e-7)
report("z2(0) == docs/model.md section 8", np.max(np.abs(aux0["z2"] - [0, 0, 0.01, 0, 0, 2])), 1e-12)
zf1_spec = np.array([0, -0.0364869, -1.36986e-4, -28.76712, -47.94521, 19.15068])
report("set A zf1(0) == docs/model.md section 8 (to printed digits)",
       np.max(np.abs(X0[12:18] - zf1_spec) / np.maximum(np.abs(zf1_spec), 1e-3)), 1e-5)
report("b(0) == 0 (initial condition 16)", np.max(np.abs(aux0["b"])), 1e-12)

# ---------------------------------------------------------------- 7. known parameters over 5 s (docs/model.md section 9.4)
t0 = time.perf_counter()
res = ny.simulate("A", t_final_s=5.0, dt_s=1e-3, record_every=100, theta_hat0=ny.THETA_TRUE)
wall = time.perf_counter() - t0
print(f"     (5 s known-parameter run: {wall:.1f} s wall)")
err = np.max(np.abs(res["theta_est"] - theta) / np.abs(theta))
report("known parameters: theta_est == theta_true over 5 s (max rel)", err, 1e-9)
# zf1'' + kd zf1' + kp zf1 = 0 exactly: compare with the analytic solution at t = 5
Xf = res["X_final"]
A2 = np.array([[0.0, 1.0], [-k_p, -k_d]])
w, V = np.linalg.eig(A2)
Phi = (V @ np.diag(np.exp(w * 5.0)) @ np.linalg.inv(V)).real
zf_exact = Phi @ np.vstack((X0[12:18], X0[18:24]))
err = np.max(np.abs(np.vstack((Xf[12:18], Xf[18:24])) - zf_exact)) / np.max(np.abs(zf_exact))
report("known parameters: zf1, zf2 follow zf1''+kd zf1'+kp zf1=0 at t=5", err, 1e-9)

# ---------------------------------------------------------------- 8. b == -H^-1 Yf z_y (docs/model.md section 9.5) on the paper run
for tf in (0.3, 1.0):
    r = ny.simulate("A", t_final_s=tf, dt_s=1e-3, record_every=1000)
    X = r["X_final"]
    _, aux = ny.controller(tf, X, "A")
    x, y, zf1, zf2, Yf, th = ny.unpack(X)
    P = ny.kin_P(x[0:3])
    H = P.T @ M @ P
    z_y = aux["theta_est"] - theta
    report(f"b == -H^-1 Yf z_y at t = {tf} s (paper run, set A)",
           relerr(aux["b"], -np.linalg.solve(H, Yf @ z_y)), 1e-6)

# ---------------------------------------------------------------- 9. closed loop independent of B, N3 (docs/model.md section 9.6)
rA = ny.simulate("A", t_final_s=0.2, dt_s=1e-3, record_every=200)
old = ny.PARAMS["y_p"]
try:
    ny.PARAMS["y_p"] = 3.0
    rB = ny.simulate("A", t_final_s=0.2, dt_s=1e-3, record_every=200)
finally:
    ny.PARAMS["y_p"] = old
e = max(relerr(rA["X_final"][0:12], rB["X_final"][0:12]),
        relerr(rA["X_final"][72:80], rB["X_final"][72:80]))
report("closed-loop states unchanged for y_p = 3 vs 10", e, 1e-12)
assert relerr(rA["u"][-1], rB["u"][-1]) > 1e-6, "u should depend on y_p"

# ---------------------------------------------------------------- 10. RK4 convergence (docs/model.md section 9.8)
T_conv = 0.5
ref_run = ny.simulate("A", t_final_s=T_conv, dt_s=T_conv / 4000, record_every=4000)["X_final"]
errs = []
for n in (250, 500, 1000):
    Xn = ny.simulate("A", t_final_s=T_conv, dt_s=T_conv / n, record_every=n)["X_final"]
    errs.append(np.max(np.abs(Xn[:12] - ref_run[:12]) / (np.abs(ref_run[:12]) + 1.0)))
ratios = [errs[i] / errs[i + 1] for i in range(len(errs) - 1)]
print(f"     RK4 errors (dt = 2e-3, 1e-3, 5e-4): {errs}, ratios {ratios}")
report("RK4 4th-order convergence |log2(ratio) - 4|", max(abs(math.log2(q) - 4) for q in ratios), 0.3)

print(f"\nall {len(RESULTS)} self-checks passed")
