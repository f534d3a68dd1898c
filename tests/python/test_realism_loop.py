"""Actuators and wind in the closed loop through the Python API (docs/model.md sections 10-14):
every option off is the paper's loop bit for bit, the new signals are recorded and exported,
and bad options are configuration errors naming them."""

import dataclasses

import numpy as np
import pytest

import stratotrack as st


def _run(scn, t=3.0, dt=1e-3, every=10):
    return st.Simulator(scn).run(t_final_s=t, dt_s=dt, record_every=every)


def test_zero_wind_and_unreached_limits_are_the_ideal_loop_bit_for_bit():
    base = st.paper_scenario("ii")
    ref = _run(base)
    calm = dataclasses.replace(base, wind=st.Wind())
    far = dataclasses.replace(base, actuators=st.Actuators(thrust_max_n=1e15, rudder_max_rad=1e9, elevator_max_rad=1e9))
    for scn in (calm, far):
        r = _run(scn)
        for name in ("x", "y", "u", "theta_est", "z1"):
            assert np.array_equal(getattr(r, name), getattr(ref, name)), name
        assert np.array_equal(r.u, r.u_cmd)
        assert not r.position_limited_steps.any()
    assert ref.steps == 3000 and not ref.wind.any()


def test_air_mode_without_wind_is_level():
    a = _run(dataclasses.replace(st.paper_scenario("ii"), attitude_mode="level"))
    b = _run(dataclasses.replace(st.paper_scenario("ii"), attitude_mode="air"))
    assert np.array_equal(a.x_ref, b.x_ref) and np.array_equal(a.x, b.x)


def test_limits_wind_and_air_data_are_recorded_and_exported(tmp_path):
    scn = st.stratosphere_scenario("ii")
    r = st.Simulator(scn).run(t_final_s=60.0, dt_s=0.02, record_every=50)
    assert r.success, r.status
    # the thrusts are clipped at 10 kN while the command asks for more
    assert r.actuators[:, :2].max() <= 1e4 * (1 + 1e-12) < r.actuators_cmd[:, :2].max()
    assert 0 < r.position_limited_fraction[0] <= 1 and r.steps == 3000
    # mean 3 m/s east, shear and turbulence
    assert abs(r.wind[:, 1].mean() - 3.0) < 1.0 and r.wind[:, 0].std() > 0
    # airspeed = |v - R_g^T w| from the recorded (ground-relative) velocity, attitude and wind
    for k in (0, 30, 60):
        phi, th, psi = r.x[k, :3]
        cf, sf, ct, stt, cp, sp = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
        r_g = np.array([[ct * cp, sf * stt * cp - cf * sp, cf * stt * cp + sf * sp],
                        [ct * sp, sf * stt * sp + cf * cp, cf * stt * sp - sf * cp],
                        [-stt, sf * ct, cf * ct]])
        v_air = r.y[k, 3:] - r_g.T @ r.wind[k]
        assert abs(np.linalg.norm(v_air) - r.airspeed_m_s[k]) <= 1e-9 * r.airspeed_m_s[k]
    df = r.to_dataframe()
    for col in ("u_cmd.u1", "actuators.F_1", "actuators_cmd.delta_E", "wind.e", "air.beta"):
        assert col in df.columns
    r.to_npz(tmp_path / "r.npz")
    back = st.SimulationResult.from_npz(tmp_path / "r.npz")
    assert back == r and np.array_equal(back.rate_limited_steps, r.rate_limited_steps)


def test_open_loop_is_the_passive_airship_and_moves_with_the_wind():
    base = dataclasses.replace(st.paper_scenario("ii"), controller=st.OpenLoop(), attitude_mode="level")
    still = _run(base, t=10.0, dt=1e-2, every=100)
    windy = _run(dataclasses.replace(base, wind=st.Wind(mean_m_s=(1.0, -2.0, 0.0))), t=10.0, dt=1e-2, every=100)
    drift = windy.x[-1, 3:] - still.x[-1, 3:]
    assert np.allclose(drift, [10.0, -20.0, 0.0], atol=1e-8)
    assert np.allclose(windy.x[:, :3], still.x[:, :3], atol=1e-12)


@pytest.mark.parametrize("kw, param", [
    (dict(thrust_max_n=-1.0), "actuators.thrust_max_n"),
    (dict(thrust_rate_n_s=10.0), "actuators.thrust_rate_n_s"),
    (dict(rudder_lag_s=0.0), "actuators.rudder_lag_s"),
])
def test_bad_actuators_name_the_parameter(kw, param):
    with pytest.raises(st.ConfigurationError) as e:
        st.Actuators(**kw)
    assert e.value.param == param


def test_bad_scenario_options_are_configuration_errors():
    with pytest.raises(st.ConfigurationError) as e:
        dataclasses.replace(st.paper_scenario("ii"), attitude_mode="banked")
    assert e.value.param == "attitude_mode"
    with pytest.raises(st.ConfigurationError) as e:
        dataclasses.replace(st.paper_scenario("ii"), wind={"mean": 3})
    assert e.value.param == "wind"
    # a mean wind as fast as the path makes the air-relative path speed vanish in mode "air"
    line = st.Line(start_m=(0.0, 0.0, -20000.0), velocity_m_s=(5.0, 0.0, 0.0))
    with pytest.raises(st.ConfigurationError):
        st.Scenario(trajectory=line, attitude_mode="air", wind=st.Wind(mean_m_s=(5.0, 0.0, 0.0)),
                    initial=st.InitialState(zeta_m=(0.0, 0.0, -20000.0)))
