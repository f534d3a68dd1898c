"""Reliability of a run's arguments and results (issue 23): the adaptive path has the RK4
path's resource limits, a zero absolute tolerance is refused, every ConfigurationError names its
parameter, flags take real and numpy bools only, ``from_npz`` names missing arrays and reads
what ``to_npz`` wrote, a ``record_every`` longer than the run records the final state, level-mode messages."""

from __future__ import annotations

import dataclasses
import io
import math
import zipfile

import numpy as np
import pytest

import stratotrack as st
from stratotrack.run.args import MAX_BATCH_SAMPLES, plan_run

PAPER = st.paper_scenario("ii")
N_STATES = st.Simulator(PAPER).n_states


# --------------------------------------------------------------------------- adaptive limits
def test_adaptive_batch_over_the_sample_limit_names_record_dt_s():
    per_run = 5_000_001  # t_final_s / record_dt_s + 1
    n_runs = MAX_BATCH_SAMPLES // per_run + 1
    with pytest.raises(st.ConfigurationError, match="over the batch limit") as e:
        plan_run(5e4, 1e-3, 1, st.Adaptive(record_dt_s=0.01), [N_STATES] * n_runs)
    assert e.value.param == "record_dt_s"


def test_adaptive_step_count_limit_as_rk4():
    # RK4 refuses more than 1e11 steps; the adaptive path takes at least t_final_s / h_max_s
    with pytest.raises(st.ConfigurationError, match="over the limit") as e:
        plan_run(2e5, 1e-3, 100, st.Adaptive(record_dt_s=100.0, h_min_s=1e-12, h_max_s=1e-6), [N_STATES])
    assert e.value.param == "h_max_s"


def test_adaptive_kept_step_history_is_bounded():
    from stratotrack.run.args import MAX_KEPT_STEPS

    integ = st.Adaptive(record_dt_s=1.0, h_min_s=1e-6, h_max_s=1e-3, keep_steps=True)
    with pytest.raises(st.ConfigurationError, match="kept steps") as e:
        plan_run(MAX_KEPT_STEPS * 1e-3 * 2, 1e-3, 100, integ, [N_STATES])
    assert e.value.param == "keep_steps"
    plan_run(100.0, 1e-3, 100, integ, [N_STATES])  # a short run keeps its steps


# --------------------------------------------------------------------------- atol
@pytest.mark.parametrize("atol, param", [(0.0, "atol"), (-1e-9, "atol"), ([1e-8] * 5 + [0.0], "atol[5]")])
def test_zero_or_negative_atol_is_refused(atol, param):
    with pytest.raises(st.ConfigurationError, match="> 0") as e:
        st.Adaptive(atol=atol)
    assert e.value.param == param


# --------------------------------------------------------------------------- every error names its parameter
class _Closed:
    status = "closed"

    def submit(self):  # pragma: no cover - never called
        pass


BAD_INPUTS = [
    ("client", lambda: st.run_study([PAPER], t_final_s=0.1, client=object())),
    ("progress", lambda: st.run_study([PAPER], t_final_s=0.1, progress="yes")),
    ("threads", lambda: st.run_study([PAPER], t_final_s=0.1, threads=0)),
    ("traces_every", lambda: st.run_study([PAPER], t_final_s=0.1, traces_every=-1)),
    ("settings", lambda: st.run_study([PAPER], t_final_s=0.1, settings={"a": 1})),
    ("client", lambda: st.run_study([PAPER], t_final_s=0.1, client=_Closed())),
    ("atol", lambda: st.Adaptive(atol=0.0)),
    ("keep_steps", lambda: st.Adaptive(keep_steps="yes")),
    ("munk", lambda: dataclasses.replace(PAPER, munk=1)),
    ("wind", lambda: st.stratosphere_scenario(wind="no")),
    ("record_every", lambda: st.Simulator(PAPER).run(t_final_s=0.01, record_every=0)),
    ("dt_s", lambda: st.Simulator(PAPER).run(t_final_s=1.0, dt_s="1e-3")),
    ("limits.max_pitch_rad", lambda: st.Limits(max_pitch_rad=-0.1)),
    ("path", lambda: st.SimulationResult.from_npz(io.BytesIO(b"not a zip"))),
]


