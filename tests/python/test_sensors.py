"""Sensors of a sampled controller (docs/model.md section 16): noise moments, uncorrelated
channels, exact delays, reproducible runs, and the built-in controllers on measurements."""

import dataclasses

import numpy as np
import pytest

import stratotrack as st
from test_stepping import assert_same

DT = 0.01


def with_sensors(scn, ts=DT, **kw):
    return dataclasses.replace(scn, sample_period_s=ts, sensors=st.Sensors(**kw))


def samples(scn, n):
    """(measured, true) attitude+position+rates+velocity+airspeed at n sample instants."""
    run = st.Simulator(scn).start(dt_s=DT)
    meas = []
    for j in range(n):
        m = run.measure()
        meas.append(np.concatenate([m.attitude_rad, m.position_m, m.rates_rad_s, m.velocity_m_s, [m.airspeed_m_s]]))
        run.advance((j + 1) * DT)
    res = run.result()
    truth = np.column_stack([res.x, res.y, res.airspeed_m_s])[:n]
    return np.array(meas), truth, run


def test_noise_mean_and_sigma_within_5_percent_and_channels_uncorrelated():
    sigma = dict(attitude_sigma_rad=(1e-3, 2e-3, 3e-3), position_sigma_m=0.5, rates_sigma_rad_s=1e-4,
                 velocity_sigma_m_s=(0.05, 0.1, 0.2), airspeed_sigma_m_s=0.3)
    bias = dict(attitude_bias_rad=0.01, position_bias_m=(1.0, -2.0, 3.0), rates_bias_rad_s=2e-3,
                velocity_bias_m_s=0.5, airspeed_bias_m_s=-1.0)
    scn = with_sensors(st.paper_scenario("ii"), seed=11, **sigma, **bias)
    meas, truth, _ = samples(scn, 10_000)
    noise = meas - truth
    want_sigma = np.array([1e-3, 2e-3, 3e-3] + [0.5] * 3 + [1e-4] * 3 + [0.05, 0.1, 0.2, 0.3])
    want_bias = np.array([0.01] * 3 + [1.0, -2.0, 3.0] + [2e-3] * 3 + [0.5] * 3 + [-1.0])
    np.testing.assert_allclose(noise.std(axis=0), want_sigma, rtol=0.05)
    # the mean: the bias to within 5 % of sigma (the mean's standard error is sigma / 100)
    assert np.all(np.abs(noise.mean(axis=0) - want_bias) < 0.05 * want_sigma)
    r = np.corrcoef(noise.T)
    off = r[~np.eye(13, dtype=bool)]
    assert np.max(np.abs(off)) < 0.05, np.max(np.abs(off))  # standard error 0.01


def test_a_delay_of_k_samples_is_the_truth_k_samples_earlier_exactly():
    scn = with_sensors(st.paper_scenario("ii"), position_delay=3, rates_delay=1, airspeed_delay=2)
    meas, truth, _ = samples(scn, 200)
    np.testing.assert_array_equal(meas[3:, 3:6], truth[:-3, 3:6])
    np.testing.assert_array_equal(meas[1:, 6:9], truth[:-1, 6:9])
    np.testing.assert_array_equal(meas[2:, 12], truth[:-2, 12])
    np.testing.assert_array_equal(meas[:, :3], truth[:, :3])  # attitude not delayed
    # before the start: the first sample's truth
    np.testing.assert_array_equal(meas[:3, 3:6], np.tile(truth[0, 3:6], (3, 1)))


