"""Core behaviour through the Python API (issue 2): paper start values, the known-parameter
identity, independence from B and N3, the helix reference, labels and shapes, parity with the
independent numpy implementation."""

import dataclasses
import math

import numpy as np
import pytest

import stratotrack as st
from stratotrack import _core


@pytest.fixture(scope="module")
def paper_a():
    return st.Simulator(st.paper_scenario("ii")).run(t_final_s=100.0, dt_s=1e-3, record_every=100)


def test_shapes_labels_and_time(paper_a):
    r = paper_a
    assert r.t.shape == (1001,) and r.t[0] == 0.0 and r.t[-1] == pytest.approx(100.0, abs=1e-9)
    np.testing.assert_allclose(np.diff(r.t), 0.1, rtol=0, atol=1e-9)
    for name in ("x", "y", "x_ref", "y_ref", "z1", "z2", "u", "tau"):
        assert getattr(r, name).shape == (1001, 6), name
    assert r.theta_est.shape == (1001, 8)
    assert r.state_labels == ("phi", "theta", "psi", "x_n", "y_e", "z_d")
    assert r.rate_labels == ("p", "q", "r", "u", "v", "w")
    assert len(r.theta_labels) == 8
    # z1 is x - x_ref exactly as recorded.
    np.testing.assert_array_equal(r.z1, r.x - r.x_ref)


