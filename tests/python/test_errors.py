"""Error handling of the public Python API (issue 5).

* the exception hierarchy and its attributes;
* every bad configuration / run argument raises ``ConfigurationError`` naming the parameter
  and its value;
* run-time failures raise the right ``SimulationError`` subclass with the simulated time, the
  state, its value and the finite part recorded so far (``.partial``);
* a scenario that fails at t = 0 is rejected at construction;
* malformed input to the private core never panics (no ``PanicException``/``InternalError``);
* Ctrl-C stops a long run promptly with ``KeyboardInterrupt`` carrying ``.partial``.
"""

from __future__ import annotations

import dataclasses as dc
import math
import pickle
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

import stratotrack as st
from stratotrack import _core

ROOT = Path(__file__).resolve().parents[2]
ARRAYS = ("t", "x", "y", "x_ref", "y_ref", "z1", "z2", "theta_est", "u", "tau")
PAPER = st.paper_scenario("ii")


def replace(obj, **kw):
    return dc.replace(obj, **kw)


def assert_finite_result(res: st.SimulationResult) -> None:
    assert isinstance(res, st.SimulationResult)
    for name in ARRAYS:
        arr = getattr(res, name)
        assert arr.dtype == np.float64
        assert arr.shape[0] == res.n
        assert np.isfinite(arr).all(), name
    assert np.isfinite(res.actuators).all()
    if res.n:
        assert res.t[0] == 0.0
        assert np.all(np.diff(res.t) > 0)


# --------------------------------------------------------------------------- hierarchy
def test_hierarchy():
    assert issubclass(st.ConfigurationError, st.StratotrackError)
    assert issubclass(st.ConfigurationError, ValueError)
    for cls in (st.DivergenceError, st.SingularityError, st.TrajectoryError):
        assert issubclass(cls, st.SimulationError)
        assert issubclass(cls, st.StratotrackError)
        assert not issubclass(cls, ValueError)
    assert issubclass(st.SimulationError, st.StratotrackError)
    assert issubclass(st.InternalError, st.StratotrackError)
    assert not issubclass(st.StratotrackError, (KeyboardInterrupt, ValueError))
    for name in st.errors.__all__:
        assert getattr(st, name) is getattr(st.errors, name)


def test_errors_doc_covers_every_exception():
    doc = (ROOT / "docs" / "errors.md").read_text()
    for name in st.errors.__all__ + ["KeyboardInterrupt", "partial", "t_s", "param"]:
        assert name in doc, name


