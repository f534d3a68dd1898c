"""A run you can step (issue 20): split runs and restored snapshots are bit-identical to one
run, with actuators, wind and turbulence on; the external controller holds its command; bad
inputs are clear Python exceptions."""

import copy
import dataclasses
import pickle

import numpy as np
import pytest

import stratotrack as st
from stratotrack.results.result import ARRAY_NAMES

DT = 0.02


def strato(controller="ii", **kw):
    return st.stratosphere_scenario(controller, **kw)


def assert_same(a, b):
    """Every recorded array bit for bit (NaN where NaN)."""
    for name in ARRAY_NAMES:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=name, strict=True)
    assert a.step_stats == b.step_stats
    np.testing.assert_array_equal(a.position_limited_fraction, b.position_limited_fraction)


@pytest.mark.parametrize("controller", ["ii", "pid", "ce"])
def test_split_run_is_bit_identical_with_actuators_wind_and_turbulence(controller):
    scn = strato(controller)
    assert scn.actuators is not None and scn.wind is not None and scn.wind.turbulence is not None
    one = st.Simulator(scn).run(t_final_s=30.0, dt_s=DT, record_every=5)
    rng = np.random.default_rng(3)
    # Any split on the step grid: single steps, record-boundary and off-record ends, repeats.
    cuts = np.unique(np.concatenate([[1, 2, 3, 5, 7, 250, 251], rng.integers(1, 1500, 12), [1500]]))
    run = st.Simulator(scn).start(dt_s=DT, record_every=5)
    for k in cuts:
        run.advance(k * DT)
        run.advance(k * DT)  # advancing to the current time takes no step
    assert run.t == pytest.approx(30.0) and run.k == 1500
    assert_same(run.result(), one)


def test_snapshot_restore_continues_bit_for_bit_also_after_pickling():
    scn = strato("ii")
    sim = st.Simulator(scn)
    run = sim.start(dt_s=DT, record_every=3)
    run.advance(7.34)
    snap = run.snapshot()
    run.advance(20.0)
    ref = run.result()
    # the same run, rewound
    run.restore(snap)
    assert run.t == pytest.approx(7.34)
    run.advance(20.0)
    assert_same(run.result(), ref)
    # a fresh run of an equal scenario, from a pickled (and copied) snapshot
    other = st.Simulator(dataclasses.replace(scn)).start(dt_s=DT, record_every=3)
    other.advance(1.0)
    again = pickle.loads(pickle.dumps(copy.deepcopy(snap)))
    assert again == snap and copy.copy(snap) == snap
    other.restore(again)
    other.advance(12.0)
    other.advance(20.0)
    assert_same(other.result(), ref)
    # and all of it equals one run to 20 s
    assert_same(ref, sim.run(t_final_s=20.0, dt_s=DT, record_every=3))


@pytest.mark.parametrize("t_snap", [1990.0, 2048 * DT * 10, 1990.02])  # on, off a re-synchronisation
def test_restore_after_a_long_run_is_bit_identical(t_snap):
    """Restoring seeks the turbulence stepper (no replay from t = 0): after 10^5 steps, the
    continued run has the bits of one run (the seek's own bit-identity to stepping is
    rust/environment/turbulence_stepper.rs's test; its cost: benches/restore.py)."""
    scn = strato("pid")
    one = st.Simulator(scn).run(t_final_s=2100.0, dt_s=DT, record_every=500)
    run = st.Simulator(scn).start(dt_s=DT, record_every=500)
    run.advance(t_snap)
    snap = pickle.loads(pickle.dumps(run.snapshot()))
    again = st.Simulator(scn).start(dt_s=DT, record_every=500)
    again.restore(snap)
    assert again.t == t_snap
    again.advance(2100.0)
    assert_same(again.result(), one)


def test_the_openloop_workaround_case_now_matches():
    """The case the issue reports (OpenLoop re-seeded sample by sample ends 1005 m off with
    actuators and wind): an external command held over each segment equals the open loop."""
    u = (2000.0, 2000.0, 0.0, 0.0, 0.01, 0.0)
    base = strato("ii")
    ol = dataclasses.replace(base, controller=st.OpenLoop(u_trim=u))
    ext = dataclasses.replace(base, controller=st.External(output="u"))
    one = st.Simulator(ol).run(t_final_s=10.0, dt_s=DT, record_every=1)
    run = st.Simulator(ext).start(dt_s=DT)
    for k in range(0, 500, 25):
        run.advance(k * DT, command=u)
    run.advance(10.0, command=u)
    res = run.result()
    # The first command starts the actuators at rest at it, as the open loop starts them at u_trim.
    for name in ("x", "y", "u", "u_cmd", "actuators", "actuators_cmd", "wind", "airspeed_m_s", "z1", "z2"):
        np.testing.assert_array_equal(getattr(res, name), getattr(one, name), err_msg=name)