@pytest.mark.parametrize("param, make", BAD_INPUTS, ids=[f"{i}-{p}" for i, (p, _) in enumerate(BAD_INPUTS)])
def test_every_configuration_error_names_its_parameter(param, make):
    with pytest.raises(st.ConfigurationError) as e:
        make()
    assert e.value.param == param
    assert e.value.reason and e.value.value is not None


# --------------------------------------------------------------------------- flags
@pytest.mark.parametrize("make", [
    lambda v: st.stratosphere_scenario(wind=v),
    lambda v: st.stratosphere_scenario(actuators=v),
    lambda v: st.Adaptive(keep_steps=v),
    lambda v: dataclasses.replace(PAPER, munk=v),
])
def test_flags_take_python_and_numpy_bools_and_refuse_the_rest(make):
    for v in (True, False, np.True_, np.False_):
        make(v)
    for v in ("no", "False", 0, 1, None, 1.0):
        with pytest.raises(st.ConfigurationError, match="True or False"):
            make(v)


def test_numpy_bools_give_the_same_scenario_as_python_bools():
    assert st.stratosphere_scenario(wind=np.False_) == st.stratosphere_scenario(wind=False)
    assert st.stratosphere_scenario(wind=np.False_).wind is None
    assert st.Adaptive(keep_steps=np.True_).keep_steps is True


def test_progress_takes_a_numpy_bool_as_a_bool():
    res = st.Simulator(PAPER).run(t_final_s=0.1, record_every=10, progress=np.False_)
    assert res.success
    st.run_batch([PAPER], t_final_s=0.1, record_every=10, progress=np.False_)


# --------------------------------------------------------------------------- npz files
@pytest.fixture(scope="module")
def short_run():
    return st.Simulator(PAPER).run(t_final_s=0.2, record_every=50)


def test_to_npz_writes_exactly_the_path_that_from_npz_reads(short_run, tmp_path):
    path = tmp_path / "run.dat"
    short_run.to_npz(path)
    assert path.exists() and not (tmp_path / "run.dat.npz").exists()
    assert st.SimulationResult.from_npz(path) == short_run
    short_run.to_npz(str(tmp_path / "run.npz"))
    assert st.SimulationResult.from_npz(tmp_path / "run.npz") == short_run


def test_from_npz_names_every_missing_array(short_run, tmp_path):
    full = tmp_path / "full.npz"
    short_run.to_npz(full)
    with np.load(full) as f:
        kept = {k: f[k] for k in f.files if k not in ("u_cmd", "tau")}
    part = tmp_path / "part.npz"
    np.savez(part, **kept)
    with pytest.raises(st.ConfigurationError) as e:
        st.SimulationResult.from_npz(part)
    msg = str(e.value)
    assert "u_cmd" in msg and "tau" in msg and "missing" in msg
    assert "truncated or corrupted" not in msg
    assert e.value.param == "path"
    assert zipfile.is_zipfile(part)


# --------------------------------------------------------------------------- earlier round
def test_record_every_over_the_steps_of_the_run_records_the_final_state():
    # (refused in the previous round; the core now records the last step whatever record_every)
    over = st.Simulator(PAPER).run(t_final_s=0.5, dt_s=1e-3, record_every=1000)
    res = st.Simulator(PAPER).run(t_final_s=0.5, dt_s=1e-3, record_every=500)
    assert list(over.t) == [0.0, 0.5] and np.array_equal(over.x, res.x) and np.array_equal(over.u, res.u)
    assert res.n == 2 and res.t[-1] == 0.5
    assert st.Simulator(PAPER).run(t_final_s=0.0, record_every=1000).n == 1


def test_negative_max_pitch_is_blamed_on_the_limit():
    # (already right on main: a guard)
    for bad in (-0.1, 0.0, -math.pi):
        with pytest.raises(st.ConfigurationError) as e:
            dataclasses.replace(PAPER, limits=st.Limits(max_pitch_rad=bad))
        assert e.value.param == "limits.max_pitch_rad"