def test_the_same_seed_gives_the_same_run_and_another_seed_another():
    noisy = dict(position_sigma_m=2.0, attitude_sigma_rad=1e-3, velocity_sigma_m_s=0.05)
    base = st.stratosphere_scenario("pid")
    a = st.Simulator(with_sensors(base, 0.1, seed=5, **noisy)).run(t_final_s=30.0, dt_s=0.02, record_every=5)
    b = st.run_batch([with_sensors(base, 0.1, seed=5, **noisy)] * 2, t_final_s=30.0, dt_s=0.02, record_every=5,
                     threads=2)
    for r in b:
        assert_same(a, r)
    c = st.Simulator(with_sensors(base, 0.1, seed=6, **noisy)).run(t_final_s=30.0, dt_s=0.02, record_every=5)
    assert not np.array_equal(a.x, c.x)
    # the controller runs on the measurements: noise changes the run
    exact = st.Simulator(dataclasses.replace(base, sample_period_s=0.1)).run(t_final_s=30.0, dt_s=0.02, record_every=5)
    assert not np.array_equal(a.x, exact.x)


def test_perfect_sensors_change_nothing():
    base = dataclasses.replace(st.stratosphere_scenario("ii"), sample_period_s=0.1)
    exact = st.Simulator(base).run(t_final_s=20.0, dt_s=0.02, record_every=5)
    perfect = st.Simulator(dataclasses.replace(base, sensors=st.Sensors(seed=3))).run(t_final_s=20.0, dt_s=0.02,
                                                                                      record_every=5)
    assert_same(exact, perfect)


def test_a_sampled_run_with_sensors_restores_bit_for_bit():
    scn = with_sensors(st.stratosphere_scenario("ce"), 0.1, position_sigma_m=1.0, position_delay=4, seed=9)
    one = st.Simulator(scn).run(t_final_s=20.0, dt_s=0.02, record_every=1)
    run = st.Simulator(scn).start(dt_s=0.02)
    run.advance(7.0)
    snap = run.snapshot()
    m7 = run.measure()
    run.advance(13.02)
    again = st.Simulator(scn).start(dt_s=0.02)
    again.restore(snap)
    np.testing.assert_array_equal(again.measure().position_m, m7.position_m)
    again.advance(20.0)
    assert_same(again.result(), one)


def test_sensors_need_a_sample_period_and_valid_numbers():
    with pytest.raises(st.ConfigurationError) as e:
        dataclasses.replace(st.paper_scenario("ii"), sensors=st.Sensors())
    assert e.value.param == "sensors"
    for kw, param in ((dict(position_sigma_m=-1.0), "sensors.position_sigma_m"),
                      (dict(rates_delay=1.5), "sensors.rates_delay"),
                      (dict(attitude_bias_rad=(0.0, 1.0)), "sensors.attitude_bias_rad"),
                      (dict(seed=-1), "sensors.seed")):
        with pytest.raises(st.ConfigurationError) as e:
            st.Sensors(**kw)
        assert e.value.param == param


# The air data as sensor channels: an open-loop run (an external command held at zero), so
# that the truth is the same run with perfect sensors, channel by channel.
AIR = ("air_velocity_m_s", "alpha_rad", "beta_rad")
EVERY = ("attitude_rad", "position_m", "rates_rad_s", "velocity_m_s", "airspeed_m_s") + AIR


def open_loop_samples(sensors, n, ts=0.02):
    """(measured, true) of every channel (18 columns, the core's channel order) at n samples of
    the stratosphere scenario (wind and turbulence: the air data vary) in open loop."""
    base = dataclasses.replace(st.stratosphere_scenario("pid"), controller=st.External(output="u"),
                               sample_period_s=ts)
    out = []
    for s in (sensors, st.Sensors(seed=sensors.seed)):
        run = st.Simulator(dataclasses.replace(base, sensors=s)).start(dt_s=ts)
        rows = []
        for j in range(n):
            m = run.measure()
            rows.append(np.concatenate([np.atleast_1d(getattr(m, f)) for f in EVERY]))
            run.advance((j + 1) * ts)
        out.append(np.array(rows))
    return out[0], out[1]