# --------------------------------------------------------------------------- configuration
AS = st.AirshipParams
CONFIG_CASES = [
    # (id, builder, expected param, text that must be in the message)
    ("mass-negative", lambda: AS(mass_kg=-1.0), "plant.mass_kg", "-1"),
    ("mass-nan", lambda: AS(mass_kg=float("nan")), "plant.mass_kg", "nan"),
    ("mass-inf", lambda: AS(mass_kg=float("inf")), "plant.mass_kg", "inf"),
    ("mass-str", lambda: AS(mass_kg="5e4"), "plant.mass_kg", "'5e4'"),
    ("mass-none", lambda: AS(mass_kg=None), "plant.mass_kg", "None"),
    ("mass-bool", lambda: AS(mass_kg=True), "plant.mass_kg", "True"),
    ("mass-bigint", lambda: AS(mass_kg=10**400), "plant.mass_kg", "too large"),
    ("mass-hugeint", lambda: AS(mass_kg=10**5000), "plant.mass_kg", "unprintable"),
    ("mass-complex", lambda: AS(mass_kg=1j), "plant.mass_kg", "1j"),
    ("k-length", lambda: AS(k=(0.1, 0.2)), "plant.k", "exactly 3"),
    ("k-scalar", lambda: AS(k=0.5), "plant.k", "0.5"),
    ("k-string", lambda: AS(k="abc"), "plant.k", "'abc'"),
    ("k-range", lambda: AS(k=(0.1, 0.2, 1.5)), "plant.k[2]", "1.5"),
    ("y_p-zero", lambda: AS(y_p_m=0.0), "plant.y_p_m", "singular"),
    ("xi-pi/2", lambda: AS(xi_rad=math.pi / 2), "plant.xi_rad", "cos(xi)"),
    ("i_xz-huge", lambda: AS(i_xz_kg_m2=1e9), "plant.i_xz_kg_m2", "I_xz"),
    ("rho-zero", lambda: AS(rho_kg_m3=0.0), "plant.rho_kg_m3", "> 0"),
    ("kp-zero", lambda: st.AdaptiveGains(k_p=0.0), "controller.k_p", "> 0"),
    ("kd-negative", lambda: st.AdaptiveGains(k_d=-3.0), "controller.k_d", "-3"),
    ("delta-small", lambda: st.AdaptiveGains(k_d=3.0, delta=0.1), "controller.delta", "1/k_d"),
    ("D-zero", lambda: st.AdaptiveGains(k_p=2.0, k_d=3.0, k_z=1.0), "controller.k_z", "k_z^2 - k_z k_d + k_p"),
    ("pid-negative", lambda: st.PidGains(k_i=(-1.0,) * 6), "controller.k_i[0]", "-1"),
    ("pid-length", lambda: st.PidGains(k_p=(1.0,) * 5), "controller.k_p", "exactly 6"),
    ("pid-mode", lambda: st.PidGains(mode="torque"), "controller.mode", "torque"),
    ("helix-radius", lambda: st.Helix(radius_m=0.0), "trajectory.radius_m", "> 0"),
    ("helix-rate", lambda: st.Helix(rate_rad_s=0.0), "trajectory.rate_rad_s", "nonzero"),
    ("helix-center-nan", lambda: st.Helix(center_m=(0.0, float("nan"), 0.0)), "trajectory.center_m[1]", "nan"),
    ("line-rest", lambda: st.Line(velocity_m_s=(0.0, 0.0, 0.0)), "trajectory.velocity_m_s", "speed"),
    ("line-tiny", lambda: st.Line(velocity_m_s=(1e-300, 0.0, 0.0)), "trajectory.velocity_m_s", "1e-300"),
    ("initial-length", lambda: st.InitialState(zeta_m=(0.0, 0.0)), "initial.zeta_m", "exactly 3"),
    ("initial-pitch", lambda: st.InitialState(gamma_rad=(0.0, 1.55, 0.0)), "initial.theta", "1.55"),
    ("initial-rest", lambda: st.InitialState(upsilon_m_s=(0.0, 0.0, 0.0)), "initial.upsilon", "airspeed"),
    ("initial-fast", lambda: st.InitialState(upsilon_m_s=(2000.0, 0.0, 0.0)), "initial.upsilon_m_s", "2000"),
    ("initial-far", lambda: st.InitialState(zeta_m=(1e7, 0.0, -2e4)), "initial.zeta_m", "position error"),
    ("initial-spin", lambda: st.InitialState(omega_rad_s=(50.0, 0.0, 0.0)), "initial.omega_rad_s", "50"),
    ("limits-pitch", lambda: st.Limits(max_pitch_rad=2.0), "limits.max_pitch_rad", "pi/2"),
    ("limits-negative", lambda: st.Limits(max_speed_m_s=-1.0), "limits.max_speed_m_s", "-1"),
    ("theta_hat0-length", lambda: replace(PAPER, theta_hat0=(1.0,) * 7), "theta_hat0", "exactly 8"),
    ("theta_hat0-nan", lambda: replace(PAPER, theta_hat0=(float("nan"),) * 8), "theta_hat0[0]", "nan"),
    ("attitude-mode", lambda: replace(PAPER, attitude_mode="banked"), "attitude_mode", "banked"),
    ("munk-int", lambda: replace(PAPER, munk=1), "munk", "True or False"),
    ("name-int", lambda: replace(PAPER, name=3), "name", "3"),
    ("plant-dict", lambda: replace(PAPER, plant={}), "plant", "{}"),
    ("model-str", lambda: replace(PAPER, model="x"), "model", "'x'"),
    ("model-gravity", lambda: replace(PAPER, model=AS(g_m_s2=9.7)), "model.g_m_s2", "9.7"),
    ("pid-nominal-M", lambda: replace(PAPER, controller=st.PidGains(), theta_hat0=(-1.0,) * 8), "theta_hat0", "positive definite"),
    # A reference that is not defined at t = 0 is a configuration error (cause: TrajectoryError).
    ("line-frenet", lambda: replace(PAPER, trajectory=st.Line()), "trajectory", "curvature"),
    ("line-vertical", lambda: replace(PAPER, trajectory=st.Line(velocity_m_s=(0.0, 0.0, -1.0)), attitude_mode="level"),
     "trajectory", "horizontal speed"),
    ("helix-overflow", lambda: replace(PAPER, trajectory=st.Helix(radius_m=1e300)), "trajectory", "curvature"),
    ("helix-fast", lambda: replace(PAPER, trajectory=st.Helix(rate_rad_s=1e100)), "trajectory", "NaN"),
    ("gains-overflow", lambda: replace(PAPER, controller=st.AdaptiveGains(k_p=1e300)), "scenario", "u["),
    ("paper-key", lambda: st.paper_scenario("C"), "controller", "'C'"),
    ("simulator-arg", lambda: st.Simulator("A"), "scenario", "'A'"),
]


