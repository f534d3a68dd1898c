"""The LQR baseline (docs/model.md section 18): configuration, the Rust law against a numpy
evaluation of its formula, the closed loop's eigenvalues against the design's, convergence."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import stratotrack as st

pytest.importorskip("scipy")

SPEED_M_S = 8.0
PLANT = st.AirshipParams(x_g_m=0.0)  # the stratosphere scenario's airship


def _line(heading_rad: float = 0.0, start=(0.0, 0.0, -2.0e4)) -> st.Line:
    v = (SPEED_M_S * math.cos(heading_rad), SPEED_M_S * math.sin(heading_rad), 0.0)
    return st.Line(start_m=start, velocity_m_s=v)


def _scenario(heading_rad: float = 0.0, start=(0.0, 0.0, -2.0e4), **kw) -> st.Scenario:
    return st.Scenario(plant=PLANT, trajectory=_line(heading_rad, start), attitude_mode="level", name="lqr-line", **kw)


@pytest.fixture(scope="module")
def design() -> st.design.LqrDesign:
    return st.lqr_synthesis(_scenario())


def _at_trim(scn: st.Scenario, d: st.design.LqrDesign, heading_rad: float = 0.0, **offsets) -> st.Scenario:
    """``scn`` with the design's controller, started at the trim on the reference (plus offsets)."""
    g = np.array(d.trim.x[:3]) + np.array(offsets.get("gamma", (0.0, 0.0, 0.0)))
    g[2] += heading_rad
    z = np.array(scn.trajectory.start_m) + np.array(offsets.get("zeta", (0.0, 0.0, 0.0)))
    init = st.InitialState(gamma_rad=tuple(g), zeta_m=tuple(z), omega_rad_s=(0.0, 0.0, 0.0),
                           upsilon_m_s=tuple(d.trim.y[3:]))
    return dataclasses.replace(scn, controller=d.controller, initial=init)


# --- configuration ----------------------------------------------------------------------------

def test_config_names_the_bad_entry():
    with pytest.raises(st.ConfigurationError) as e:
        st.LQR(k=np.zeros((6, 11)))
    assert e.value.param == "controller.k[0]"
    k = np.zeros((6, 12))
    k[2, 7] = np.nan
    with pytest.raises(st.ConfigurationError) as e:
        st.LQR(k=k)
    assert e.value.param == "controller.k[2][7]"
    with pytest.raises(st.ConfigurationError) as e:
        st.LQR(k_i=np.zeros((5, 6)))
    assert e.value.param == "controller.k_i" and "6 rows" in e.value.reason
    with pytest.raises(st.ConfigurationError) as e:
        st.LQR(u_ff=(0.0,) * 5)
    assert e.value.param == "controller.u_ff"
    with pytest.raises(st.ConfigurationError) as e:
        st.LQR(gamma_0=(0.0, 2.0, 0.0))
    assert e.value.param == "controller.gamma_0[1]"


def test_toml_round_trip(design):
    scn = _at_trim(_scenario(), design)
    back = st.Scenario.from_toml(scn.to_toml()) if hasattr(st.Scenario, "from_toml") else None
    if back is None:
        import pathlib
        import tempfile
        with tempfile.TemporaryDirectory() as d:
            path = pathlib.Path(d) / "lqr.toml"
            path.write_text(scn.to_toml())
            back = st.load_scenario(path)
    assert back == scn


# --- the law (Rust) against numpy ------------------------------------------------------------

def _r_g(g):
    (sf, cf), (st_, ct), (sp, cp) = [(math.sin(a), math.cos(a)) for a in g]
    rz = np.array([[cp, -sp, 0], [sp, cp, 0], [0, 0, 1]])
    ry = np.array([[ct, 0, st_], [0, 1, 0], [-st_, 0, ct]])
    rx = np.array([[1, 0, 0], [0, cf, -sf], [0, sf, cf]])
    return rz @ ry @ rx


def _r_gamma(g):
    """Euler-angle rates from body rates (docs/model.md section 2)."""
    sf, cf, tt, ct = math.sin(g[0]), math.cos(g[0]), math.tan(g[1]), math.cos(g[1])
    return np.array([[1, sf * tt, cf * tt], [0, cf, -sf], [0, sf / ct, cf / ct]])


def _numpy_error(c: st.LQR, x, y, x_c, xdot_c):
    """e = [e_gamma; e_zeta; e_y] of docs/model.md section 18.1, written out."""
    g0 = np.array(c.gamma_0)
    gc = x_c[:3] + g0
    omega_c = np.linalg.solve(_r_gamma(gc), xdot_c[:3])
    v_c = _r_g(gc).T @ xdot_c[3:]
    psi_c = x_c[2]
    rot = np.array([[math.cos(psi_c), math.sin(psi_c), 0], [-math.sin(psi_c), math.cos(psi_c), 0], [0, 0, 1]])
    return np.concatenate([x[:3] - gc, rot @ (x[3:] - x_c[3:]), y[:3] - omega_c, y[3:] - v_c])


