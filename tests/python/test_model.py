"""stratotrack.model: the model's pieces as functions of AirshipParams (docs/model.md sections 2,
3, 10, 11), computed by the Rust core.

Oracles: the independent numpy yardstick (benches/numpy_yardstick.py, whose functions take a
parameter dict, so perturbed parameters are compared too), dense numpy forms written here from
docs/model.md (Kirchhoff's equations from the momenta for T theta, the air-relative plant of
section 11), the yardstick's closed-loop right-hand sides (I&I, CE) and a finite difference of
a simulated trajectory. Batches equal loops over single calls bit for bit; a zero wind equals
still air bit for bit.
"""

import dataclasses
import math
import os
import sys

import numpy as np
import pytest

import stratotrack as st
from stratotrack import _core
from stratotrack import model as sm

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "benches"))
import numpy_yardstick as ny  # noqa: E402

PAPER = st.AirshipParams()
#: every field moved off the paper's value (coefficients differ per index, so a swapped index fails)
PERTURBED = st.AirshipParams(
    mass_kg=6.1e4, volume_m3=7.0e5, rho_kg_m3=0.081, x_g_m=3.0, z_g_m=12.0, x_p_m=5.5, y_p_m=8.0, z_p_m=35.0,
    i_x_kg_m2=4.6e7, i_y_kg_m2=3.1e8, i_z_kg_m2=2.7e8, i_xz_kg_m2=-9e4, xi_rad=0.4, k=(0.15, 0.8, 0.5),
    c_l1=2.1e4, c_m=(7.1e4, 8.0e4, 6.5e4, 7.9e4), c_n=(7.5e4, 6.9e4, 8.2e4, 7.3e4), c_x=(610.0, 700.0),
    c_y=(640.0, 690.0, 600.0, 710.0), c_z=(680.0, 620.0, 660.0, 605.0), g_m_s2=9.79,
)
PARAMS = pytest.mark.parametrize("p", [PAPER, PERTURBED], ids=["paper", "perturbed"])
RTOL = 1e-12


def yardstick_params(p):
    """The yardstick's parameter dict of an AirshipParams."""
    d = dict(m=p.mass_kg, Vol=p.volume_m3, rho=p.rho_kg_m3, x_g=p.x_g_m, z_g=p.z_g_m, x_p=p.x_p_m, y_p=p.y_p_m,
             z_p=p.z_p_m, I_x=p.i_x_kg_m2, I_y=p.i_y_kg_m2, I_z=p.i_z_kg_m2, I_xz=p.i_xz_kg_m2, xi=p.xi_rad,
             k1=p.k[0], k2=p.k[1], k3=p.k[2], C_l1=p.c_l1, g=p.g_m_s2)
    for name, vals in (("m", p.c_m), ("n", p.c_n), ("x", p.c_x), ("y", p.c_y), ("z", p.c_z)):
        d.update({f"C_{name}{i + 1}": v for i, v in enumerate(vals)})
    return d


def close(a, b, rtol=RTOL):
    """Normwise relative agreement (the largest deviation over the largest entry)."""
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape, (a.shape, b.shape)
    err = np.abs(a - b).max() / max(np.abs(b).max(), 1e-300)
    assert err <= rtol, f"relative deviation {err:e}\n{a}\n{b}"