def _wrap(builder):
    """Build a whole scenario around a partial configuration object."""
    obj = builder()
    if isinstance(obj, st.AirshipParams):
        return replace(PAPER, plant=obj)
    if isinstance(obj, (st.AdaptiveGains, st.PidGains)):
        return replace(PAPER, controller=obj)
    if isinstance(obj, (st.Helix, st.Line)):
        return replace(PAPER, trajectory=obj)
    if isinstance(obj, st.InitialState):
        return replace(PAPER, initial=obj)
    if isinstance(obj, st.Limits):
        return replace(PAPER, limits=obj)
    return obj


@pytest.mark.parametrize("case", CONFIG_CASES, ids=[c[0] for c in CONFIG_CASES])
def test_bad_configuration_is_named(case):
    _, builder, param, text = case
    with pytest.raises(st.ConfigurationError) as info:
        _wrap(builder)
    e = info.value
    assert isinstance(e, ValueError)
    msg = str(e)
    assert e.param == param, msg
    assert e.param in msg and text in msg, msg
    assert e.value is not None and e.reason
    assert e.reason in msg
    assert len(msg) < 600, msg  # no 300-digit decimals


def test_failure_at_t0_chains_the_simulation_error():
    with pytest.raises(st.ConfigurationError) as info:
        replace(PAPER, trajectory=st.Line())
    cause = info.value.__cause__
    assert isinstance(cause, st.TrajectoryError)
    assert cause.t_s == 0.0 and cause.state.startswith("curvature") and cause.value == 0.0
    with pytest.raises(st.ConfigurationError) as info:
        replace(PAPER, initial=st.InitialState(upsilon_m_s=(2000.0, 0.0, 0.0)))
    assert isinstance(info.value.__cause__, st.DivergenceError)
    assert info.value.__cause__.value == 2000.0


RUN_CASES = [
    ("t-nan", dict(t_final_s=float("nan")), "t_final_s"),
    ("t-inf", dict(t_final_s=float("inf")), "t_final_s"),
    ("t-negative", dict(t_final_s=-1.0), "t_final_s"),
    ("t-str", dict(t_final_s="10"), "t_final_s"),
    ("t-none", dict(t_final_s=None), "t_final_s"),
    ("t-bigint", dict(t_final_s=10**400), "t_final_s"),
    ("t-not-multiple", dict(t_final_s=2.0, dt_s=0.3), "t_final_s"),
    ("t-below-half-step", dict(t_final_s=1.0, dt_s=1e300), "t_final_s"),
    ("dt-zero", dict(dt_s=0.0), "dt_s"),
    ("dt-negative", dict(dt_s=-1e-3), "dt_s"),
    ("dt-nan", dict(dt_s=float("nan")), "dt_s"),
    ("dt-bool", dict(dt_s=True), "dt_s"),
    ("too-many-steps", dict(t_final_s=1e9, dt_s=1e-3), "dt_s"),
    ("steps-overflow", dict(t_final_s=1e300, dt_s=1e-300), "dt_s"),
    ("too-many-samples", dict(t_final_s=1e8, dt_s=1.0, record_every=1), "record_every"),
    ("record-zero", dict(record_every=0), "record_every"),
    ("record-negative", dict(record_every=-3), "record_every"),
    ("record-float", dict(record_every=1.5), "record_every"),
    ("record-bool", dict(record_every=True), "record_every"),
    ("record-huge", dict(record_every=2**70), "record_every"),
    ("progress-int", dict(progress=5), "progress"),
]


