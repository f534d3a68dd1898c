"""Python controllers in the loop (st.Controller, Simulator.run(controller=...)): the Python
port of the PID against the built-in PID sampled at the same period, the sliding-mode law
against its closed-loop property, and the errors (a controller that raises, bad commands,
Ctrl-C in a callback)."""

import dataclasses
import math

import numpy as np
import pytest

import stratotrack as st
from stratotrack.controllers import PID, SlidingMode

SIGNALS = ("x", "y", "z1", "z2", "u", "actuators")


def _close(a, b, rtol=1e-12):
    """Every signal of ``a`` equals ``b``'s to ``rtol`` relative to the signal's largest
    magnitude (per column; a signal that is zero throughout must be zero)."""
    assert a.t.shape == b.t.shape
    np.testing.assert_array_equal(a.t, b.t)
    for name in SIGNALS:
        x, y = getattr(a, name), getattr(b, name)
        scale = np.max(np.abs(y), axis=0)
        err = np.max(np.abs(x - y), axis=0)
        assert np.all(err <= rtol * scale), (name, err / np.where(scale > 0, scale, 1.0))


def _sampled(scn, ts):
    return dataclasses.replace(scn, sample_period_s=ts)


@pytest.mark.parametrize("mode, t_final", [("acceleration", 5.0), ("force", 5.0), ("actuator", 0.2)])
def test_python_pid_equals_builtin_sampled_pid_ideal(mode, t_final):
    # Ts = dt = 1e-3 s (the paper's step; at 1e-2 s K_d Ts = 2.12 > 2 makes the sampled
    # acceleration-mode PID unstable, the built-in and the port alike)
    dt = 1e-3
    scn = _sampled(st.paper_scenario("pid", pid_mode=mode), dt)
    builtin = st.Simulator(scn).run(t_final_s=t_final, dt_s=dt, record_every=1)
    ours = st.Simulator(scn).run(t_final_s=t_final, dt_s=dt, record_every=1, controller=PID(scn.controller))
    assert builtin.success and ours.success
    _close(ours, builtin)


def test_python_pid_equals_builtin_sampled_pid_with_actuators_and_wind():
    dt = 0.02
    scn = _sampled(st.stratosphere_scenario("pid"), dt)
    assert scn.actuators is not None and scn.wind is not None and scn.wind.turbulence is not None
    builtin = st.Simulator(scn).run(t_final_s=60.0, dt_s=dt, record_every=1)
    ours = st.Simulator(scn).run(t_final_s=60.0, dt_s=dt, record_every=1, controller=PID(scn.controller))
    assert builtin.success and ours.success
    assert np.any(builtin.actuators != builtin.actuators_cmd)  # the lags and limits are at work
    _close(ours, builtin)


def test_python_pid_equals_builtin_sampled_pid_on_the_same_sensors():
    """Output feedback: both read the same noisy, biased, delayed measurement."""
    dt = 0.02
    sensors = st.Sensors(attitude_sigma_rad=1e-3, position_sigma_m=0.5, position_bias_m=(1.0, -2.0, 0.5),
                         rates_sigma_rad_s=1e-4, rates_delay=2, velocity_sigma_m_s=0.05, seed=11)
    scn = dataclasses.replace(_sampled(st.stratosphere_scenario("pid"), 0.1), sensors=sensors)
    builtin = st.Simulator(scn).run(t_final_s=60.0, dt_s=dt, record_every=5)
    ours = st.Simulator(scn).run(t_final_s=60.0, dt_s=dt, record_every=5, controller=PID(scn.controller))
    assert builtin.success and ours.success
    _close(ours, builtin)
    exact = st.Simulator(dataclasses.replace(scn, sensors=None)).run(t_final_s=60.0, dt_s=dt, record_every=5)
    assert np.max(np.abs(exact.x - builtin.x)) > 1e-3  # the sensors change the run


def test_the_comparison_can_fail():
    """The same check sees a change of one gain by 1e-6 relative."""
    dt = 1e-3
    scn = _sampled(st.paper_scenario("pid", pid_mode="force"), dt)
    builtin = st.Simulator(scn).run(t_final_s=1.0, dt_s=dt, record_every=1)
    g = scn.controller
    off = dataclasses.replace(g, k_p=tuple(k * (1 + 1e-6) for k in g.k_p))
    ours = st.Simulator(scn).run(t_final_s=1.0, dt_s=dt, record_every=1, controller=PID(off))
    with pytest.raises(AssertionError):
        _close(ours, builtin)


def test_sliding_mode_on_the_nominal_model_decays_at_k_s():
    """With theta_hat0 = the true theta (ideal actuators, still air, the model = the plant)
    the computed torque is exact: s = z2 + lambda z1 obeys sdot = -k_s s between samples up
    to the zero-order hold, so |s| decays as exp(-k_s t) (Ts = dt = 0.01 s: within 2 %)."""
    base = st.paper_scenario("pid")
    scn = _sampled(dataclasses.replace(base, theta_hat0=base.plant.theta()), 0.01)
    law = SlidingMode(lambda_per_s=0.2, k_s_per_s=0.5)
    res = st.Simulator(scn).run(t_final_s=10.0, dt_s=0.01, record_every=10, controller=law)
    s = res.z2 + 0.2 * res.z1
    ratio = np.linalg.norm(s, axis=1) / np.linalg.norm(s[0])
    want = np.exp(-0.5 * res.t)
    np.testing.assert_allclose(ratio, want, rtol=0.02)


