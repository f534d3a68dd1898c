"""Property-based tests (hypothesis) of the public Python API (issue 5).

Random and adversarial parameters, initial states, gains, step sizes and horizons. For every
call the outcome is one of:

* a result whose arrays are all finite, with the expected number of samples at exactly
  ``k * dt_s``;
* a ``ConfigurationError`` naming the parameter (which appears in the message);
* a ``SimulationError`` (divergence, singularity, degenerate reference) with the simulated time
  and a finite ``partial`` result recorded up to it.

Anything else (``PanicException``, ``InternalError``, ``OverflowError``, ``TypeError``, a NaN in a
returned array, ...) fails the test. Horizons are at most 2 s and 20 000 steps, so each test runs
in a few seconds.
"""

from __future__ import annotations

import dataclasses as dc
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as hs

import stratotrack as st

ARRAYS = ("t", "x", "y", "x_ref", "y_ref", "z1", "z2", "theta_est", "u", "tau")
WIDTHS = {"t": None, "x": 6, "y": 6, "x_ref": 6, "y_ref": 6, "z1": 6, "z2": 6, "theta_est": 8, "u": 6, "tau": 6}
BASES = ("A", "B", "pid-actuator", "pid-force", "pid-acceleration", "line", "ce")
MAX_STEPS = 20_000

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much], database=None)

NAN, INF = float("nan"), float("inf")
ADVERSARIAL = (0.0, -0.0, -1.0, 1e-300, -1e-300, 5e-324, 1e-12, 1e12, 1e300, -1e300, 1.7976931348623157e308, NAN, INF, -INF)
WRONG_TYPES = ("1.0", None, True, [1.0], 10**400, 1j, object())


# --------------------------------------------------------------------------- outcome checks
def base_scenario(name: str) -> st.Scenario:
    if name in ("A", "B"):
        return st.paper_scenario("ii", gains=name)
    if name == "ce":
        return st.paper_scenario(name)
    if name.startswith("pid-"):
        return st.paper_scenario("pid", name[4:])
    return dc.replace(st.paper_scenario("ii"), trajectory=st.Line(velocity_m_s=(5.0, 0.0, -1.0)),
                      attitude_mode="level", initial=st.InitialState(zeta_m=(-50.0, 20.0, -19990.0)))


def outcome(fn):
    """``(value, None)`` or ``(None, exc)`` for one of our exceptions; anything else fails."""
    try:
        return fn(), None
    except st.InternalError as e:  # a caught Rust panic
        pytest.fail(f"InternalError (Rust panic): {e}")
    except (st.ConfigurationError, st.SimulationError) as e:
        return None, e
    except BaseException as e:  # PanicException derives from BaseException
        if type(e).__name__ == "PanicException":
            pytest.fail(f"PanicException escaped: {e}")
        raise AssertionError(f"unexpected {type(e).__module__}.{type(e).__name__}: {e}") from e


def check_result(res: st.SimulationResult, n_expected=None) -> None:
    assert isinstance(res, st.SimulationResult)
    n = res.n
    assert n >= 1
    for name in ARRAYS:
        arr = getattr(res, name)
        assert arr.dtype == np.float64 and arr.shape[0] == n
        if WIDTHS[name]:
            assert arr.shape == (n, WIDTHS[name])
        assert np.isfinite(arr).all(), f"non-finite values in {name}"
    assert np.isfinite(res.actuators).all()
    assert res.t[0] == 0.0 and np.all(np.diff(res.t) > 0)
    k = np.arange(n, dtype=np.float64) * res.record_every
    if res.record_every < 2**53:
        # steps 0, every, 2 every, ...; and the last step (t_final_s) when every does not divide
        regular = np.array_equal(res.t, k * res.dt_s)
        final = (n > 1 and res.success and np.array_equal(res.t[:-1], k[:-1] * res.dt_s)
                 and res.t[-1] == round(res.t_final_s / res.dt_s) * res.dt_s)
        assert regular or final, "samples are not at exactly k * dt_s (and the final step)"
    if n_expected is not None:
        assert n == n_expected


def check_config_error(e: st.ConfigurationError, allowed=None) -> None:
    assert isinstance(e, ValueError)
    assert isinstance(e.param, str) and e.param, e
    assert e.param in str(e) and e.reason and e.reason in str(e), str(e)
    assert len(str(e)) < 1000
    if allowed is not None:
        assert e.param.split(".")[0].split("[")[0] in allowed, (e.param, str(e))


