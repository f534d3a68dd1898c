"""The sample loop of a Python controller runs in the core (``_core.Run.drive``,
rust/python/drive.rs): it gives the same bits as the same loop written with the stepping API,
reuses one Measurement (``copy()`` keeps one), reads commands of every kind, and stops
cleanly on cancel_runs(), a raising progress callback and a failing run."""

import dataclasses

import numpy as np
import pytest

import stratotrack as st
from stratotrack.results.result import ARRAY_NAMES

DT = 0.02


def assert_same(a, b):
    for name in ARRAY_NAMES:
        x, y = getattr(a, name), getattr(b, name)
        if isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=name, strict=True)


class Law:
    """A PD law on the position error in actuator set-points (a command that moves the
    airship, so that a wrong sample or command changes the record)."""

    output = "actuators"

    def __init__(self, kind=np.asarray):
        self.kind = kind

    def reset(self, scenario, t0_s):
        self.n = 0

    def update(self, t_s, m):
        self.n += 1
        e = m.position_m - m.desired_x[3:]
        f = 4.0e3 - 50.0 * e[0] - 20.0 * m.velocity_m_s[0]
        c = [f, f, 0.01 * e[2], 0.01 * e[2], -0.01 * e[1], 0.0]
        return self.kind(c)


def stepped_loop(scn, law, t_final, record_every):
    """The loop of stratotrack.run.external written with the stepping API (the former
    Python loop)."""
    ts = scn.sample_period_s
    run = st.Simulator(scn).start(0.0, DT, record_every)
    law.reset(scn, 0.0)
    n = int(np.ceil(t_final / ts - 1e-9))
    for k in range(n + 1):
        c = np.asarray(law.update(run.t, run.measure()), dtype=float)
        run.advance(min((k + 1) * ts, t_final), c)
    return run.result()


SENSORS = st.Sensors(attitude_sigma_rad=1e-3, position_sigma_m=0.5, position_delay=2, velocity_sigma_m_s=0.05,
                     seed=5)


@pytest.mark.parametrize("sensors", [None, SENSORS])
@pytest.mark.parametrize("t_final", [20.0, 20.04])  # t_final on and off the sample grid
def test_the_core_loop_equals_the_stepping_loop_bit_for_bit(sensors, t_final):
    scn = dataclasses.replace(st.stratosphere_scenario("pid"), sample_period_s=0.1,
                              controller=st.External(output="actuators"), sensors=sensors)
    ours = st.Simulator(scn).run(t_final_s=t_final, dt_s=DT, record_every=3, controller=Law())
    ref = stepped_loop(scn, Law(), t_final, 3)
    assert ours.success and ours.t[-1] == pytest.approx(t_final)
    assert_same(ours, ref)


@pytest.mark.parametrize("kind", [list, tuple, lambda c: np.asarray(c, dtype=np.float32).astype(np.float64),
                                  lambda c: np.asarray(c, dtype=np.float32),
                                  lambda c: np.repeat(np.asarray(c), 2)[::2],  # not contiguous
                                  lambda c: np.asarray(c, dtype=np.int64)])
def test_every_kind_of_command_gives_what_numpy_makes_of_it(kind):
    scn = dataclasses.replace(st.stratosphere_scenario("pid"), sample_period_s=0.1)
    ours = st.Simulator(scn).run(t_final_s=3.0, dt_s=DT, record_every=5, controller=Law(kind))

    def via_numpy(c):
        return np.asarray(kind(c), dtype=np.float64).copy()

    ref = st.Simulator(scn).run(t_final_s=3.0, dt_s=DT, record_every=5, controller=Law(via_numpy))
    assert_same(ours, ref)
    a = st.Simulator(scn).run(t_final_s=3.0, dt_s=DT, record_every=5, controller=Law())
    if kind in (list, tuple):
        assert_same(ours, a)