@pytest.mark.parametrize("case", RUN_CASES, ids=[c[0] for c in RUN_CASES])
def test_bad_run_arguments_are_named(case):
    _, kw, param = case
    args = dict(t_final_s=1.0, dt_s=1e-3, record_every=10)
    args.update(kw)
    with pytest.raises(st.ConfigurationError) as info:
        st.Simulator(PAPER).run(**args)
    assert info.value.param == param
    assert param in str(info.value) and len(str(info.value)) < 600


def test_states_arguments_are_checked():
    sim = st.Simulator(PAPER)
    with pytest.raises(st.ConfigurationError, match="t_final_s"):
        sim.states(float("nan"))
    with pytest.raises(st.ConfigurationError, match="t_final_s"):
        sim.states(2000.0, 1e-3)  # 2e6 x 80 numbers: over the states() memory cap
    s = sim.states(0.01, 1e-3)
    assert s.shape == (11, sim.n_states) and np.isfinite(s).all()


def test_record_every_over_the_steps_records_the_final_state():
    # (issue 23: it recorded only t = 0, no final state)
    res = st.Simulator(PAPER).run(1.0, 1e-3, record_every=2**62)
    assert list(res.t) == [0.0, 1.0] and res.success


def test_zero_horizon():
    res = st.Simulator(PAPER).run(0.0, 1e-3)
    assert res.n == 1
    assert_finite_result(res)


# --------------------------------------------------------------------------- run-time failures
RUNTIME_CASES = [
    # (id, scenario, t_final, dt, class, state prefix)
    ("huge-step", PAPER, 2.0, 0.5, st.SingularityError, "x[1] (theta)"),
    ("pitch-limit", replace(PAPER, limits=st.Limits(max_pitch_rad=0.01)), 2.0, 1e-3, st.SingularityError, "x[1] (theta)"),
    ("airspeed-low", replace(PAPER, limits=st.Limits(min_airspeed_m_s=4.99)), 10.0, 1e-3, st.SingularityError, "airspeed"),
    ("rate-limit", replace(PAPER, limits=st.Limits(max_rate_rad_s=1e-3)), 1.0, 1e-3, st.DivergenceError, "y[0] (p)"),
    ("speed-limit", replace(PAPER, limits=st.Limits(max_speed_m_s=5.2)), 1.0, 1e-3, st.DivergenceError, "airspeed"),
    ("pid-actuator", st.paper_scenario("pid", "actuator"), 2.0, 1e-3, st.DivergenceError, "y[1] (q)"),
    ("nan-gain", replace(PAPER, controller=st.AdaptiveGains(delta=1e300)), 1.0, 1e-3, st.DivergenceError, "x[0]"),
]


@pytest.mark.parametrize("case", RUNTIME_CASES, ids=[c[0] for c in RUNTIME_CASES])
def test_runtime_failure_stops_with_partial(case):
    _, scn, t_final, dt, cls, state = case
    with pytest.raises(cls) as info:
        st.Simulator(scn).run(t_final, dt, record_every=1)
    e = info.value
    assert e.t_s is not None and 0.0 < e.t_s <= t_final
    assert e.state.startswith(state), e.state
    assert e.value is not None
    msg = str(e)
    assert f"t = {e.t_s} s" in msg, msg
    p = e.partial
    assert_finite_result(p)
    assert not p.success and p.status == msg
    # Recorded every step up to (not including) the failing one: the run stopped at once.
    assert p.n == round(e.t_s / dt)
    assert p.t[-1] < e.t_s
    # The exception pickles with its attributes (for multiprocessing users).
    e2 = pickle.loads(pickle.dumps(e))
    assert type(e2) is type(e) and e2.t_s == e.t_s and e2.state == e.state and e2.partial == p