def test_sliding_mode_tracks_the_paper_helix():
    scn = _sampled(st.paper_scenario("pid"), 0.1)
    res = st.Simulator(scn).run(t_final_s=200.0, dt_s=0.01, record_every=100,
                                controller=SlidingMode(lambda_per_s=0.2, k_s_per_s=0.5))
    pos = np.linalg.norm(res.z1[:, 3:], axis=1)
    assert res.success and pos[-1] < 1e-2 * pos[0], pos[[0, -1]]


class Raises:
    output = "u"

    def __init__(self, at_s, exc):
        self.at_s, self.exc = at_s, exc

    def reset(self, scenario, t0_s):
        pass

    def update(self, t_s, m):
        if t_s >= self.at_s:
            raise self.exc
        return np.zeros(6)


def _scn():
    return _sampled(st.paper_scenario("pid"), 0.1)


def test_a_controller_that_raises_stops_the_run_with_the_partial_result():
    with pytest.raises(st.ControllerError) as e:
        st.Simulator(_scn()).run(t_final_s=5.0, dt_s=0.01, record_every=10, controller=Raises(1.0, KeyError("boom")))
    err = e.value
    assert isinstance(err.__cause__, KeyError) and "boom" in str(err) and "at t = 1 s" in str(err)
    assert isinstance(err, st.SimulationError) and err.t_s == pytest.approx(1.0, abs=1e-12)
    assert isinstance(err.result, st.SimulationResult) and err.partial is err.result
    assert err.result.t[-1] == pytest.approx(1.0, abs=1e-12) and err.result.t[0] == 0.0


@pytest.mark.parametrize("command, field", [
    (np.zeros(5), "shape (5,)"),
    (np.zeros((6, 1)), "shape (6, 1)"),
    ("abc", "is not 6 numbers"),
    (np.array([0, 0, 0, np.nan, 0, 0]), "u[3] (u4 = F_2 sin mu_2 (N)) = nan"),
    (np.array([0, 0, 0, 0, 0, np.inf]), "u[5] (u6 = delta_E (rad)) = inf"),
])
def test_a_bad_command_names_the_sample_time_and_the_field(command, field):
    class Bad(Raises):
        def update(self, t_s, m):
            return command if t_s >= 0.5 else np.zeros(6)

    with pytest.raises(st.ControllerError) as e:
        st.Simulator(_scn()).run(t_final_s=2.0, dt_s=0.01, record_every=10, controller=Bad(0, None))
    assert field in str(e.value) and "t = 0.5" in str(e.value), str(e.value)
    assert e.value.result.t[-1] == pytest.approx(0.5, abs=1e-12)


def test_ctrl_c_inside_a_callback_stops_the_run():
    with pytest.raises(KeyboardInterrupt) as e:
        st.Simulator(_scn()).run(t_final_s=5.0, dt_s=0.01, record_every=10, controller=Raises(0.3, KeyboardInterrupt()))
    assert isinstance(e.value.partial, st.SimulationResult)
    assert e.value.result.t[-1] == pytest.approx(0.3, abs=1e-12)


def test_reset_that_raises_is_chained():
    class BadReset(Raises):
        def reset(self, scenario, t0_s):
            raise RuntimeError("no")

    with pytest.raises(st.ControllerError) as e:
        st.Simulator(_scn()).run(t_final_s=1.0, dt_s=0.01, controller=BadReset(0, None))
    assert isinstance(e.value.__cause__, RuntimeError)


def test_the_protocol_and_the_configuration_errors():
    assert isinstance(PID(), st.Controller) and isinstance(SlidingMode(), st.Controller)
    assert PID().output == "tau" and PID(st.PidGains(mode="actuator")).output == "u"
    with pytest.raises(st.ConfigurationError) as e:  # no sample period
        st.Simulator(st.paper_scenario("pid")).run(t_final_s=1.0, controller=PID())
    assert e.value.param == "sample_period_s"

    class NoOutput:
        output = "force"

        def reset(self, s, t):
            pass

        def update(self, t, m):
            return np.zeros(6)

    with pytest.raises(st.ConfigurationError) as e:
        st.Simulator(_scn()).run(t_final_s=1.0, controller=NoOutput())
    assert e.value.param == "controller.output"
    with pytest.raises(st.ConfigurationError) as e:
        st.Simulator(_scn()).run(t_final_s=1.0, controller=object())
    assert e.value.param == "controller"


def test_the_controller_sees_the_sample_instants_and_progress_is_reported():
    seen, calls = [], []

    class Spy(Raises):
        def reset(self, scenario, t0_s):
            seen.clear()
            assert scenario.controller.output == "u" and t0_s == 0.0

        def update(self, t_s, m):
            seen.append((t_s, m.t_s))
            return np.zeros(6)

    st.Simulator(_scn()).run(t_final_s=3.0, dt_s=0.01, record_every=10, controller=Spy(0, None),
                             progress=lambda d, n: calls.append((d, n)))
    ts = np.array([t for t, _ in seen])
    np.testing.assert_allclose(ts, 0.1 * np.arange(31), rtol=0, atol=1e-12)  # and t_final, for the last record
    assert all(a == b for a, b in seen)
    assert calls[-1] == (30, 30) and all(n == 30 for _, n in calls)


def test_compare_runs_python_controllers_next_to_builtins():
    pytest.importorskip("xarray")
    base = _scn()
    cmp = st.compare({"python PID": PID(), "built-in PID": base}, t_final_s=2.0, dt_s=0.01, record_every=10,
                     base=base)
    ds = cmp.dataset
    assert list(ds["entry"].values) == ["python PID", "built-in PID"]
    a, b = (float(ds["rms_position_error_m"].sel(entry=n)) for n in ("python PID", "built-in PID"))
    assert math.isclose(a, b, rel_tol=1e-10)