def test_rust_law_equals_numpy_at_random_states():
    rng = np.random.default_rng(3)
    base = st.paper_scenario("ii")  # a helix with a Frenet attitude: gamma_c and omega_c non-zero
    rows = np.array([1.0] * 4 + [1e-5] * 2)[:, None]  # N, and rad for the surfaces
    for _ in range(20):
        c = st.LQR(k=1e2 * rows * rng.standard_normal((6, 12)), k_i=1e1 * rows * rng.standard_normal((6, 6)),
                   u_ff=1e3 * rows[:, 0] * rng.standard_normal(6), gamma_0=(0.1 * rng.standard_normal(), 0.2 * rng.standard_normal(),
                                                               0.1 * rng.standard_normal()))
        init = st.InitialState(gamma_rad=tuple(0.3 * rng.standard_normal(3)),
                               zeta_m=tuple(np.array([-300.0, 0.0, -19800.0]) + 50 * rng.standard_normal(3)),
                               omega_rad_s=tuple(0.02 * rng.standard_normal(3)),
                               upsilon_m_s=tuple(np.array([5.0, 0.0, 0.0]) + rng.standard_normal(3)))
        scn = dataclasses.replace(base, controller=c, initial=init, name="lqr-kat")
        res = st.Simulator(scn).run(t_final_s=1e-3, dt_s=1e-3, record_every=1)
        x, y = res.x[0], res.y[0]
        r = np.zeros((6, 6))
        r[:3, :3], r[3:, 3:] = _r_gamma(x[:3]), _r_g(x[:3])
        xdot_c = r @ y - res.z2[0]
        e = _numpy_error(c, x, y, res.x_ref[0], xdot_c)
        k = np.array(c.k)
        want = np.array(c.u_ff) - k @ e  # s(0) = 0
        scale = np.abs(c.u_ff) + np.abs(k) @ np.abs(e)
        assert np.all(np.abs(res.u[0] - want) <= 1e-12 * scale), (res.u[0] - want) / scale
        # the integral states' derivative is e_x, at a random s too
        state = np.concatenate([x, y, 10 * rng.standard_normal(6)])
        ds = st.model.closed_loop_rhs(scn, 0.0, state)[12:18]
        assert np.all(np.abs(ds - e[:6]) <= 1e-12 * np.maximum(np.abs(e[:6]), 1e-3)), ds - e[:6]


# --- the closed loop's eigenvalues ----------------------------------------------------------

def _closed_loop_jacobian(scn: st.Scenario, t: float, state: np.ndarray) -> np.ndarray:
    n = state.size
    h = np.array([1e-6] * 3 + [1e-3] * 3 + [1e-7] * 3 + [1e-5] * 3 + [1e-3] * (n - 12))
    jac = np.empty((n, n))
    for j in range(n):
        d = np.zeros(n)
        d[j] = h[j]
        jac[:, j] = (st.model.closed_loop_rhs(scn, t, state + d) - st.model.closed_loop_rhs(scn, t, state - d)) / (2 * h[j])
    return jac


@pytest.mark.parametrize("heading_rad, t_s", [(0.0, 0.0), (2.4, 37.0), (-1.3, 500.0)])
def test_closed_loop_eigenvalues_match_the_design(design, heading_rad, t_s):
    start = (120.0, -340.0, -2.0e4)
    scn = _at_trim(_scenario(heading_rad, start), design, heading_rad)
    v = np.array(scn.trajectory.velocity_m_s)
    g = np.array(design.trim.x[:3]) + np.array([0.0, 0.0, heading_rad])
    rot = _r_g((0.0, 0.0, heading_rad))
    state = np.concatenate([g, np.array(start) + v * t_s, design.trim.y[:3], design.trim.y[3:], np.zeros(6)])
    assert np.allclose(rot @ np.array([SPEED_M_S, 0, 0]), v)
    # at the trim on the reference the loop is at rest (but for the motion along the path)
    f = st.model.closed_loop_rhs(scn, t_s, state)
    assert np.abs(f[6:]).max() < 1e-12 and np.allclose(f[3:6], v, rtol=0, atol=1e-9)
    got = np.linalg.eigvals(_closed_loop_jacobian(scn, t_s, state))
    want = design.eigenvalues
    scale = np.abs(want).max()
    for lam in want:
        assert np.abs(got - lam).min() <= 1e-7 * scale, (lam, got)
    for lam in got:
        assert np.abs(want - lam).min() <= 1e-7 * scale, (lam, want)
    # and st.linearize_closed_loop's (its own step rule) agrees
    other = st.linearize_closed_loop(scn, t_s, state).eigenvalues()
    for lam in want:
        assert np.abs(other - lam).min() <= 1e-7 * scale, (lam, other)


