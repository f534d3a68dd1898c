"""The Dryden turbulence cut at the hull (docs/model.md section 11.1, amended): the default
hull length, the first edition through ``hull_length_m=0``, validation, the TOML round trip,
and one seed giving one wind at the step dt and at dt / 2 along a run."""

import dataclasses
import math

import numpy as np
import pytest

import stratotrack as st
from stratotrack import ConfigurationError
from stratotrack.study import loads_scenario, scenario_to_toml


def _variances(dryden, mean=(0.0, 0.0, 1.0)):
    """Per NED axis, sum a^2 / 2 of the realisation (u = north, v = east without a horizontal
    mean wind) and the largest frequency."""
    terms = st.Wind(mean_m_s=mean, turbulence=dryden).sinusoids().terms
    var = np.zeros(3)
    for axis, amp, _, _ in terms:
        var[axis] += amp**2 / 2
    return var, max(t[2] for t in terms)


def _kept(x):
    """integral_0^omega Phi / sigma^2 at x = L omega / V: (u, v and w)."""
    return 2 / math.pi * math.atan(x), (2 * math.atan(x) - x / (1 + x * x)) / math.pi


def test_default_hull_cuts_the_band_and_the_variance():
    d = st.Dryden(sigma_m_s=(0.9, 1.3, 0.5), v_ref_m_s=8.0, seed=4)
    assert d.hull_length_m == 230.0
    var, top = _variances(d)
    cut = 2 * math.pi * 8.0 / 230.0
    assert top <= cut * (1 + 1e-15)
    ku, kvw = _kept(533.0 * cut / 8.0)
    assert ku == pytest.approx(0.956, abs=5e-4) and kvw == pytest.approx(0.935, abs=5e-4)
    np.testing.assert_allclose(var, [0.81 * ku, 1.69 * kvw, 0.25 * kvw], rtol=1e-13)


def test_point_hull_is_the_first_edition():
    d = st.Dryden(sigma_m_s=(0.9, 1.3, 0.5), v_ref_m_s=8.0, seed=4, hull_length_m=0.0)
    var, top = _variances(d)
    np.testing.assert_allclose(var, [0.81, 1.69, 0.25], rtol=1e-13)
    assert 0.2 * 1e2 * 8.0 / 533.0 < top <= 1e2 * 8.0 / 533.0


def test_a_band_ending_below_the_cut_keeps_the_variance_up_to_the_cut():
    d = st.Dryden(sigma_m_s=0.9, v_ref_m_s=8.0, band_v_per_l=(1e-2, 2.0))
    var, top = _variances(d)
    assert top <= 2.0 * 8.0 / 533.0 * (1 + 1e-15)
    ku, _ = _kept(533.0 * 2 * math.pi * 8.0 / 230.0 / 8.0)
    assert var[0] == pytest.approx(0.81 * ku, rel=1e-13)


def test_a_cut_below_the_band_names_the_hull_length():
    d = st.Dryden(v_ref_m_s=8.0, hull_length_m=1e7)  # cut 5e-6 rad/s, band from 1.5e-4
    with pytest.raises(ConfigurationError) as e:
        st.Wind(turbulence=d).sinusoids()
    assert e.value.param == "wind.turbulence.hull_length_m"
    assert "band" in str(e.value)
    with pytest.raises(ConfigurationError) as e:  # the scenario is validated by the core
        dataclasses.replace(st.stratosphere_scenario("ii"), wind=st.Wind(turbulence=d))
    assert e.value.param == "wind.turbulence.hull_length_m"


@pytest.mark.parametrize("hull", [230.0, 0.0, 115.5])
def test_toml_round_trip_keeps_the_hull_length(hull):
    s = st.stratosphere_scenario("ii")
    wind = dataclasses.replace(s.wind, turbulence=dataclasses.replace(s.wind.turbulence, hull_length_m=hull))
    s = dataclasses.replace(s, wind=wind)
    back = loads_scenario(scenario_to_toml(s))
    assert back == s and back.wind.turbulence.hull_length_m == hull


def test_one_seed_one_wind_at_dt_and_dt_over_2():
    """The wind along the stratosphere run (turbulence and mean wind, no shear: a function of
    time only) at dt = 0.02 s and 0.01 s, recorded at the same instants: equal to the stepper's
    round-off, and equal to the exact evaluation of the same seed."""
    s = st.stratosphere_scenario("ii", seed=5, actuators=False)
    s = dataclasses.replace(s, wind=dataclasses.replace(s.wind, shear_per_m=(0.0, 0.0, 0.0)))
    a = st.Simulator(s).run(t_final_s=60.0, dt_s=0.02, record_every=50)
    b = st.Simulator(s).run(t_final_s=60.0, dt_s=0.01, record_every=100)
    np.testing.assert_array_equal(a.t, b.t)
    assert np.max(np.abs(a.wind - b.wind)) < 1e-12
    exact, _ = s.wind.eval(a.t)
    assert np.max(np.abs(a.wind - exact)) < 1e-12
    assert np.ptp(a.wind[:, 0]) > 0.1  # it is turbulent
    again = st.Simulator(s).run(t_final_s=60.0, dt_s=0.02, record_every=50)
    np.testing.assert_array_equal(a.wind, again.wind)