def test_air_data_channels_have_their_moments_and_are_uncorrelated_with_every_channel():
    sensors = st.Sensors(attitude_sigma_rad=1e-3, position_sigma_m=0.5, rates_sigma_rad_s=1e-4, velocity_sigma_m_s=0.05,
                         airspeed_sigma_m_s=0.3, air_velocity_sigma_m_s=(0.1, 0.2, 0.3),
                         air_velocity_bias_m_s=(0.5, -0.5, 1.0), alpha_sigma_rad=2e-3, alpha_bias_rad=0.01,
                         beta_sigma_rad=3e-3, beta_bias_rad=-0.02, seed=21)
    meas, truth = open_loop_samples(sensors, 10_000)
    assert np.ptp(truth[:, 16]) > 1e-3 and np.ptp(truth[:, 17]) > 1e-3  # the air data vary
    noise = meas - truth
    want_sigma = np.array([0.1, 0.2, 0.3, 2e-3, 3e-3])
    want_bias = np.array([0.5, -0.5, 1.0, 0.01, -0.02])
    np.testing.assert_allclose(noise[:, 13:].std(axis=0), want_sigma, rtol=0.05)
    assert np.all(np.abs(noise[:, 13:].mean(axis=0) - want_bias) < 0.05 * want_sigma)
    r = np.corrcoef(noise.T)
    off = r[~np.eye(18, dtype=bool)]
    assert np.max(np.abs(off)) < 0.05, np.max(np.abs(off))


def test_air_data_delays_are_exact_and_the_seed_reproduces_them():
    sensors = st.Sensors(air_velocity_delay=2, alpha_delay=3, beta_delay=1, airspeed_delay=4, seed=2)
    meas, truth = open_loop_samples(sensors, 300)
    np.testing.assert_array_equal(meas[2:, 13:16], truth[:-2, 13:16])
    np.testing.assert_array_equal(meas[3:, 16], truth[:-3, 16])
    np.testing.assert_array_equal(meas[1:, 17], truth[:-1, 17])
    np.testing.assert_array_equal(meas[4:, 12], truth[:-4, 12])
    np.testing.assert_array_equal(meas[:, :12], truth[:, :12])  # the other channels untouched
    np.testing.assert_array_equal(meas[:2, 13:16], np.tile(truth[0, 13:16], (2, 1)))
    noisy = st.Sensors(alpha_sigma_rad=1e-3, beta_sigma_rad=1e-3, air_velocity_sigma_m_s=0.1, seed=4)
    a, _ = open_loop_samples(noisy, 50)
    b, _ = open_loop_samples(noisy, 50)
    c, _ = open_loop_samples(dataclasses.replace(noisy, seed=5), 50)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a[:, 13:], c[:, 13:])


def test_air_data_noise_reaches_a_python_controller_and_not_the_builtin_laws():
    """The built-in laws read attitude, position, rates and ground-relative velocity only (no
    air data): air-data noise leaves their runs bit-identical; a Python controller sees it."""
    base = dataclasses.replace(st.stratosphere_scenario("pid"), sample_period_s=0.1)
    air = st.Sensors(air_velocity_sigma_m_s=0.5, alpha_sigma_rad=0.01, beta_sigma_rad=0.01, seed=3)
    exact = st.Simulator(base).run(t_final_s=10.0, dt_s=0.02, record_every=5)
    noisy = st.Simulator(dataclasses.replace(base, sensors=air)).run(t_final_s=10.0, dt_s=0.02, record_every=5)
    assert_same(exact, noisy)
    seen = []

    class Spy:
        output = "u"

        def reset(self, scenario, t0_s):
            pass

        def update(self, t_s, m):
            seen.append((m.alpha_rad, m.beta_rad, *m.air_velocity_m_s))
            return np.zeros(6)

    for s in (None, air):
        st.Simulator(dataclasses.replace(base, sensors=s)).run(t_final_s=1.0, dt_s=0.02, record_every=5,
                                                               controller=Spy())
    a, b = np.array(seen[:11]), np.array(seen[11:])
    assert a.shape == b.shape == (11, 5) and np.all(np.abs(a - b) > 0)