def test_design_is_the_riccati_solution(design):
    """K = R^-1 B^T P with P the cost of the closed loop (A - B K)^T P + P (A - B K) = -(Q + K^T R K):
    the optimality condition of the LQR, checked independently of the Riccati solver."""
    from scipy.linalg import solve_continuous_are, solve_continuous_lyapunov

    a, b, q, r, k = design.a_design, design.b_design, design.q, design.r, design.gain
    p = solve_continuous_lyapunov((a - b @ k).T, -(q + k.T @ r @ k))
    assert np.abs(k - np.linalg.solve(r, b.T @ p)).max() <= 1e-9 * np.abs(k).max()
    p_are = solve_continuous_are(a, b, q, r)  # the unscaled solve: the same gain
    assert np.abs(k - np.linalg.solve(r, b.T @ p_are)).max() <= 1e-9 * np.abs(k).max()
    assert np.all(design.eigenvalues.real < 0)
    # the controller carries [K, K_i] and the trim
    assert np.array_equal(np.hstack([design.controller.k, design.controller.k_i]), k)
    assert design.controller.u_ff == tuple(design.trim.u)
    assert design.controller.gamma_0 == tuple(design.trim.x[:3])


def test_design_refuses_bad_weights():
    with pytest.raises(st.ConfigurationError) as e:
        st.lqr_design(_scenario(), q=np.ones(11))
    assert e.value.param == "q"
    with pytest.raises(st.ConfigurationError) as e:
        st.lqr_design(PLANT)
    assert e.value.param == "at"
    with pytest.raises(st.ConfigurationError) as e:  # a trim heading east: not the design's frame
        st.lqr_design(PLANT, at=st.trim(PLANT, st.LevelFlight(SPEED_M_S), heading_rad=1.0))
    assert e.value.param == "at" and "heading north" in e.value.reason
    with pytest.raises(st.TrimError):  # 10 kN propellers cannot fly 40 m/s
        st.lqr_design(_scenario(actuators=st.stratosphere_scenario("ii").actuators), at=40.0)


def test_design_point_options_agree():
    a = st.lqr_synthesis(PLANT, at=SPEED_M_S)
    b = st.lqr_synthesis(PLANT, at=st.LevelFlight(SPEED_M_S))
    c = st.lqr_synthesis(PLANT, at=st.trim(PLANT, st.LevelFlight(SPEED_M_S)))
    d = st.lqr_synthesis(_scenario())  # the reference's speed: 8 m/s
    assert a.controller == b.controller == c.controller == d.controller


# --- the nonlinear run -----------------------------------------------------------------------

def _final_errors(res: st.SimulationResult, t_from_s: float):
    sel = res.t >= t_from_s
    pos = np.linalg.norm(res.z1[sel, 3:], axis=1)
    return float(pos.max()), float(np.abs(res.z1[sel, 2]).max())


def test_converges_from_small_errors(design):
    scn = _at_trim(_scenario(0.7), design, 0.7, gamma=(0.02, 0.03, math.radians(5.0)), zeta=(15.0, -10.0, 5.0))
    res = st.Simulator(scn).run(t_final_s=3000.0, dt_s=0.05, record_every=20)
    assert res.status == "ok"
    e0 = np.linalg.norm(res.z1[0, 3:])
    # the slowest design mode (Re about -1.7e-3 /s) sets the tail
    pos, psi = _final_errors(res, 2500.0)
    assert e0 > 15.0 and pos < 1e-5 and psi < 1e-7, (e0, pos, psi)


def test_runs_with_every_integrator_actuation_and_wind(design):
    base = _at_trim(_scenario(0.3), design, 0.3, zeta=(10.0, 10.0, 0.0))
    act = st.stratosphere_scenario("ii").actuators
    wind = st.Wind(mean_m_s=(0.0, 1.0, 0.0))
    for scn in (base, dataclasses.replace(base, actuators=act), dataclasses.replace(base, wind=wind)):
        fixed = st.Simulator(scn).run(t_final_s=300.0, dt_s=0.05, record_every=100)
        adaptive = st.Simulator(scn).run(t_final_s=300.0, integrator=st.Adaptive(rtol=1e-7, record_dt_s=5.0))
        assert fixed.status == adaptive.status == "ok"
        assert np.allclose(fixed.x[-1, 3:], adaptive.x[-1, 3:], rtol=0, atol=1e-2)
    runs = st.run_batch(st.monte_carlo(base, n=4, seed=2), t_final_s=100.0, dt_s=0.05, record_every=200)
    assert all(r.success for r in runs)


def test_runs_in_a_study(design):
    pytest.importorskip("xarray")
    base = _at_trim(_scenario(), design, zeta=(0.0, 20.0, 0.0))
    u0 = design.controller.u_ff[0]
    ds = st.sweep(base, {"plant.mass_kg": [5.4e4, 5.6e4], "controller.u_ff[0]": [u0, 1.1 * u0]}).run(
        t_final_s=200.0, dt_s=0.05, record_every=100)
    assert dict(ds.sizes)["plant.mass_kg"] == 2 and dict(ds.sizes)["controller.u_ff[0]"] == 2
    final = np.asarray(ds["final_position_error_m"]).ravel()
    assert np.all(final < 20.0), final
