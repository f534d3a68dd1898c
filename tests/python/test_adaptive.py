"""The adaptive integrator from Python: API, agreement with RK4, counters, batch determinism,
configuration errors, the CLI flag."""

import math

import numpy as np
import pytest
import stratotrack as st
from stratotrack.errors import ConfigurationError


@pytest.fixture(scope="module")
def sim():
    return st.Simulator(st.paper_scenario("ii"))


def test_rk4_integrator_equals_dt_s_call(sim):
    a = sim.run(t_final_s=2.0, dt_s=1e-3, record_every=100)
    b = sim.run(t_final_s=2.0, record_every=100, integrator=st.RK4(dt_s=1e-3))
    np.testing.assert_array_equal(a.x, b.x)
    assert b.integrator == "rk4"
    assert b.step_stats == {"accepted": 2000, "rejected": 0, "rhs_evals": 8000}


def test_adaptive_agrees_with_fine_rk4(sim):
    """10 s, rtol 1e-8: positions within 2e-7 m of RK4 at dt = 2.5e-4 s (Rust test measured
    2.8e-9 m over 20 s); same sample grid (record_dt_s = 0.1 s)."""
    fine = sim.run(t_final_s=10.0, dt_s=2.5e-4, record_every=400)
    res = sim.run(t_final_s=10.0, integrator=st.Adaptive(rtol=1e-8, record_dt_s=0.1))
    assert res.integrator == "adaptive"
    np.testing.assert_allclose(res.t, fine.t, rtol=0, atol=1e-12)
    assert np.max(np.abs(res.x[:, 3:] - fine.x[:, 3:])) < 2e-7
    s = res.step_stats
    assert s["rhs_evals"] == 6 * (s["accepted"] + s["rejected"]) + 2
    assert 100 < s["accepted"] < 5000
    assert res.to_dataframe().shape[0] == 101


def test_record_dt_defaults_to_dt_times_record_every(sim):
    res = sim.run(t_final_s=1.0, dt_s=1e-3, record_every=50, integrator=st.Adaptive(rtol=1e-6))
    assert res.n == 21 and res.dt_s * res.record_every == pytest.approx(0.05)


def test_step_history(sim):
    res = sim.run(t_final_s=5.0, integrator=st.Adaptive(rtol=1e-8, keep_steps=True))
    assert len(res.step_t) == res.step_stats["accepted"] == len(res.step_h)
    assert res.step_t[-1] == 5.0
    assert math.isclose(res.step_h.sum(), 5.0, rel_tol=1e-12)


def test_explicit_atol_scalar_and_vector(sim):
    a = sim.run(t_final_s=1.0, integrator=st.Adaptive(rtol=1e-8, atol=1e-6))
    default = st.Adaptive.default_atol(sim, 1e-8)
    assert default.shape == (sim.n_states,)
    b = sim.run(t_final_s=1.0, integrator=st.Adaptive(rtol=1e-8, atol=tuple(default)))
    c = sim.run(t_final_s=1.0, integrator=st.Adaptive(rtol=1e-8))
    np.testing.assert_array_equal(b.x, c.x)
    assert a.step_stats != c.step_stats


@pytest.mark.parametrize("kwargs, param", [
    ({"rtol": 0.0}, "rtol"),
    ({"rtol": -1e-6}, "rtol"),
    ({"rtol": float("nan")}, "rtol"),
    ({"rtol": 1e-20}, "rtol"),
    ({"atol": -1.0}, "atol"),
    ({"atol": (1e-6, float("nan"))}, "atol[1]"),
    ({"record_dt_s": 0.0}, "record_dt_s"),
    ({"h_min_s": 0.0}, "h_min_s"),
    ({"h_min_s": 1e-3, "h_max_s": 1e-4}, "h_max_s"),
])
def test_bad_settings_are_configuration_errors(kwargs, param):
    with pytest.raises(ConfigurationError) as e:
        st.Adaptive(**kwargs)
    assert e.value.param == param


def test_atol_of_wrong_length(sim):
    with pytest.raises(ConfigurationError) as e:
        sim.run(t_final_s=1.0, integrator=st.Adaptive(atol=(1e-6,) * 68))
    assert e.value.param == "atol"


def test_bad_integrator_and_grid(sim):
    with pytest.raises(ConfigurationError):
        sim.run(t_final_s=1.0, integrator="adaptive")
    with pytest.raises(ConfigurationError) as e:
        sim.run(t_final_s=1.05, integrator=st.Adaptive(record_dt_s=0.1))
    assert e.value.param == "t_final_s"


def test_divergence_keeps_partial_record():
    """PID actuator mode: diverges at 0.31 s as with RK4 (tests/adaptive.rs)."""
    sim = st.Simulator(st.paper_scenario("pid", pid_mode="actuator"))
    with pytest.raises(st.DivergenceError) as e:
        sim.run(t_final_s=2.0, integrator=st.Adaptive(rtol=1e-8, record_dt_s=1e-3))
    assert 0.29 < e.value.t_s < 0.33
    assert e.value.partial.n > 250


def test_step_below_minimum_is_simulation_error(sim):
    """A minimum step above what the transient needs stops the run with a SimulationError
    (the base class: not a divergence) carrying the step and the limit."""
    with pytest.raises(st.SimulationError) as e:
        sim.run(t_final_s=1.0, integrator=st.Adaptive(rtol=1e-8, h_min_s=0.05))
    err = e.value
    assert type(err) is st.SimulationError
    assert err.value < err.limit == 0.05
    assert err.t_s < 1.0 and err.partial.n >= 1


def test_batch_matches_single_and_threads():
    scns = st.monte_carlo(st.paper_scenario("ii"), n=3, seed=2)
    integ = st.Adaptive(rtol=1e-8, record_dt_s=0.5)
    single = [st.Simulator(s).run(t_final_s=5.0, integrator=integ) for s in scns]
    for threads in (1, 2):
        batch = st.run_batch(scns, t_final_s=5.0, threads=threads, integrator=integ)
        for b, s in zip(batch, single):
            assert b.success
            np.testing.assert_array_equal(b.x, s.x)
            np.testing.assert_array_equal(b.theta_est, s.theta_est)
            assert b.step_stats == s.step_stats


def test_progress_callback(sim):
    calls = []
    sim.run(t_final_s=20.0, integrator=st.Adaptive(rtol=1e-9), progress=lambda d, n: calls.append((d, n)))
    assert calls and all(n == 200 for _, n in calls)


def test_cli_integrator_flag():
    from stratotrack.cli import build_parser
    args = build_parser().parse_args(["paper", "--out", "x", "--integrator", "adaptive", "--rtol", "1e-9"])
    assert args.integrator == "adaptive" and args.rtol == 1e-9