def test_external_outputs_hold_their_command():
    base = st.paper_scenario("ii")
    a = np.array([1e6, 2e6, 0.3, -0.2, 0.05, -0.02])  # F_1, F_2, mu_1, mu_2, delta_R, delta_E
    u = np.asarray(st.model.actuators_to_u(a)).ravel()
    for output, cmd in (("actuators", a), ("u", np.array([1e6, 1e6, 2e5, 0.0, 0.01, 0.0]))):
        run = st.Simulator(dataclasses.replace(base, controller=st.External(output=output))).start(dt_s=0.01)
        run.advance(0.0, command=cmd)
        run.advance(0.5)  # held
        res = run.result()
        # a recorded u is the command applied from the sample's time on (the first one at t = 0)
        if output == "actuators":
            np.testing.assert_allclose(res.actuators, np.tile(a, (51, 1)), rtol=1e-12, atol=1e-12)
            np.testing.assert_array_equal(res.u, np.tile(u, (51, 1)))
        else:
            np.testing.assert_array_equal(res.u, np.tile(cmd, (51, 1)))
    # tau: a wrench realised exactly (ideal actuators, matched model): the recorded tau is it
    run = st.Simulator(dataclasses.replace(base, controller=st.External(output="tau"))).start(dt_s=0.01)
    w = np.array([1e5, -2e5, 3e5, 1e4, 0.0, -1e4])
    run.advance(0.0, command=w)
    run.advance(0.1)
    np.testing.assert_array_equal(run.result().tau, np.tile(w, (11, 1)))


def test_a_recorded_sample_shows_the_command_applied_from_its_time_on():
    run = external_run("u")
    c1, c2 = np.array([1e4, 1e4, 0, 0, 0, 0.0]), np.array([2e4, 2e4, 0, 0, 0.001, 0.0])
    run.advance(0.0, command=c1)
    run.advance(0.05)
    mid = run.result()  # the sample at 0.05 s waits for its command: taken with the held one
    assert len(mid.t) == 6 and np.all(mid.u[-1] == c1)
    snap = run.snapshot()
    run.advance(0.1, command=c2)
    res = run.result()
    assert len(res.t) == 11
    np.testing.assert_array_equal(res.u[:5], np.tile(c1, (5, 1)))
    np.testing.assert_array_equal(res.u[5:], np.tile(c2, (6, 1)))
    # the snapshot keeps the waiting sample waiting
    run.restore(snap)
    run.advance(0.1, command=c2)
    assert_same(run.result(), res)


def test_external_initial_command_equals_the_open_loop():
    u = (1e5, 1e5, 0.0, 0.0, 0.0, 0.0)
    base = st.paper_scenario("ii")
    one = st.Simulator(dataclasses.replace(base, controller=st.OpenLoop(u_trim=u))).run(t_final_s=5.0, dt_s=0.01)
    ext = st.Simulator(dataclasses.replace(base, controller=st.External(output="u", initial=u)))
    two = ext.run(t_final_s=5.0, dt_s=0.01)
    for name in ("x", "y", "u", "z1", "z2"):
        np.testing.assert_array_equal(getattr(two, name), getattr(one, name), err_msg=name)
    assert ext.n_states == 18