def test_configuration_error_pickles():
    with pytest.raises(st.ConfigurationError) as info:
        replace(PAPER, plant=st.AirshipParams(mass_kg=-1.0))
    e2 = pickle.loads(pickle.dumps(info.value))
    assert isinstance(e2, st.ConfigurationError) and e2.param == "plant.mass_kg" and str(e2) == str(info.value)


def test_user_callback_error_propagates_with_partial():
    def cb(done, total):
        if done > 3000:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here") as info:
        st.Simulator(PAPER).run(10.0, 1e-3, record_every=100, progress=cb)
    assert_finite_result(info.value.partial)
    assert 0 < info.value.partial.t[-1] < 10.0


# --------------------------------------------------------------------------- core hardening
class _BadFloat:
    def __float__(self):
        raise ArithmeticError("no float for you")


class _BadIter:
    def __iter__(self):
        raise OSError("broken iterator")


class _LyingLen:
    def __len__(self):
        return 3

    def __iter__(self):
        return iter([1.0] * 50)


def _mutations():
    base = PAPER.to_config()
    yield {}
    yield {"plant": []}
    for key in list(base):
        cfg = dict(base)
        del cfg[key]
        yield cfg
        for bad in (None, 1.5, "x", [], {}, _BadFloat(), _BadIter(), _LyingLen(), float("nan"), 10**400):
            cfg = dict(base)
            cfg[key] = bad
            yield cfg
    for sub in ("plant", "model", "trajectory", "controller", "initial", "limits"):
        for field in list(base[sub]):
            for bad in (None, "1", [1.0, 2.0], _BadFloat(), _BadIter(), _LyingLen(), float("inf"), -1e308, 10**400, True):
                cfg = dict(base)
                cfg[sub] = dict(base[sub])
                cfg[sub][field] = bad
                yield cfg


def test_core_never_panics_on_malformed_config():
    n = 0
    for cfg in _mutations():
        n += 1
        try:
            _core.Simulator(cfg)
        except (st.ConfigurationError, TypeError):
            pass
        except BaseException as e:  # pragma: no cover - the point of the test
            pytest.fail(f"{type(e).__module__}.{type(e).__name__} escaped for {cfg!r}: {e}")
    assert n > 300


def test_core_actuators_input_checked():
    with pytest.raises(st.ConfigurationError):
        _core.actuators(np.zeros((3, 5)))
    with pytest.raises(TypeError):
        _core.actuators(np.zeros(6))
    assert _core.actuators(np.zeros((0, 6))).shape == (0, 6)


# --------------------------------------------------------------------------- Ctrl-C
def test_ctrl_c_interrupts_promptly():
    script = textwrap.dedent(
        """
        import sys, time
        import stratotrack as st
        sim = st.Simulator(st.paper_scenario("ii"))
        print("ready", flush=True)
        t0 = time.perf_counter()
        try:
            sim.run(t_final_s=1e5, dt_s=1e-3, record_every=1000)
        except KeyboardInterrupt as e:
            p = e.partial
            ok = (isinstance(p, st.SimulationResult) and p.n > 1 and 0 < p.t[-1] <= e.t_s < 1e5
                  and "interrupted at t =" in str(e))
            print("interrupted", p.n, p.t[-1], time.perf_counter() - t0, ok, flush=True)
            sys.exit(0 if ok else 3)
        print("finished", flush=True)
        sys.exit(4)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(1.0)
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=10)
        latency = time.perf_counter() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, (out, err)
    assert out.startswith("interrupted"), (out, err)
    assert latency < 2.0, latency


def test_ctrl_c_uncaught_exits_with_keyboard_interrupt():
    script = "import stratotrack as st; print('ready', flush=True); st.Simulator().run(1e5, 1e-3, 1000)"
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(0.5)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode != 0
    assert "KeyboardInterrupt" in err and "simulation interrupted at t =" in err, err
