"""Sampled-data control of the built-in controllers (docs/model.md section 15): the command is
held between samples, a sampled run steps like a continuous one (bit-identical splits and
snapshots), runs everywhere a scenario runs, and converges to the continuous loop at order 1 as
the sample period goes to 0."""

import dataclasses

import numpy as np
import pytest

import stratotrack as st
from test_stepping import assert_same


def sampled(scn, ts):
    return dataclasses.replace(scn, sample_period_s=ts)


def test_continuous_is_the_default_and_unchanged():
    scn = st.paper_scenario("ii")
    assert scn.sample_period_s is None
    a = st.Simulator(scn).run(t_final_s=2.0, dt_s=0.01, record_every=10)
    b = st.Simulator(sampled(scn, None)).run(t_final_s=2.0, dt_s=0.01, record_every=10)
    assert_same(a, b)


def test_the_command_is_held_over_each_period():
    # The paper's PID in force mode commands a wrench: held over each 5-step period (the input
    # vector u follows the air data under it); in the actuator mode it holds u itself.
    scn = sampled(st.paper_scenario("pid", pid_mode="force"), 0.05)
    res = st.Simulator(scn).run(t_final_s=2.0, dt_s=0.01, record_every=1)
    tau = res.tau[:200].reshape(40, 5, 6)
    assert np.all(tau == tau[:, :1, :])
    assert not np.all(res.tau[0] == res.tau[5])  # and it changes at the samples
    pid_u = dataclasses.replace(st.stratosphere_scenario("pid", actuators=False, wind=False), sample_period_s=0.1,
                                controller=dataclasses.replace(st.STRATOSPHERE_GAINS["pid"], mode="actuator"))
    res = st.Simulator(pid_u).run(t_final_s=4.0, dt_s=0.02, record_every=1)
    u = res.u[:200].reshape(40, 5, 6)
    assert np.all(u == u[:, :1, :]) and not np.all(res.u[0] == res.u[5])


def test_the_paper_acceleration_pid_needs_fast_sampling():
    """A finding: the paper's PID in acceleration mode tracks when sampled at 200 Hz and
    diverges at 100 Hz (the continuous loop is the limit)."""
    scn = st.paper_scenario("pid", pid_mode="acceleration")
    st.Simulator(sampled(scn, 0.005)).run(t_final_s=2.0, dt_s=0.001, record_every=100)
    with pytest.raises(st.SimulationError):
        st.Simulator(sampled(scn, 0.01)).run(t_final_s=2.0, dt_s=0.001, record_every=100)


def test_sample_period_must_be_a_whole_number_of_steps():
    scn = sampled(st.paper_scenario("ii"), 0.015)
    with pytest.raises(st.ConfigurationError) as e:
        st.Simulator(scn).run(t_final_s=1.0, dt_s=0.01)
    assert e.value.param == "sample_period_s"
    with pytest.raises(st.ConfigurationError) as e:
        st.Simulator(scn).start(dt_s=0.01)
    assert e.value.param == "sample_period_s"
    for bad in (0.0, -1.0, float("nan"), "0.1"):
        with pytest.raises(st.ConfigurationError) as e:
            sampled(st.paper_scenario("ii"), bad)
        assert e.value.param == "sample_period_s"


def max_pos_m(a, b):
    return float(np.max(np.linalg.norm(a.x[:, 3:6] - b.x[:, 3:6], axis=1)))


def test_a_sampled_adaptive_run_converges_to_the_sampled_rk4_run():
    # The adaptive integrator lands on every sample instant (time events) and runs the same
    # discrete controller (RK4 substeps of T_s / ceil(T_s / 1 ms) = 1 ms): as rtol falls it
    # tends to the sampled RK4 run at dt = 1 ms (whose own error is ~1e-10 m here). Measured
    # 6.0e-6, 3.4e-7, 1.4e-8, 5.0e-10 m at rtol 1e-4, 1e-6, 1e-8, 1e-10.
    scn = sampled(st.paper_scenario("ii"), 0.1)
    sim = st.Simulator(scn)
    ref = sim.run(t_final_s=5.0, dt_s=1e-3, record_every=50)
    errs = []
    for rtol in (1e-4, 1e-6, 1e-8, 1e-10):
        res = sim.run(t_final_s=5.0, integrator=st.Adaptive(rtol=rtol, record_dt_s=0.05))
        assert res.t.shape == ref.t.shape and np.allclose(res.t, ref.t, rtol=0, atol=1e-12)
        errs.append(max_pos_m(res, ref))
        # every sample period ends a step
        assert res.step_stats["accepted"] >= 50
    assert all(b < 0.2 * a for a, b in zip(errs, errs[1:])), errs
    assert errs[0] < 2e-5 and errs[3] < 2e-9, errs
    # the command is held between the samples, as in the RK4 run
    assert np.max(np.abs(res.tau - ref.tau)) <= 1e-6 * np.max(np.abs(ref.tau))


