"""Reliability, third round (issue 23): the record ends at t_final_s when record_every does not
divide the steps (the summary uses the final state), and a wind that makes a state non-finite
is named, at t = 0 and during a run, on both integrators."""

from __future__ import annotations

import dataclasses as dc

import numpy as np
import pytest

import stratotrack as st

PAPER = st.paper_scenario("ii")


# --------------------------------------------------------------------------- final state
@pytest.mark.parametrize("every, steps", [(300, [0, 300, 600, 900, 1000]), (400, [0, 400, 800, 1000]),
                                          (999, [0, 999, 1000]), (250, [0, 250, 500, 750, 1000])])
def test_the_record_ends_at_t_final_when_record_every_does_not_divide(every, steps):
    sim = st.Simulator(PAPER)
    dense = sim.run(1.0, 1e-3, record_every=1)
    res = sim.run(1.0, 1e-3, record_every=every)
    assert res.success and res.n == len(steps)
    np.testing.assert_array_equal(res.t, dense.t[steps])
    assert res.t[-1] == 1.0
    for name in ("x", "z1", "u", "theta_est", "actuators", "air"):  # bit for bit the dense samples
        np.testing.assert_array_equal(getattr(res, name), getattr(dense, name)[steps], err_msg=name)
    s = res.summary()
    assert s["t_end_s"] == 1.0 and "note" not in s
    assert s["final_position_error_m"] == float(np.linalg.norm(dense.z1[-1, 3:]))
    assert s["final_attitude_error_rad"] == float(np.max(np.abs(dense.z1[-1, :3])))


def test_batch_and_study_records_end_at_t_final_too():
    scns = [PAPER, st.paper_scenario("pid")]
    for res in st.run_batch(scns, 1.0, record_every=300):
        assert res.t[-1] == 1.0 and res.n == 5
    ds = st.run_study(scns, t_final_s=1.0, record_every=300, traces_every=1)
    assert list(ds["time"].values) == [0.0, 0.3, 0.6, 0.9, 1.0]
    dense = st.run_study(scns, t_final_s=1.0, record_every=1)
    np.testing.assert_array_equal(ds["final_position_error_m"].values, dense["final_position_error_m"].values)


def test_stratosphere_run_with_actuators_and_wind_ends_at_t_final():
    scn = st.stratosphere_scenario("ii")
    res = st.Simulator(scn).run(3.0, 0.02, record_every=40)  # 150 steps: 0, 40, 80, 120, 150
    dense = st.Simulator(scn).run(3.0, 0.02, record_every=1)
    np.testing.assert_array_equal(res.t, dense.t[[0, 40, 80, 120, 150]])
    np.testing.assert_array_equal(res.actuators, dense.actuators[[0, 40, 80, 120, 150]])
    assert res.steps == dense.steps == 150


def test_a_dividing_record_is_unchanged():
    sim = st.Simulator(PAPER)
    res, dense = sim.run(1.0, 1e-3, record_every=250), sim.run(1.0, 1e-3, record_every=1)
    assert res.n == 5
    np.testing.assert_array_equal(res.x, dense.x[::250])


def test_adaptive_records_end_at_t_final_and_refuse_a_non_dividing_record_dt():
    sim = st.Simulator(PAPER)
    res = sim.run(1.0, integrator=st.Adaptive(record_dt_s=0.25))
    assert list(res.t) == [0.0, 0.25, 0.5, 0.75, 1.0] and res.summary()["t_end_s"] == 1.0
    with pytest.raises(st.ConfigurationError, match="whole number of record_dt_s") as e:
        sim.run(1.0, integrator=st.Adaptive(record_dt_s=0.3))
    assert e.value.param == "t_final_s"


def test_memory_check_counts_the_final_sample():
    from stratotrack.run.args import recorded_samples

    assert recorded_samples(1000, 300) == 5 and recorded_samples(1000, 250) == 5
    assert recorded_samples(0, 7) == 1 and recorded_samples(10, 10**6) == 2


# --------------------------------------------------------------------------- wind named
def _strato(ctrl="ii", actuators=True, **wind):
    s = st.stratosphere_scenario(ctrl, actuators=actuators)
    return s, dc.replace(s.wind, **wind)


@pytest.mark.parametrize("ctrl", ["ii", "ce", "pid"])
@pytest.mark.parametrize("actuators", [True, False])
def test_a_huge_shear_at_t0_is_blamed_on_the_wind(ctrl, actuators):
    # shear * (h - h_ref) overflows at the start: before, a filter or lag state became NaN and
    # the scenario was blamed ("invalid scenario = actuator F_1 (lag state) = NaN")
    s, w = _strato(ctrl, actuators, shear_per_m=(1e306, 1e306, 0.0), h_ref_m=0.0)
    with pytest.raises(st.ConfigurationError) as e:
        dc.replace(s, wind=w)
    assert e.value.param == "wind", str(e.value)
    assert "wind w[0] (NED, m/s) at the airship = inf" in str(e.value)
    assert "not defined at t = 0" in str(e.value)


def test_a_finite_but_absurd_wind_at_t0_is_blamed_on_the_wind():
    s, w = _strato(shear_per_m=(1e300, 0.0, 0.0), h_ref_m=19999.0)  # 1e300 m/s at the start
    with pytest.raises(st.ConfigurationError) as e:
        dc.replace(s, wind=w)
    assert e.value.param == "wind" and "wind |w| (m/s) at the airship" in str(e.value)


@pytest.mark.parametrize("integrator", [None, st.Adaptive()], ids=["rk4", "adaptive"])
def test_a_wind_that_overflows_mid_run_is_named(integrator):
    # finite at the start (h = h_ref), inf once the airship leaves the reference altitude
    base = st.stratosphere_scenario("ii")
    s, w = _strato(shear_per_m=(1e300, 1e300, 0.0), h_ref_m=float(-base.initial.zeta_m[2]))
    scn = dc.replace(s, wind=w)
    with pytest.raises(st.DivergenceError, match="wind") as e:
        st.Simulator(scn).run(2.0, 0.02, record_every=1, integrator=integrator)
    assert e.value.partial.n >= 1


def test_a_vanishing_turbulence_length_on_the_adaptive_path_names_the_wind():
    # the steps shrank to nothing at t = 0 ("the adaptive step h = 0e0 s fell below the
    # minimum"): the wind just after the start is non-finite (a point hull: with the hull's cut
    # such a length is refused when the scenario is built)
    s = st.stratosphere_scenario("ii")
    scn = dc.replace(s, wind=dc.replace(s.wind, turbulence=dc.replace(s.wind.turbulence, length_m=1e-300, hull_length_m=0.0)))
    with pytest.raises(st.DivergenceError, match="wind") as e:
        st.Simulator(scn).run(1.0, 0.02, record_every=1, integrator=st.Adaptive())
    assert "fell below the minimum" not in str(e.value)