def test_paper_start_values(paper_a):
    # docs/model.md section 8 derived start values (printed to 7 significant digits).
    np.testing.assert_allclose(paper_a.z1[0], [0, -0.3805064, 0, -300, -500, 200], rtol=2e-7, atol=1e-12)
    np.testing.assert_allclose(paper_a.z2[0], [0, 0, 0.01, 0, 0, 2], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(paper_a.theta_est[0], st.PAPER_THETA_HAT0, rtol=1e-15)


def test_helix_reference_closed_form(paper_a):
    t = paper_a.t
    xr = paper_a.x_ref
    np.testing.assert_allclose(xr[:, 0], 0.0, atol=1e-12)
    np.testing.assert_allclose(xr[:, 1], math.atan(0.4), rtol=0, atol=1e-12)
    np.testing.assert_allclose(xr[:, 2], -0.01 * t, rtol=0, atol=1e-11)
    np.testing.assert_allclose(xr[:, 3], 500 * np.sin(0.01 * t), atol=1e-9)
    np.testing.assert_allclose(xr[:, 4], 500 * np.cos(0.01 * t), atol=1e-9)
    np.testing.assert_allclose(xr[:, 5], -2 * t - 20000, atol=1e-9)
    s = math.sqrt(29)
    want = [s / 1450, 0, -1 / (20 * s), s, 0, 0]  # omega_c = [s tau, 0, sigma s kappa], v_c = [s, 0, 0]
    np.testing.assert_allclose(paper_a.y_ref, np.tile(want, (len(t), 1)), rtol=1e-12, atol=1e-14)


def test_paper_a_converges(paper_a):
    z1 = paper_a.z1
    # After the transient: attitude errors below 1e-3 rad, position error below 2 cm.
    late = paper_a.t >= 20.0
    assert np.abs(z1[late, :3]).max() < 1e-3
    assert np.linalg.norm(z1[late, 3:], axis=1).max() < 0.02
    # Estimates bounded (within a factor 2 of the truth) and finite.
    ratio = paper_a.theta_est / paper_a.theta_true
    assert np.all(np.isfinite(paper_a.theta_est)) and np.all((ratio > 0.5) & (ratio < 2.0))


def test_gain_set_b_converges():
    r = st.Simulator(st.paper_scenario("ii", gains="B")).run(t_final_s=100.0, dt_s=1e-3, record_every=100)
    late = r.t >= 60.0
    assert np.abs(r.z1[late, :3]).max() < 5e-3
    assert np.linalg.norm(r.z1[late, 3:], axis=1).max() < 0.5


def test_known_parameters_keep_estimate_and_filter_dynamics():
    """docs/model.md section 9.4: thetahat(0) = theta_true keeps thetahat + kappa = theta_true and
    zf1'' + k_d zf1' + k_p zf1 = 0 (k_p = k_d = 3, closed form)."""
    base = st.paper_scenario("ii")
    scn = dataclasses.replace(base, theta_hat0=base.plant.theta())
    sim = st.Simulator(scn)
    res = sim.run(t_final_s=20.0, dt_s=1e-3, record_every=100)
    theta = np.asarray(base.plant.theta())
    assert np.abs(res.theta_est / theta - 1).max() < 1e-9
    s = sim.states(5.0, 1e-3)
    t = np.arange(s.shape[0]) * 1e-3
    zf1, zf2 = s[:, 12:18], s[:, 18:24]
    # zf1'' + 3 zf1' + 3 zf1 = 0: roots -1.5 +- i sqrt(3)/2.
    a, w = -1.5, math.sqrt(3) / 2
    c1 = zf1[0]
    c2 = (zf2[0] - a * c1) / w
    e = np.exp(a * t)[:, None]
    exact1 = e * (c1 * np.cos(w * t)[:, None] + c2 * np.sin(w * t)[:, None])
    exact2 = e * ((a * c1 + w * c2) * np.cos(w * t)[:, None] + (a * c2 - w * c1) * np.sin(w * t)[:, None])
    scale = np.abs(zf1[0]).max()
    assert np.abs(zf1 - exact1).max() < 1e-9 * scale
    assert np.abs(zf2 - exact2).max() < 1e-9 * scale


def test_states_independent_of_input_matrix():
    """docs/model.md section 9.6: another y_p (plant and model) leaves every closed-loop state unchanged."""
    base = st.paper_scenario("ii")
    other = dataclasses.replace(base, plant=dataclasses.replace(base.plant, y_p_m=3.0))
    r1 = st.Simulator(base).run(t_final_s=10.0, dt_s=1e-3, record_every=50)
    r2 = st.Simulator(other).run(t_final_s=10.0, dt_s=1e-3, record_every=50)
    np.testing.assert_allclose(r2.x, r1.x, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(r2.theta_est, r1.theta_est, rtol=1e-12)
    assert np.abs(r2.u - r1.u).max() > 1.0  # but the actuator vector differs


def test_parity_with_numpy_yardstick():
    """The Rust core and the independent numpy implementation (benches/numpy_yardstick.py,
    Frenet-Serret route for the reference, the term-by-term regressor of docs/model.md section 6.3) agree to
    round-off on a short run (observed ~1e-14 relative)."""
    ny = pytest.importorskip("numpy_yardstick")
    ref = ny.simulate(gains="A", t_final_s=0.5, dt_s=1e-3, record_every=50)
    res = st.Simulator(st.paper_scenario("ii")).run(t_final_s=0.5, dt_s=1e-3, record_every=50)
    for name in ("x", "y", "z1", "z2", "theta_est", "u", "tau"):
        a, b = getattr(res, name), ref[name]
        scale = np.abs(b).max(axis=0) + 1e-300
        err = (np.abs(a - b) / scale).max()
        assert err < 1e-12, f"{name}: relative deviation {err:e}"


def test_dataframe_export(paper_a):
    pd = pytest.importorskip("pandas")
    df = paper_a.to_dataframe()
    assert isinstance(df, pd.DataFrame) and len(df) == paper_a.n
    assert df.index.name == "t"
    np.testing.assert_array_equal(df["z1.x_n"].to_numpy(), paper_a.z1[:, 3])
    np.testing.assert_array_equal(df["theta_est.I_x"].to_numpy(), paper_a.theta_est[:, 0])
    assert "actuators.F_1" in df.columns


def test_actuators_remark3(paper_a):
    u, a = paper_a.u, paper_a.actuators
    np.testing.assert_allclose(a[:, 0], np.hypot(u[:, 0], u[:, 2]), rtol=1e-15)
    np.testing.assert_allclose(a[:, 1], np.hypot(u[:, 1], u[:, 3]), rtol=1e-15)
    np.testing.assert_allclose(a[:, 2], np.arctan2(u[:, 2], u[:, 0]), rtol=1e-15)
    np.testing.assert_allclose(a[:, 3], np.arctan2(u[:, 3], u[:, 1]), rtol=1e-15)
    np.testing.assert_array_equal(a[:, 4:], u[:, 4:])


def test_bad_run_arguments():
    sim = st.Simulator()
    with pytest.raises(st.ConfigurationError, match="dt_s"):
        sim.run(t_final_s=1.0, dt_s=0.0)
    with pytest.raises(st.ConfigurationError, match="record_every"):
        sim.run(t_final_s=1.0, dt_s=1e-3, record_every=0)
    with pytest.raises(ValueError, match="t_final_s"):
        sim.run(t_final_s=1.0005, dt_s=1e-3)
    with pytest.raises(st.ConfigurationError, match="controller.delta"):
        st.Scenario(controller=st.AdaptiveGains(k_p=3, k_d=3, k_z=10, delta=0.1))


def test_timing_helpers_time_runs_and_name_a_bad_repeat_count():
    sim = st.Simulator(st.paper_scenario("ii"))
    rk4 = st.RK4(dt_s=1e-3).to_config(100)
    adaptive = st.Adaptive(rtol=1e-6).to_config(0.1, [sim.n_states])
    for integrator in (rk4, adaptive):
        assert 0.0 < _core.time_run(sim._core, integrator, 0.5, 2) < 10.0
        for bad in (0, 1001):
            with pytest.raises(st.ConfigurationError, match="repeats = "):
                _core.time_run(sim._core, integrator, 0.5, bad)