def test_a_sampled_adaptive_run_with_actuators_and_wind_tracks_the_rk4_run():
    scn = sampled(st.stratosphere_scenario("ii", seed=3), 0.1)
    sim = st.Simulator(scn)
    ref = sim.run(t_final_s=30.0, dt_s=1e-3, record_every=500)
    res = sim.run(t_final_s=30.0, integrator=st.Adaptive(rtol=1e-7, record_dt_s=0.5))
    assert np.allclose(res.t, ref.t, rtol=0, atol=1e-12)
    # measured 7.0e-7 m (before the state events; the RK4 reference does not locate them)
    assert max_pos_m(res, ref) < 1e-5


def test_the_adaptive_integrator_refuses_sensors():
    scn = dataclasses.replace(sampled(st.paper_scenario("ii"), 0.1), sensors=st.Sensors())
    with pytest.raises(st.ConfigurationError) as e:
        st.Simulator(scn).run(t_final_s=1.0, integrator=st.Adaptive(rtol=1e-6))
    assert e.value.param == "sensors"


@pytest.mark.parametrize("controller", ["ii", "pid", "ce"])
def test_a_sampled_run_steps_and_restores_bit_for_bit(controller):
    scn = sampled(st.stratosphere_scenario(controller), 0.1)
    one = st.Simulator(scn).run(t_final_s=20.0, dt_s=0.02, record_every=2)
    run = st.Simulator(scn).start(dt_s=0.02, record_every=2)
    for k in (1, 3, 5, 6, 77, 300, 301, 555):  # on and between sample instants
        run.advance(k * 0.02)
    snap = run.snapshot()
    run.advance(20.0)
    assert_same(run.result(), one)
    again = st.Simulator(scn).start(dt_s=0.02, record_every=2)
    again.restore(snap)
    again.advance(20.0)
    assert_same(again.result(), one)
    # built-in: no command
    with pytest.raises(st.ConfigurationError) as e:
        again.advance(21.0, command=np.zeros(6))
    assert e.value.param == "command"


def test_sampled_runs_in_batches_and_records_the_estimate():
    scn = st.paper_scenario("ii")
    scns = [sampled(scn, ts) for ts in (0.01, 0.05)] + [scn]
    res = st.run_batch(scns, t_final_s=2.0, dt_s=0.01, record_every=10, threads=2)
    assert all(r.success for r in res)
    one = st.Simulator(scns[1]).run(t_final_s=2.0, dt_s=0.01, record_every=10)
    assert_same(res[1], one)
    # the I&I estimate moves (the adaptive law runs between samples)
    assert np.max(np.abs(res[1].theta_est[-1] - res[1].theta_est[0])) > 0
    # the documented layout: plant 12, the controller's states, the held command 6
    assert st.Simulator(scns[1]).n_states == st.Simulator(scn).n_states + 6


def test_sampled_ii_converges_to_the_continuous_loop_at_order_one():
    """The state's difference to the continuous loop over 5 s halves with the sample period
    (ZOH: order 1). dt is fixed and small, so RK4's own error (order 4) does not enter."""
    scn = st.paper_scenario("ii")
    dt, t_final = 0.001, 5.0
    cont = st.Simulator(scn).run(t_final_s=t_final, dt_s=dt, record_every=100)
    errs = []
    periods = (0.008, 0.004, 0.002, 0.001)
    for ts in periods:
        r = st.Simulator(sampled(scn, ts)).run(t_final_s=t_final, dt_s=dt, record_every=100)
        errs.append(np.max(np.abs(r.x[:, 3:] - cont.x[:, 3:])))
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    print("sample period (s), max position difference (m), order:", list(zip(periods, errs)), orders)
    assert np.all(np.abs(orders - 1.0) < 0.05), (errs, orders)