def test_level_mode_zero_horizontal_speed_says_level_needs_a_horizontal_speed():
    with pytest.raises(st.ConfigurationError) as e:
        dataclasses.replace(PAPER, trajectory=st.Line(velocity_m_s=(0.0, 0.0, 1.0)), attitude_mode="level")
    msg = str(e.value)
    assert e.value.param == "trajectory"
    assert "non-zero horizontal path speed" in msg
    assert "Frenet" not in msg and 'use attitude_mode="level"' not in msg


# --------------------------------------------------------------------------- NaN wind
@pytest.mark.parametrize("change", [
    # a point hull (no cut at the hull, which would refuse the band at construction: below)
    lambda w: dataclasses.replace(w, turbulence=dataclasses.replace(w.turbulence, length_m=1e-300, hull_length_m=0.0)),
    lambda w: dataclasses.replace(w, shear_per_m=(0.0, 1e300, 0.0)),
], ids=["vanishing-turbulence-length", "huge-shear"])
def test_a_non_finite_wind_is_a_divergence_naming_the_wind(change):
    base = st.stratosphere_scenario()
    scn = dataclasses.replace(base, wind=change(base.wind))
    with pytest.raises(st.DivergenceError) as e:
        st.Simulator(scn).run(t_final_s=1.0)
    assert e.value.state.startswith("wind") and "non-finite" in str(e.value)
    assert "singular" not in str(e.value)
    assert e.value.t_s > 0.0 and e.value.partial is not None


def test_a_vanishing_turbulence_length_with_a_hull_is_refused_naming_the_hull():
    # the band's lower end 1e-2 V / L = 8e298 rad/s lies above the hull's cut 2 pi V / 230 m
    base = st.stratosphere_scenario()
    wind = dataclasses.replace(base.wind, turbulence=dataclasses.replace(base.wind.turbulence, length_m=1e-300))
    with pytest.raises(st.ConfigurationError) as e:
        dataclasses.replace(base, wind=wind)
    assert e.value.param == "wind.turbulence.hull_length_m" and "band" in str(e.value)


# --------------------------------------------------------------------------- heading flips
def _reversing(mode: str) -> st.Scenario:
    # north and back at constant altitude (x = 100 sin(0.1 t + 0.3)): the path velocity passes
    # through zero at t = (pi/2 - 0.3) / 0.1 = 12.708 s, and the desired heading flips by pi
    path = st.Fourier(offset_m=(0.0, 0.0, -20000.0), terms=[("x", 100.0, 0.1, 0.3)])
    initial = dataclasses.replace(PAPER.initial, zeta_m=(100.0 * math.sin(0.3), 0.0, -20000.0),
                                  gamma_rad=(0.0, 0.0, 0.0), upsilon_m_s=(10.0 * math.cos(0.3), 0.0, 0.0))
    return dataclasses.replace(PAPER, trajectory=path, attitude_mode=mode, initial=initial,
                               limits=st.Limits(min_airspeed_m_s=1e-6))


@pytest.mark.parametrize("mode", ["level", "air"])
def test_a_flip_of_the_desired_heading_is_a_trajectory_error_saying_when(mode):
    with pytest.raises(st.TrajectoryError, match="desired heading flips at t = 12.708 s") as e:
        st.Simulator(_reversing(mode)).run(t_final_s=20.0)
    assert e.value.t_s == pytest.approx(12.708) and e.value.partial.t[-1] < 12.708


@pytest.mark.parametrize("mode", ["level", "air"])
def test_the_adaptive_path_stops_where_the_path_velocity_vanishes(mode):
    # the adaptive steps shrink towards the zero of the path velocity
    with pytest.raises(st.TrajectoryError, match="path velocity must not vanish") as e:
        st.Simulator(_reversing(mode)).run(t_final_s=20.0, integrator=st.Adaptive(record_dt_s=0.1))
    assert e.value.t_s == pytest.approx(12.708, abs=1e-3)
    assert "straight paths" not in str(e.value)