def check_simulation_error(e: st.SimulationError, t_final: float, dt: float) -> None:
    assert isinstance(e, (st.DivergenceError, st.SingularityError, st.TrajectoryError)), type(e)
    assert e.t_s is not None and math.isfinite(e.t_s)
    assert dt * 0.5 <= e.t_s <= t_final * (1 + 1e-12) + 1e-300, (e.t_s, t_final)
    assert isinstance(e.state, str) and e.state
    assert "t = " in str(e)
    p = e.partial
    check_result(p)
    assert not p.success and p.status == str(e)
    assert p.t[-1] < e.t_s


def run_and_check(scn: st.Scenario, t_final, dt, every) -> None:
    sim = st.Simulator(scn)
    res, err = outcome(lambda: sim.run(t_final_s=t_final, dt_s=dt, record_every=every))
    event("run: ok" if err is None else f"run: {type(err).__name__}")
    if err is None:
        n_steps = round(t_final / dt)
        check_result(res, -(-n_steps // every) + 1)  # with the final step
        assert res.success
    elif isinstance(err, st.ConfigurationError):
        check_config_error(err, {"t_final_s", "dt_s", "record_every"})
    else:
        check_simulation_error(err, t_final, dt)


# --------------------------------------------------------------------------- strategies
def scaled(default: float, decades: float):
    if default == 0.0:
        return hs.floats(-10.0, 10.0)
    return hs.floats(-decades, decades).map(lambda e: default * 10.0**e)


def field_value(default, decades: float, adversarial: bool):
    """A value for a dataclass field with this default."""
    if isinstance(default, str):
        return hs.sampled_from([default])
    if isinstance(default, tuple):
        n = len(default)
        good = hs.tuples(*[field_value(d, decades, adversarial) for d in default])
        if not adversarial:
            return good
        return hs.one_of(good, hs.lists(hs.floats(), max_size=n + 2).map(tuple), hs.sampled_from(WRONG_TYPES))
    if not adversarial:
        return scaled(default, decades)
    return hs.one_of(scaled(default, decades), hs.sampled_from(ADVERSARIAL), hs.floats(), hs.sampled_from(WRONG_TYPES))


def overrides(cls, decades: float, adversarial: bool, max_size: int):
    fields = [f for f in dc.fields(cls) if f.name not in ("mode", "damping")]
    return hs.lists(hs.sampled_from(fields), max_size=max_size, unique_by=lambda f: f.name).flatmap(
        lambda fs: hs.fixed_dictionaries({f.name: field_value(f.default, decades, adversarial) for f in fs})
    )


@hs.composite
def recipes(draw, decades: float, adversarial: bool, max_size: int = 3):
    """A plain description of a scenario: a base and field overrides."""
    r = {"base": draw(hs.sampled_from(BASES))}
    for key, cls in (("plant", st.AirshipParams), ("initial", st.InitialState), ("limits", st.Limits)):
        r[key] = draw(overrides(cls, decades, adversarial, max_size))
    r["model"] = draw(hs.none() | overrides(st.AirshipParams, decades, adversarial, max_size))
    ctl = st.AdaptiveGains if r["base"] in ("A", "B", "line") else st.CEGains if r["base"] == "ce" else st.PidGains
    r["controller"] = draw(overrides(ctl, decades, adversarial, max_size))
    r["trajectory"] = draw(overrides(st.Line if r["base"] == "line" else st.Helix, decades, adversarial, max_size))
    r["theta_hat0"] = draw(hs.none() | field_value(st.PAPER_THETA_HAT0, decades, adversarial))
    r["munk"] = draw(hs.booleans())
    if adversarial:
        r["attitude_mode"] = draw(hs.none() | hs.sampled_from(["frenet", "level", "banked", 3]))
    return r


def build(r) -> st.Scenario:
    scn = base_scenario(r["base"])
    kw = {}
    for key in ("plant", "initial", "limits", "controller", "trajectory"):
        if r.get(key):
            kw[key] = dc.replace(getattr(scn, key), **r[key])
    if r.get("model") is not None:
        kw["model"] = dc.replace(scn.plant, **r["model"])
    if r.get("theta_hat0") is not None:
        kw["theta_hat0"] = r["theta_hat0"]
    if r.get("attitude_mode") is not None:
        kw["attitude_mode"] = r["attitude_mode"]
    kw["munk"] = r["munk"]
    return dc.replace(scn, **kw)


@hs.composite
def run_args(draw, t_max: float = 2.0):
    dt = draw(hs.one_of(hs.sampled_from([1e-3, 2e-3, 5e-3, 0.01, 0.02, 0.05, 0.1, 0.25, 0.5, 1.0]), hs.floats(1e-3, 1.0)))
    n = draw(hs.integers(0, min(MAX_STEPS, int(t_max / dt))))
    t_final = n * dt
    every = draw(hs.one_of(hs.integers(1, 50), hs.integers(1, 5000), hs.sampled_from([2**40, 2**62])))
    return t_final, dt, every


# --------------------------------------------------------------------------- properties
@settings(max_examples=150, **SETTINGS)
@given(recipes(decades=3.0, adversarial=True))
def test_adversarial_configuration_is_valid_or_named(r):
    """Any field may be garbage: building is a Scenario or a ConfigurationError."""
    scn, err = outcome(lambda: build(r))
    if err is not None:
        assert isinstance(err, st.ConfigurationError), f"{type(err).__name__} at construction: {err}"
        check_config_error(err)
    else:
        assert isinstance(scn, st.Scenario)
        st.Simulator(scn)  # a built scenario always gives a simulator


@settings(max_examples=100, **SETTINGS)
@given(recipes(decades=0.5, adversarial=False, max_size=4), run_args())
def test_perturbed_scenarios_run_finite_or_raise(r, args):
    """Plausible perturbations of every scenario kind, random step sizes and horizons."""
    scn, err = outcome(lambda: build(r))
    if err is not None:
        assert isinstance(err, st.ConfigurationError), err
        check_config_error(err)
        return
    run_and_check(scn, *args)


@settings(max_examples=80, **SETTINGS)
@given(recipes(decades=3.0, adversarial=False, max_size=2), run_args())
def test_wildly_scaled_scenarios_run_finite_or_raise(r, args):
    """Parameters off by up to three decades: most runs diverge, none may return NaN."""
    scn, err = outcome(lambda: build(r))
    if err is not None:
        check_config_error(err)
        return
    run_and_check(scn, *args)


def _log_gain():
    return hs.one_of(hs.floats(-6.0, 8.0).map(lambda e: 10.0**e), hs.sampled_from(ADVERSARIAL))


@settings(max_examples=100, **SETTINGS)
@given(_log_gain(), _log_gain(), _log_gain(), _log_gain(), hs.sampled_from([1e-3, 0.01, 0.1, 0.5]))
def test_extreme_adaptive_gains(k_p, k_d, k_z, delta, dt):
    """The gain conditions of docs/model.md section 6.1 are enforced exactly, by the dataclass
    when it is built; accepted gains run finite or raise."""
    gains, err = outcome(lambda: st.AdaptiveGains(k_p, k_d, k_z, delta))
    finite = all(map(math.isfinite, (k_p, k_d, k_z, delta)))
    positive = k_p > 0 and k_d > 0 and k_z > 0 and delta > 0
    d = k_z * (k_z - k_d) + k_p
    valid = finite and positive and delta >= 1.0 / k_d and abs(d) > 1e-9 * max(k_z * k_z, k_z * k_d, k_p)
    if not valid:
        assert isinstance(err, st.ConfigurationError), (k_p, k_d, k_z, delta)
        check_config_error(err, {"controller"})
        return
    assert err is None, err
    scn, err = outcome(lambda: dc.replace(st.paper_scenario("ii"), controller=gains))
    if err is not None:  # valid gains, but the closed loop is undefined at t = 0 (overflow)
        check_config_error(err, {"scenario"})
        return
    run_and_check(scn, 1.0 if dt < 0.5 else 2.0, dt, 10)


@settings(max_examples=60, **SETTINGS)
@given(hs.tuples(*[hs.one_of(hs.floats(-3.0, 6.0).map(lambda e: 10.0**e), hs.just(0.0)) for _ in range(3)]),
       hs.sampled_from(("actuator", "force", "acceleration")), hs.sampled_from([1e-3, 0.01, 0.1]))
def test_extreme_pid_gains(gains, mode, dt):
    kp, ki, kd = gains
    ctrl = st.PidGains(k_p=(kp,) * 6, k_i=(ki,) * 6, k_d=(kd,) * 6, mode=mode)
    scn, err = outcome(lambda: dc.replace(st.paper_scenario("pid", mode), controller=ctrl))
    if err is not None:
        check_config_error(err, {"scenario"})
        return
    run_and_check(scn, 1.0, dt, 7)


@settings(max_examples=80, **SETTINGS)
@given(
    hs.tuples(hs.floats(-4.0, 4.0), hs.floats(-1.6, 1.6), hs.floats(-50.0, 50.0)),
    hs.tuples(*[hs.floats(-3e3, 3e3)] * 3),
    hs.tuples(*[hs.floats(-12.0, 12.0)] * 3),
    hs.tuples(*[hs.floats(-1.2e3, 1.2e3)] * 3),
    hs.sampled_from(BASES),
    run_args(t_max=1.0),
)
def test_random_initial_states(gamma, dzeta, omega, upsilon, base, args):
    """Initial states anywhere (also beyond the limits): rejected at t = 0 or run/raise."""
    scn0 = base_scenario(base)
    zeta = tuple(z + dz for z, dz in zip(scn0.initial.zeta_m, dzeta))
    init = st.InitialState(gamma_rad=gamma, zeta_m=zeta, omega_rad_s=omega, upsilon_m_s=upsilon)
    scn, err = outcome(lambda: dc.replace(scn0, initial=init))
    if err is not None:
        check_config_error(err, {"initial", "scenario"})
        return
    run_and_check(scn, *args)


_ADV_TIME = hs.one_of(hs.floats(-1.0, 2.0), hs.sampled_from(ADVERSARIAL), hs.integers(-3, 3),
                      hs.sampled_from(WRONG_TYPES), hs.floats())


@settings(max_examples=150, **SETTINGS)
@given(hs.sampled_from(BASES), _ADV_TIME, _ADV_TIME,
       hs.one_of(hs.integers(-5, 100), hs.sampled_from([0, 2**63 - 1, 2**63, 2**70, 1.0, "3", None, True])))
def test_adversarial_run_arguments(base, t_final, dt, every):
    """Garbage horizons, step sizes and cadences: a result or a named ConfigurationError."""
    try:
        n = float(t_final) / float(dt)
        assume(not (math.isfinite(n) and MAX_STEPS < n < 1e11 + 1))  # valid but too long for a test
    except (TypeError, ValueError, OverflowError, ZeroDivisionError):
        pass
    sim = st.Simulator(base_scenario(base))
    res, err = outcome(lambda: sim.run(t_final_s=t_final, dt_s=dt, record_every=every))
    if err is None:
        check_result(res)
        assert res.t[-1] <= float(t_final)
    elif isinstance(err, st.ConfigurationError):
        check_config_error(err, {"t_final_s", "dt_s", "record_every"})
    else:
        check_simulation_error(err, float(t_final), float(dt))


# --------------------------------------------------------------------------- interpreter survival
def _fuzz_batch(seed: int, n: int) -> int:
    """Random adversarial scenarios and runs with numpy's RNG (no hypothesis): returns the number
    of runs that produced a result. Used in a subprocess to prove the interpreter survives."""
    rng = np.random.default_rng(seed)
    ok = 0
    pool = ADVERSARIAL + (1.0, 0.5, 2.0)
    for _ in range(n):
        scn = base_scenario(BASES[rng.integers(len(BASES))])
        try:
            plant = scn.plant
            for f in rng.choice([f.name for f in dc.fields(plant) if not isinstance(f.default, tuple)], 2):
                v = getattr(plant, f) * (10.0 ** rng.uniform(-3, 3) if rng.random() < 0.8 else pool[rng.integers(len(pool))])
                plant = dc.replace(plant, **{f: v})
            gains = scn.controller
            if isinstance(gains, st.AdaptiveGains):
                gains = st.AdaptiveGains(*[10.0 ** rng.uniform(-4, 6) for _ in range(4)])
            elif isinstance(gains, st.CEGains):
                gains = st.CEGains(*[10.0 ** rng.uniform(-14, 3) for _ in range(3)],
                                   damping=str(rng.choice(["inertial", "diagonal"])))
            init = st.InitialState(gamma_rad=tuple(rng.uniform(-1.6, 1.6, 3)), zeta_m=scn.initial.zeta_m,
                                   omega_rad_s=tuple(rng.normal(0, 1, 3)), upsilon_m_s=tuple(rng.normal(0, 20, 3)))
            scn = dc.replace(scn, plant=plant, controller=gains, initial=init)
            dt = float(rng.choice([1e-3, 0.01, 0.1, 0.5, 1.0]))
            st.Simulator(scn).run(t_final_s=float(rng.integers(0, 50)) * dt, dt_s=dt, record_every=int(rng.integers(1, 20)))
            ok += 1
        except (st.ConfigurationError, st.SimulationError):
            pass
    return ok


def test_interpreter_survives_fuzzing_in_subprocess():
    here = Path(__file__).resolve().parent
    code = f"import sys; sys.path.insert(0, {str(here)!r}); import test_properties as t; print(t._fuzz_batch(12345, 300))"
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert int(proc.stdout.strip()) > 0
