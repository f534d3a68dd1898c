"""The Gymnasium environment stratotrack/AirshipTracking-v0: the env checker, reproducible
resets, scaled actions, the documented reward, termination on a simulation error and
truncation at t_final."""

import dataclasses
import math

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import stratotrack as st  # noqa: E402
import stratotrack.gym as stg  # noqa: E402
from stratotrack.gym import AirshipTrackingEnv  # noqa: E402


def _roll(env, seed, n, actions):
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for a in actions[:n]:
        obs, r, term, trunc, info = env.step(a)
        out.append(np.append(obs, r))
        if term or trunc:
            break
    return out


def test_registered_and_check_env_passes():
    from gymnasium.utils.env_checker import check_env

    assert stg.ENV_ID in gym.registry
    env = gym.make(stg.ENV_ID, t_final_s=5.0)
    check_env(env.unwrapped, skip_render_check=True)
    assert env.observation_space.shape == (len(stg.OBS_LABELS),) == (21,)
    assert env.action_space.shape == (6,)


def test_reset_seed_is_reproducible_and_draws_the_turbulence():
    env = AirshipTrackingEnv(t_final_s=10.0)
    actions = np.random.default_rng(0).uniform(-1, 1, (50, 6)).astype(np.float32)
    a = _roll(env, 7, 50, actions)
    seed_a = env.scenario.wind.turbulence.seed
    b = _roll(env, 7, 50, actions)
    assert env.scenario.wind.turbulence.seed == seed_a
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)
    c = _roll(env, 8, 50, actions)
    assert env.scenario.wind.turbulence.seed != seed_a
    assert not np.array_equal(a[-1], c[-1])  # another turbulence: another episode


def test_monte_carlo_plant_per_episode():
    env = AirshipTrackingEnv(t_final_s=1.0, monte_carlo={"mass_kg": 0.05})
    env.reset(seed=1)
    m1 = env.scenario.plant.mass_kg
    env.reset(seed=2)
    m2 = env.scenario.plant.mass_kg
    env.reset(seed=1)
    assert env.scenario.plant.mass_kg == m1 != m2
    assert m1 != env.base.plant.mass_kg


def test_actions_are_scaled_to_the_actuator_limits():
    env = AirshipTrackingEnv(t_final_s=1.0)
    act = env.base.actuators
    np.testing.assert_allclose(env.command(-np.ones(6)), [0, 0, -math.pi, -math.pi, -act.rudder_max_rad,
                                                          -act.elevator_max_rad])
    np.testing.assert_allclose(env.command(np.ones(6)), [act.thrust_max_n, act.thrust_max_n, math.pi, math.pi,
                                                         act.rudder_max_rad, act.elevator_max_rad])
    np.testing.assert_allclose(env.command(5 * np.ones(6)), env.command(np.ones(6)))  # clipped
    tau = AirshipTrackingEnv(t_final_s=1.0, action="tau")
    arm = max(abs(tau.base.plant.x_p_m), abs(tau.base.plant.y_p_m), abs(tau.base.plant.z_p_m))
    np.testing.assert_allclose(tau.command(np.ones(6)), [2e4 * arm] * 3 + [2e4] * 3)
    with pytest.raises(st.ConfigurationError) as e:
        AirshipTrackingEnv(scenario=st.paper_scenario("ii"))  # no limits: a scale is needed
    assert e.value.param == "action_scale"


def test_the_reward_is_the_documented_one():
    env = AirshipTrackingEnv(t_final_s=2.0, position_scale_m=50.0, attitude_scale_rad=0.2, effort_weight=0.3)
    env.reset(seed=0)
    a = np.full(6, 0.5, dtype=np.float32)
    obs, r, term, trunc, info = env.step(a)
    z1 = obs[:6]
    want = -0.1 * (np.linalg.norm(z1[3:]) / 50.0 + np.max(np.abs(z1[:3])) / 0.2 + 0.3 * 0.25)
    assert r == pytest.approx(want, rel=1e-12)
    assert info["position_error_m"] == pytest.approx(np.linalg.norm(z1[3:]), rel=1e-15)
    assert info["t_s"] == pytest.approx(0.1, abs=1e-12)


def test_truncated_at_t_final():
    env = AirshipTrackingEnv(t_final_s=1.0)
    env.reset(seed=0)
    flags = [env.step(np.zeros(6, dtype=np.float32))[3] for _ in range(10)]
    assert flags == [False] * 9 + [True]
    res = env.result()
    assert res.t[-1] == pytest.approx(1.0, abs=1e-12)


def test_terminates_on_a_simulation_error_with_the_reason():
    # full thrust on one side of the paper's (unlimited) airship: the airspeed or the attitude
    # leaves the model's range within the episode
    scn = st.paper_scenario("ii")
    env = AirshipTrackingEnv(scenario=scn, t_final_s=600.0, dt_s=0.01, action_scale=[1e9, 1e9, math.pi, 1, 1, 1])
    env.reset(seed=0)
    a = np.array([1, -1, 0.5, -0.5, 1, 1], dtype=np.float32)
    for _ in range(env.n_steps):
        obs, r, term, trunc, info = env.step(a)
        if term or trunc:
            break
    assert term and not trunc
    assert r == -env.failure_penalty
    assert info["error"] in ("DivergenceError", "SingularityError", "TrajectoryError") and info["reason"]
    assert info["t_s"] < 600.0


def test_bad_arguments_are_named():
    for kw, param in (({"control_period_s": 0.0}, "control_period_s"), ({"action": "force"}, "action"),
                      ({"t_final_s": 1.05}, "t_final_s"), ({"action": "tau", "tau_scale": [1, 2]}, "tau_scale")):
        with pytest.raises(st.ConfigurationError) as e:
            AirshipTrackingEnv(**kw)
        assert e.value.param == param
    base = st.stratosphere_scenario("ii")
    env = AirshipTrackingEnv(scenario=dataclasses.replace(base, name="mine"), t_final_s=1.0)
    assert env.base.name == "mine" and env.base.sample_period_s == 0.1