def test_measure_matches_the_record():
    scn = strato("pid")
    run = st.Simulator(scn).start(dt_s=DT)
    run.advance(4.0)
    m = run.measure()
    res = run.result()
    assert isinstance(m, st.Measurement) and m.t_s == run.t == res.t[-1]
    np.testing.assert_array_equal(m.attitude_rad, res.x[-1, :3])
    np.testing.assert_array_equal(m.position_m, res.x[-1, 3:])
    np.testing.assert_array_equal(m.rates_rad_s, res.y[-1, :3])
    np.testing.assert_array_equal(m.desired_x, res.x_ref[-1])
    np.testing.assert_array_equal(m.desired_y, res.y_ref[-1])
    # the measurement takes the wind at the step loop's turbulence sample (the phasor
    # stepper), the record the exact one: equal to round-off
    np.testing.assert_allclose(m.velocity_m_s, res.y[-1, 3:], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose([m.airspeed_m_s, m.alpha_rad, m.beta_rad],
                               [res.airspeed_m_s[-1], res.alpha_rad[-1], res.beta_rad[-1]], rtol=1e-12, atol=1e-12)
    still = st.Simulator(strato("pid", wind=False)).start(dt_s=DT)
    still.advance(2.0)
    ms, rs = still.measure(), still.result()
    np.testing.assert_array_equal(ms.velocity_m_s, rs.y[-1, 3:])
    assert ms.airspeed_m_s == rs.airspeed_m_s[-1] and ms.beta_rad == rs.beta_rad[-1]
    # wind: the air-relative velocity differs from the ground-relative one
    assert not np.allclose(m.air_velocity_m_s, m.velocity_m_s)
    np.testing.assert_allclose(np.linalg.norm(m.air_velocity_m_s), m.airspeed_m_s, rtol=1e-14)
    assert m.desired_xdot.shape == m.desired_xddot.shape == m.desired_ydot.shape == (6,)


def test_start_time_on_the_grid():
    scn = st.paper_scenario("ii")
    run = st.Simulator(scn).start(t0_s=2.0, dt_s=0.01)
    assert run.t == 2.0 and run.k == 200
    run.advance(3.0)
    res = run.result()
    assert res.t[0] == 2.0 and res.t[-1] == 3.0 and len(res.t) == 101
    with pytest.raises(st.ConfigurationError) as e:
        st.Simulator(scn).start(t0_s=0.005, dt_s=0.01)
    assert e.value.param == "t0_s"


def external_run(output="u", dt=0.01):
    scn = dataclasses.replace(st.paper_scenario("ii"), controller=st.External(output=output))
    return st.Simulator(scn).start(dt_s=dt)


def test_bad_times_are_configuration_errors_naming_t_s():
    run = external_run()
    run.advance(1.0)
    with pytest.raises(st.ConfigurationError, match="backwards") as e:
        run.advance(0.5)
    assert e.value.param == "t_s"
    with pytest.raises(st.ConfigurationError, match="grid") as e:
        run.advance(1.005)
    assert e.value.param == "t_s"
    for bad in (float("nan"), float("inf"), "2", -1.0):
        with pytest.raises(st.ConfigurationError) as e:
            run.advance(bad)
        assert e.value.param == "t_s"
    assert run.t == 1.0  # nothing happened
    run.advance(1.01)  # and it goes on


@pytest.mark.parametrize("cmd, param", [
    ([1.0] * 5, "command"), (np.zeros((2, 6)), "command"), ("abc", "command"),
    ([0, 0, float("nan"), 0, 0, 0], "command[2]"), ([0, 0, 0, 0, 0, float("-inf")], "command[5]"),
])
def test_bad_commands_name_the_field_and_the_sample_time(cmd, param):
    run = external_run()
    run.advance(0.25)
    with pytest.raises(st.ConfigurationError) as e:
        run.advance(0.5, command=cmd)
    assert e.value.param == param
    assert "t = 0.25 s" in str(e.value)
    assert run.t == 0.25


def test_a_command_for_a_built_in_controller_is_refused():
    run = st.Simulator(st.paper_scenario("ii")).start(dt_s=0.01)
    with pytest.raises(st.ConfigurationError, match="built in") as e:
        run.advance(0.1, command=np.zeros(6))
    assert e.value.param == "command"


def test_restoring_a_foreign_snapshot_is_refused():
    a = external_run()
    other = dataclasses.replace(a.scenario, plant=dataclasses.replace(a.scenario.plant, mass_kg=5.9e4))
    b = st.Simulator(other).start(dt_s=0.01)
    b.advance(0.1)
    with pytest.raises(st.ConfigurationError, match="another scenario") as e:
        a.restore(b.snapshot())
    assert e.value.param == "snapshot"
    pid = st.Simulator(st.paper_scenario("pid")).start(dt_s=0.01)
    with pytest.raises(st.ConfigurationError) as e:
        a.restore(pid.snapshot())
    assert e.value.param == "snapshot"
    with pytest.raises(st.ConfigurationError) as e:
        a.restore(b"not a snapshot")
    assert e.value.param == "snapshot"
    snap = a.snapshot()
    with pytest.raises(st.ConfigurationError, match="truncated") as e:
        a.restore(dataclasses.replace(snap, data=snap.data[:-8]))
    assert e.value.param == "snapshot"
    assert a.t == 0.0  # unchanged


def test_a_failed_run_keeps_its_record_and_restores():
    run = external_run("u")
    run.advance(0.5)
    snap = run.snapshot()
    with pytest.raises(st.SimulationError) as e:
        run.advance(200.0, command=[3e9, 3e9, 0, 0, 0, 0])  # far beyond the speed limit
    part = e.value.partial
    assert isinstance(part, st.SimulationResult) and 0.5 < part.t[-1] < 200.0
    with pytest.raises(st.ConfigurationError, match="restore") as e2:
        run.advance(201.0)
    assert e2.value.param == "run"
    run.restore(snap)
    run.advance(1.0)
    assert run.t == 1.0


def test_run_repr_and_properties():
    run = external_run("actuators")
    assert run.external_output == "actuators" and run.dt_s == 0.01 and run.record_every == 1
    assert "Run" in repr(run) and "Snapshot" in repr(run.snapshot())
    assert run.state().shape == (18,)
    with pytest.raises(st.ConfigurationError):
        st.External(output="force")
    with pytest.raises(st.ConfigurationError):
        st.External(initial=(0.0, 1.0))
    with pytest.raises(st.ConfigurationError) as e:
        st.Simulator(run.scenario).start(record_every=0)
    assert e.value.param == "record_every"


def test_cancel_stops_an_advance_and_the_run_goes_on():
    import threading
    import time

    run = st.Simulator(st.paper_scenario("ii")).start(dt_s=0.001, record_every=1000)
    caught = []

    def go():
        try:
            run.advance(10_000.0)
        except KeyboardInterrupt as e:
            caught.append(e)

    th = threading.Thread(target=go)
    th.start()
    time.sleep(0.3)
    st.cancel_runs()
    th.join(timeout=60)
    assert not th.is_alive() and len(caught) == 1
    t = run.t
    assert 0.0 < t < 10_000.0
    # consistent: it goes on, and the result has the samples so far
    run.advance(round(t + 1.0, 3))
    assert run.result().t[-1] <= run.t