def random_states(n, seed=1):
    """Attitudes, positions, body velocities (every quadrant of alpha, beta) and inputs."""
    rng = np.random.default_rng(seed)
    gamma = rng.uniform([-1.0, -1.2, -4.0], [1.0, 1.2, 4.0], (n, 3))
    zeta = rng.uniform([-1e3, -1e3, -2.1e4], [1e3, 1e3, -1.9e4], (n, 3))
    omega = rng.uniform(-0.05, 0.05, (n, 3))
    ups = rng.uniform(-20.0, 20.0, (n, 3))
    ups[: n // 2, 0] = np.abs(ups[: n // 2, 0]) + 2.0  # half of them flying forwards
    u = rng.uniform([-2e4, -2e4, -2e4, -2e4, -0.3, -0.3], [2e4, 2e4, 2e4, 2e4, 0.3, 0.3], (n, 6))
    return np.hstack([gamma, zeta]), np.hstack([omega, ups]), u


def kirchhoff(p, gamma, y, munk):
    """T(gamma, y) theta from its definition (docs/model.md section 3.4): Kirchhoff's N1 from the
    momenta M y (minus the Munk moment unless asked for) plus the moment of the weight at the CG."""
    th = np.array(p.theta())
    hp = ny.mass_matrix(th) @ y
    om, nu = y[:3], y[3:]
    n1 = np.concatenate([-(np.cross(om, hp[:3]) + np.cross(nu, hp[3:])), -np.cross(om, hp[3:])])
    if not munk:
        n1[1] += (th[4] - th[5]) * nu[0] * nu[2]
        n1[2] += (th[5] - th[4]) * nu[0] * nu[1]
    weight = ny.R_g(gamma).T @ np.array([0.0, 0.0, p.mass_kg * p.g_m_s2])
    return n1 + np.concatenate([np.cross([p.x_g_m, 0.0, p.z_g_m], weight), np.zeros(3)])


# ---------------------------------------------------------------------------------------------
# the pieces against the yardstick and the dense oracles
# ---------------------------------------------------------------------------------------------
@PARAMS
def test_mass_matrix_equals_yardstick_and_L_of_a(p):
    m = sm.mass_matrix(p)
    assert m.shape == (6, 6)
    th = ny.theta_from_params(yardstick_params(p))
    close(np.array(p.theta()), th)
    close(m, ny.mass_matrix(th))
    assert np.array_equal(m, m.T)
    assert np.linalg.eigvalsh(m).min() > 0.0
    for a in np.random.default_rng(3).normal(size=(20, 6)):
        close(m @ a, ny.L_matrix(a) @ th)


@PARAMS
def test_coriolis_gravity_equals_yardstick_and_kirchhoff(p):
    x, y, _ = random_states(50)
    th = np.array(p.theta())
    for munk in (False, True):
        tt, t = sm.coriolis_gravity(p, x[:, :3], y, munk=munk, matrix=True)
        assert tt.shape == (50, 6) and t.shape == (50, 6, 8)
        for i in range(50):
            if not munk:
                want_t = ny.T_matrix(x[i, :3], y[i], g=p.g_m_s2)
                close(t[i], want_t)
                close(tt[i], want_t @ ny.theta_from_params(yardstick_params(p)))
            close(tt[i], kirchhoff(p, x[i, :3], y[i], munk))
            close(tt[i], t[i] @ th)
    # the default is the paper's T theta, without the matrix
    assert np.array_equal(sm.coriolis_gravity(p, x[0, :3], y[0]), sm.coriolis_gravity(p, x[:1, :3], y[:1])[0])


@PARAMS
def test_aero_and_input_matrix_equal_yardstick(p):
    _, y, _ = random_states(200)
    yp = yardstick_params(p)
    n3, q = sm.aero(p, y)
    b = sm.input_matrix(p, q)
    assert n3.shape == (200, 6) and q.shape == (200,) and b.shape == (200, 6, 6)
    for i in range(200):
        close(n3[i], ny.aero(y[i], yp))
        close(q[i], ny.dynamic_pressure(y[i], yp))
        close(b[i], ny.B_matrix(y[i], yp))
    # straight flight: drag only; zero airspeed: no force and Q = 0, B singular
    n3, q = sm.aero(p, [0, 0, 0, 5.0, 0, 0])
    assert q.shape == () and n3[[0, 1, 2, 4, 5]].tolist() == [0.0] * 5 and n3[3] < 0
    n3, q = sm.aero(p, np.zeros(6))
    assert float(q) == 0.0 and not n3.any()
    assert abs(np.linalg.det(sm.input_matrix(p, 0.0))) < 1e-6


def test_actuator_conversions_match_remark3_and_invert():
    _, _, u = random_states(100)
    a = sm.u_to_actuators(u)
    np.testing.assert_array_equal(a, _core.actuators(np.ascontiguousarray(u)))
    np.testing.assert_allclose(a[:, 0], np.hypot(u[:, 0], u[:, 2]), rtol=1e-15)
    np.testing.assert_allclose(a[:, 3], np.arctan2(u[:, 3], u[:, 1]), rtol=1e-15)
    np.testing.assert_array_equal(a[:, 4:], u[:, 4:])
    back = sm.actuators_to_u(a)
    close(back, u, rtol=1e-14)
    f1, mu1 = 1200.0, 0.4
    want = [f1 * math.cos(mu1), 800.0 * math.cos(-2.0), f1 * math.sin(mu1), 800.0 * math.sin(-2.0), 0.1, -0.2]
    close(sm.actuators_to_u([f1, 800.0, mu1, -2.0, 0.1, -0.2]), want, rtol=1e-15)


@PARAMS
def test_plant_rhs_still_air_equals_yardstick(p):
    x, y, u = random_states(100)
    yp = yardstick_params(p)
    th = ny.theta_from_params(yp)
    m = ny.mass_matrix(th)
    xdot, ydot = sm.plant_rhs(p, x, y, u)
    for i in range(100):
        g = x[i, :3]
        close(xdot[i], ny.kin_R(g) @ y[i])
        f = ny.T_matrix(g, y[i], g=p.g_m_s2) @ th + ny.aero(y[i], yp) + ny.B_matrix(y[i], yp) @ u[i]
        close(ydot[i], np.linalg.solve(m, f))
    # with the Munk moment: T theta of Kirchhoff's equations
    _, ydot_munk = sm.plant_rhs(p, x, y, u, munk=True)
    for i in range(0, 100, 7):
        f = kirchhoff(p, x[i, :3], y[i], True) + ny.aero(y[i], yp) + ny.B_matrix(y[i], yp) @ u[i]
        close(ydot_munk[i], np.linalg.solve(m, f))


def air_relative_oracle(p, x, y_r, u, w, wdot):
    """docs/model.md section 11 written out: zetadot = R_g v_r + w; M ydot_r = T(gamma, y_r) theta
    + N3(y_r) + B(Q_r) u + G_w, G_w = [-(m r_G) x (R_g^T wdot); 0]."""
    yp = yardstick_params(p)
    th = ny.theta_from_params(yp)
    g = x[:3]
    xdot = ny.kin_R(g) @ y_r + np.concatenate([np.zeros(3), w])
    a_w = ny.R_g(g).T @ wdot
    g_w = np.concatenate([-np.cross([th[6], 0.0, th[7]], a_w), np.zeros(3)])
    f = ny.T_matrix(g, y_r, g=p.g_m_s2) @ th + ny.aero(y_r, yp) + ny.B_matrix(y_r, yp) @ u + g_w
    return xdot, np.linalg.solve(ny.mass_matrix(th), f)


@PARAMS
def test_plant_rhs_with_wind_is_the_air_relative_plant(p):
    x, y_r, u = random_states(30, seed=5)
    mean, shear, h_ref = np.array([4.0, -3.0, 0.5]), np.array([1e-3, -2e-3, 5e-4]), 2.0e4
    terms = ((0, 0.8, 0.05, 0.3), (1, -0.5, 0.11, 1.0), (2, 0.2, 0.3, -0.7))
    wind = st.Wind(mean_m_s=tuple(mean), shear_per_m=tuple(shear), h_ref_m=h_ref, turbulence=st.WindSinusoids(terms))
    t = 12.5
    xdot, ydot = sm.plant_rhs(p, x, y_r, u, wind=wind, t=t)
    turb, turb_rate = np.zeros(3), np.zeros(3)
    for axis, amp, om, ph in terms:
        turb[axis] += amp * math.sin(om * t + ph)
        turb_rate[axis] += amp * om * math.cos(om * t + ph)
    for i in range(30):
        w = mean + shear * (-x[i, 5] - h_ref) + turb
        zetadot = ny.R_g(x[i, :3]) @ y_r[i, 3:] + w
        wdot = turb_rate - shear * zetadot[2]
        want_x, want_y = air_relative_oracle(p, x[i], y_r[i], u[i], w, wdot)
        close(xdot[i], want_x)
        close(ydot[i], want_y)
    # a constant uniform wind: the still-air dynamics in y_r, the position drifting with the wind
    calm_x, calm_y = sm.plant_rhs(p, x, y_r, u)
    xd, yd = sm.plant_rhs(p, x, y_r, u, wind=st.Wind(mean_m_s=tuple(mean)), t=t)
    close(yd, calm_y)
    close(xd - calm_x, np.tile(np.concatenate([np.zeros(3), mean]), (30, 1)))


def test_zero_wind_is_still_air_bit_for_bit():
    x, y, u = random_states(40, seed=7)
    still = sm.plant_rhs(PERTURBED, x, y, u)
    for wind in (st.Wind(), st.Wind(h_ref_m=1.0e4), st.Wind(turbulence=st.WindSinusoids(()))):
        for t in (0.0, 3.7):
            got = sm.plant_rhs(PERTURBED, x, y, u, wind=wind, t=t)
            np.testing.assert_array_equal(got.xdot, still.xdot)
            np.testing.assert_array_equal(got.ydot, still.ydot)


# ---------------------------------------------------------------------------------------------
# batches
# ---------------------------------------------------------------------------------------------
def test_batches_equal_single_calls_bit_for_bit():
    x, y, u = random_states(25, seed=11)
    p = PERTURBED
    wind = st.Wind(mean_m_s=(3.0, 1.0, 0.0), shear_per_m=(1e-3, 0.0, 0.0), turbulence=st.WindSinusoids(((0, 0.5, 0.1, 0.2),)))
    tt, t = sm.coriolis_gravity(p, x[:, :3], y, munk=True, matrix=True)
    n3, q = sm.aero(p, y)
    b = sm.input_matrix(p, q)
    a = sm.u_to_actuators(u)
    uu = sm.actuators_to_u(a)
    xdot, ydot = sm.plant_rhs(p, x, y, u, wind=wind, t=2.0)
    for i in range(25):
        tt1, t1 = sm.coriolis_gravity(p, x[i, :3], y[i], munk=True, matrix=True)
        assert np.array_equal(tt1, tt[i]) and np.array_equal(t1, t[i])
        n31, q1 = sm.aero(p, y[i])
        assert np.array_equal(n31, n3[i]) and np.array_equal(q1, q[i])
        assert np.array_equal(sm.input_matrix(p, float(q[i])), b[i])
        assert np.array_equal(sm.u_to_actuators(u[i]), a[i])
        assert np.array_equal(sm.actuators_to_u(a[i]), uu[i])
        xd1, yd1 = sm.plant_rhs(p, x[i], y[i], u[i], wind=wind, t=2.0)
        assert np.array_equal(xd1, xdot[i]) and np.array_equal(yd1, ydot[i])
    # an unbatched argument is used for every row
    xd_b, yd_b = sm.plant_rhs(p, x, y, u[3], wind=wind, t=2.0)
    for i in (0, 9, 24):
        xd1, yd1 = sm.plant_rhs(p, x[i], y[i], u[3], wind=wind, t=2.0)
        assert np.array_equal(xd_b[i], xd1) and np.array_equal(yd_b[i], yd1)
    # non-contiguous input and an empty batch
    assert np.array_equal(sm.aero(p, np.asfortranarray(y)).N3, n3)
    assert sm.plant_rhs(p, np.zeros((0, 6)), np.zeros((0, 6)), np.zeros((0, 6))).ydot.shape == (0, 6)


# ---------------------------------------------------------------------------------------------
# the closed loop
# ---------------------------------------------------------------------------------------------
def to_yardstick_layout(s):
    """Documented layout (Yf column-major) -> the yardstick's (Yf row-major)."""
    out = s.copy()
    out[24:72] = s[24:72].reshape(8, 6).T.reshape(-1)
    return out


def perturbed_adaptive_state(sim, seed):
    rng = np.random.default_rng(seed)
    s = sim.states(0.2, 1e-2)[-1].copy()
    s[:12] += rng.normal(scale=[0.05, 0.05, 0.1, 5, 5, 5, 0.01, 0.01, 0.01, 0.5, 0.3, 0.3])
    yf = s[24:72].reshape(8, 6).T  # (6, 8)
    yf += rng.normal(scale=1e-2 * (np.abs(yf) + 1.0))
    yf[3:, :4] = 0.0  # the structural zeros
    s[24:72] = yf.T.reshape(-1)
    s[72:80] *= 1.0 + 0.05 * rng.normal(size=8)
    return s


def test_closed_loop_rhs_equals_yardstick_ii():
    scn = st.paper_scenario("ii")
    sim = st.Simulator(scn)
    for seed, t in ((1, 0.0), (2, 3.3), (3, 40.0)):
        s = perturbed_adaptive_state(sim, seed)
        got = sm.closed_loop_rhs(scn, t, s)
        want = ny.rhs(t, to_yardstick_layout(s), psi_prev=s[2], gains="A")
        got_ys = to_yardstick_layout(got)
        for lo, hi in ((0, 6), (6, 12), (12, 18), (18, 24), (24, 72), (72, 80)):
            close(got_ys[lo:hi], want[lo:hi], rtol=1e-11)


def test_closed_loop_rhs_equals_yardstick_ce():
    scn = st.paper_scenario("ce")
    rng = np.random.default_rng(4)
    s = st.Simulator(scn).states(0.1, 1e-2)[-1]
    s[:12] += rng.normal(scale=[0.05, 0.05, 0.1, 5, 5, 5, 0.01, 0.01, 0.01, 0.5, 0.3, 0.3])
    got = sm.closed_loop_rhs(scn, 2.0, s)
    want = ny.ce_controller(2.0, s, "tuned", s[2], np.array(scn.theta_hat0))[0]
    for lo, hi in ((0, 6), (6, 12), (12, 20)):
        close(got[lo:hi], want[lo:hi], rtol=1e-11)


#: the blocks of the documented layout: x, y, then the controller's (docs/model.md section 1.1)
BLOCKS = {
    "ii": ((0, 6), (6, 12), (12, 18), (18, 24), (24, 72), (72, 80)),
    "pid": ((0, 6), (6, 12), (12, 18)),
    "ce": ((0, 6), (6, 12), (12, 20)),
}


@pytest.mark.parametrize("kind", ["ii", "pid", "ce"])
def test_closed_loop_rhs_is_the_derivative_of_a_run(kind):
    """A 5-point central difference of a simulated trajectory (RK4, dt = 0.5 ms) equals the
    loop's right-hand side at its states, block by block (truncation O(dt^4); observed 1e-10 to
    3e-7 relative, the worst in the first steps of the PID and CE transients and where the
    difference quotient's round-off on values of 3e8, thetahat, meets small rates)."""
    scn = st.paper_scenario(kind)
    dt = 5e-4
    s = st.Simulator(scn).states(0.03, dt)
    assert sm.closed_loop_rhs(scn, 0.0, s[0]).shape == s[0].shape
    for i in range(2, len(s) - 2, 7):
        fd = (s[i - 2] - 8 * s[i - 1] + 8 * s[i + 1] - s[i + 2]) / (12 * dt)
        f = sm.closed_loop_rhs(scn, i * dt, s[i])
        for lo, hi in BLOCKS[kind]:
            err = np.abs(fd[lo:hi] - f[lo:hi]).max() / np.abs(f[lo:hi]).max()
            assert err < 1e-6, (kind, i, lo, err)


def test_open_loop_closed_loop_rhs_is_plant_rhs_bit_for_bit():
    u_trim = (2e3, 2e3, -1e3, -1e3, 0.05, -0.02)
    x, y, _ = random_states(10, seed=13)
    for wind in (None, st.Wind(mean_m_s=(3.0, -2.0, 0.0), shear_per_m=(1e-3, 0.0, 0.0),
                                turbulence=st.WindSinusoids(((1, 0.4, 0.2, 0.1),)))):
        scn = st.Scenario(plant=PERTURBED, controller=st.OpenLoop(u_trim=u_trim), wind=wind,
                          trajectory=st.Line(velocity_m_s=(5.0, 0.0, 0.0)), attitude_mode="level")
        states = np.hstack([x, y])
        got = sm.closed_loop_rhs(scn, 1.5, states)
        want = sm.plant_rhs(PERTURBED, x, y, u_trim, wind=wind, t=1.5)
        np.testing.assert_array_equal(got[:, :6], want.xdot)
        np.testing.assert_array_equal(got[:, 6:], want.ydot)
        for i in range(10):
            np.testing.assert_array_equal(sm.closed_loop_rhs(scn, 1.5, states[i]), got[i])


# ---------------------------------------------------------------------------------------------
# bad inputs
# ---------------------------------------------------------------------------------------------
class raises:
    """``pytest.raises(ConfigurationError)`` whose error names ``param``."""

    def __init__(self, param):
        self.param = param

    def __enter__(self):
        self.ctx = pytest.raises(st.ConfigurationError)
        self.info = self.ctx.__enter__()
        return self.info

    def __exit__(self, *exc):
        out = self.ctx.__exit__(*exc)
        assert self.info.value.param == self.param, (self.info.value.param, str(self.info.value))
        return out


def test_bad_inputs_name_the_argument_and_its_shape():
    p = PAPER
    with raises("y") as e:
        sm.coriolis_gravity(p, np.zeros(3), np.zeros(5))
    assert "(5,)" in str(e.value) and "(n, 6)" in str(e.value)
    with raises("y_air"):
        sm.aero(p, np.zeros((2, 3, 6)))
    with raises("gamma"):
        sm.coriolis_gravity(p, np.zeros(6), np.zeros(6))
    with raises("Q"):
        sm.input_matrix(p, np.zeros((2, 2)))
    with raises("u"):
        sm.u_to_actuators(np.zeros(7))
    with raises("a"):
        sm.actuators_to_u([[1.0, 2.0]])
    with raises("x"):
        sm.plant_rhs(p, np.zeros(4), np.zeros(6), np.zeros(6))
    with raises("u") as e:  # batch sizes differ
        sm.plant_rhs(p, np.zeros((3, 6)), np.zeros((3, 6)), np.zeros((4, 6)))
    assert "4" in str(e.value) and "x" in str(e.value)
    with raises("y"):
        sm.plant_rhs(p, np.zeros(6), "abc", np.zeros(6))
    with raises("y"):
        sm.plant_rhs(p, np.zeros(6), np.zeros(6) * 1j, np.zeros(6))
    with raises("p"):
        sm.mass_matrix(st.paper_scenario("ii"))
    with raises("p"):
        sm.mass_matrix(p.to_config())
    with raises("wind"):
        sm.plant_rhs(p, np.zeros(6), np.zeros(6), np.zeros(6), wind=(1.0, 0.0, 0.0))
    with raises("t"):
        sm.plant_rhs(p, np.zeros(6), np.zeros(6), np.zeros(6), t=float("nan"))
    with raises("munk"):
        sm.coriolis_gravity(p, np.zeros(3), np.zeros(6), munk="yes")
    with raises("wind.turbulence.v_ref_m_s"):
        sm.plant_rhs(p, np.zeros(6), np.zeros(6), np.zeros(6), wind=st.Wind(turbulence=st.Dryden()))
    # a mass matrix that is not positive definite (caught by the core's check only)
    bad = dataclasses.replace(p, z_g_m=1e4)
    with pytest.raises(st.ConfigurationError, match="positive definite"):
        sm.mass_matrix(bad)


def test_bad_closed_loop_states():
    scn = st.paper_scenario("ii")
    s = st.Simulator(scn).states(0.0, 1e-3)[0]
    with raises("state") as e:
        sm.closed_loop_rhs(scn, 0.0, s[:68])
    assert "(68,)" in str(e.value) and "80" in str(e.value)
    bad = s.copy()
    bad[24 + 6 * 0 + 3] = 1.0  # Yf[3, 0], structurally zero
    with raises("state[27]"):
        sm.closed_loop_rhs(scn, 0.0, bad)
    with raises("t"):
        sm.closed_loop_rhs(scn, float("inf"), s)
    with raises("psi_c_near"):
        sm.closed_loop_rhs(scn, 0.0, s, psi_c_near=float("nan"))
    with raises("psi_c_near"):
        sm.closed_loop_rhs(scn, 0.0, s, psi_c_near="north")
    with raises("t"):
        sm.closed_loop_rhs(scn, "0", s)
    with raises("scenario"):
        sm.closed_loop_rhs(st.Simulator(scn), 0.0, s)
    # zero airspeed with a model that differs from the plant: B_model is singular, the wrench
    # command cannot be realised
    mismatched = dataclasses.replace(scn, model=dataclasses.replace(scn.plant, rho_kg_m3=0.08))
    stopped = s.copy()
    stopped[9:12] = 0.0
    with pytest.raises(st.SingularityError):
        sm.closed_loop_rhs(mismatched, 0.0, stopped)


def test_closed_loop_rhs_reference_heading_branch():
    """The reference heading is taken on the 2 pi branch nearest psi_c_near (default: the
    state's psi): another branch moves z1's heading entry by 2 pi, and so d zf1 / dt."""
    scn = st.paper_scenario("ii")
    s = st.Simulator(scn).states(0.1, 1e-2)[-1]
    f = sm.closed_loop_rhs(scn, 0.1, s)
    np.testing.assert_array_equal(sm.closed_loop_rhs(scn, 0.1, s, psi_c_near=s[2]), f)
    g = sm.closed_loop_rhs(scn, 0.1, s, psi_c_near=s[2] + 2 * math.pi)
    assert g[14] - f[14] == pytest.approx(-2 * math.pi, rel=1e-12)
    np.testing.assert_array_equal(g[:6], f[:6])  # the kinematics do not see the reference
    assert np.abs(g[6:12] - f[6:12]).max() > 1e-3  # the controller does (k_p z1 in its law)


@pytest.mark.parametrize("windy", [False, True])
def test_plant_rhs_is_the_derivative_of_an_open_loop_run(windy):
    """plant_rhs at the states of an open-loop run (input held, RK4, dt = 1 ms) equals a 5-point
    central difference of the run, in still air and in a sheared, turbulent wind (observed 2e-10;
    leaving out the turbulence gives 6e-2)."""
    u_trim = (3e3, 1e3, -2e3, 5e2, 0.1, -0.05)
    wind = st.Wind(mean_m_s=(4.0, -1.0, 0.0), shear_per_m=(2e-3, 0.0, 0.0),
                   turbulence=st.WindSinusoids(((0, 0.6, 0.5, 0.2), (2, 0.3, 0.8, 1.0)))) if windy else None
    scn = st.Scenario(plant=PERTURBED, controller=st.OpenLoop(u_trim=u_trim), wind=wind,
                      trajectory=st.Line(velocity_m_s=(5.0, 0.0, 0.0)), attitude_mode="level",
                      initial=st.InitialState(omega_rad_s=(0.01, -0.02, 0.03), upsilon_m_s=(6.0, 0.5, -0.3)))
    dt = 1e-3
    s = st.Simulator(scn).states(0.5, dt)
    for i in range(2, len(s) - 2, 60):
        fd = (s[i - 2] - 8 * s[i - 1] + 8 * s[i + 1] - s[i + 2]) / (12 * dt)
        xdot, ydot = sm.plant_rhs(PERTURBED, s[i, :6], s[i, 6:12], u_trim, wind=wind, t=i * dt)
        for got, want in ((xdot[:3], fd[:3]), (xdot[3:], fd[3:6]), (ydot, fd[6:12])):
            err = np.abs(got - want).max() / np.abs(got).max()
            assert err < 1e-7, (i, err)