def test_the_measurement_is_reused_and_copy_keeps_one():
    kept, copies, ts = [], [], []

    class Keep(Law):
        def update(self, t_s, m):
            kept.append(m)
            copies.append(m.copy())
            ts.append((t_s, m.t_s, m.airspeed_m_s))
            assert not m.position_m.flags.writeable
            return np.zeros(6)

        output = "u"

    scn = dataclasses.replace(st.paper_scenario("pid"), sample_period_s=0.1)
    st.Simulator(scn).run(t_final_s=1.0, dt_s=0.01, record_every=10, controller=Keep())
    assert len(kept) == 11 and all(m is kept[0] for m in kept)
    assert [c.t_s for c in copies] == [t for t, _, _ in ts] == [t for _, t, _ in ts]
    assert kept[0].t_s == copies[-1].t_s and np.array_equal(kept[0].position_m, copies[-1].position_m)
    # each copy is the sample it was taken at (the run moves: they differ)
    assert not np.array_equal(copies[0].position_m, copies[-1].position_m)
    assert copies[0].airspeed_m_s == ts[0][2] and copies[5].airspeed_m_s == ts[5][2]
    assert copies[0].position_m.flags.writeable is False


def test_cancel_runs_inside_update_stops_the_run_with_the_partial_result():
    class Cancels(Law):
        def update(self, t_s, m):
            if t_s >= 0.5:
                st.cancel_runs()
            return super().update(t_s, m)

    scn = dataclasses.replace(st.stratosphere_scenario("pid"), sample_period_s=0.1)
    with pytest.raises(KeyboardInterrupt) as e:
        st.Simulator(scn).run(t_final_s=10.0, dt_s=DT, record_every=5, controller=Cancels())
    res = e.value.partial
    assert isinstance(res, st.SimulationResult) and e.value.result is res
    # stopped after the period that followed the cancellation: at 0.6 s
    assert res.t[-1] == pytest.approx(0.6, abs=1e-12) and e.value.t_s == pytest.approx(0.6, abs=1e-12)


def test_a_raising_progress_callback_stops_the_run():
    calls = []

    def progress(done, n):
        calls.append(done)
        if done >= 30:
            raise RuntimeError("stop here")

    scn = dataclasses.replace(st.stratosphere_scenario("pid"), sample_period_s=0.1)
    with pytest.raises(RuntimeError, match="stop here") as e:
        st.Simulator(scn).run(t_final_s=10.0, dt_s=DT, record_every=5, controller=Law(), progress=progress)
    assert calls[-1] == 30 and e.value.partial.t[-1] == pytest.approx(3.0, abs=1e-12)


def test_a_long_period_is_still_interruptible_between_samples():
    """One sample period of 40 s (4000 steps) with cancel_runs() from the controller: the run
    stops inside the period (the steps' own Ctrl-C check), not at its end."""

    class Once(Law):
        output = "u"

        def update(self, t_s, m):
            st.cancel_runs()
            return np.zeros(6)

    scn = dataclasses.replace(st.paper_scenario("pid"), sample_period_s=40.0)
    with pytest.raises(KeyboardInterrupt) as e:
        st.Simulator(scn).run(t_final_s=400.0, dt_s=0.01, record_every=100, controller=Once())
    assert 0.0 < e.value.partial.t[-1] < 40.0 and 0.0 < e.value.t_s < 40.0


def test_a_run_that_fails_raises_its_error_with_the_partial_result():
    class Push(Law):
        output = "tau"

        def update(self, t_s, m):
            return np.array([0, 0, 0, 1e9, 0, 0])

    scn = dataclasses.replace(st.paper_scenario("pid"), sample_period_s=0.1)
    with pytest.raises(st.SimulationError) as e:
        st.Simulator(scn).run(t_final_s=100.0, dt_s=0.01, record_every=10, controller=Push())
    assert not isinstance(e.value, st.ControllerError)
    assert e.value.partial.t[-1] < 100.0 and e.value.result is e.value.partial


def test_copy_of_a_constructed_measurement():
    run = st.Simulator(st.paper_scenario("pid")).start(dt_s=0.01)
    m = run.measure()
    r = dataclasses.replace(m, airspeed_m_s=1.5)
    c = r.copy()
    assert c.airspeed_m_s == 1.5 and c.t_s == m.t_s
    np.testing.assert_array_equal(c.desired_ydot, m.desired_ydot)
    assert not c.position_m.flags.writeable
