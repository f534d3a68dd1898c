"""Actuator and wind configuration (stratotrack.realism): validation in Python and in the core
(same parameter names), the Dryden realisation exposed as explicit sinusoids, wind evaluation."""

import math

import numpy as np
import pytest
import stratotrack as st
from stratotrack import _core
from stratotrack.errors import ConfigurationError


def test_defaults_are_off():
    a = st.Actuators()
    assert a.is_ideal and not a.any_lagged
    _core.check_actuators(a.to_config())
    w = st.Wind()
    assert w.is_still_air
    v, vd = w.eval([0.0, 1.0, 1e4], zeta_m=(3.0, 4.0, -19000.0), zetadot_m_s=(1.0, 2.0, 3.0))
    assert v.shape == (3, 3) and vd.shape == (3, 3)
    assert np.all(v == 0.0) and np.all(vd == 0.0)
    assert w.sinusoids().terms == ()


def test_full_actuators_round_trip_through_the_core():
    a = st.Actuators(
        thrust_max_n=2000,
        thrust_lag_s=2.0,
        thrust_rate_n_s=500.0,
        vectoring_range_rad=(-math.pi / 2, math.pi / 2),
        vectoring_lag_s=1.0,
        vectoring_rate_rad_s=0.5,
        rudder_max_rad=0.44,
        rudder_lag_s=0.5,
        rudder_rate_rad_s=0.35,
        elevator_max_rad=0.44,
        elevator_lag_s=0.5,
        elevator_rate_rad_s=0.35,
        adapt_when_saturated="freeze",
    )
    assert a.thrust_max_n == 2000.0 and isinstance(a.thrust_max_n, float)
    assert not a.is_ideal and a.any_lagged
    cfg = a.to_config()
    assert cfg["vectoring_range_rad"] == [-math.pi / 2, math.pi / 2]
    _core.check_actuators(cfg)


ACTUATOR_CASES = [
    ({"thrust_max_n": -1.0}, "actuators.thrust_max_n"),
    ({"thrust_max_n": float("nan")}, "actuators.thrust_max_n"),
    ({"thrust_max_n": float("inf")}, "actuators.thrust_max_n"),
    ({"rudder_max_rad": 0.0}, "actuators.rudder_max_rad"),
    ({"elevator_max_rad": -0.2}, "actuators.elevator_max_rad"),
    ({"thrust_lag_s": 0.0}, "actuators.thrust_lag_s"),
    ({"vectoring_lag_s": -1.0}, "actuators.vectoring_lag_s"),
    ({"rudder_lag_s": float("nan")}, "actuators.rudder_lag_s"),
    ({"elevator_rate_rad_s": 1.0}, "actuators.elevator_rate_rad_s"),
    ({"thrust_rate_n_s": 100.0}, "actuators.thrust_rate_n_s"),
    ({"rudder_lag_s": 1.0, "rudder_rate_rad_s": 0.0}, "actuators.rudder_rate_rad_s"),
    ({"vectoring_range_rad": (1.0, 0.0)}, "actuators.vectoring_range_rad"),
    ({"vectoring_range_rad": (-4.0, 4.0)}, "actuators.vectoring_range_rad"),
    ({"vectoring_range_rad": (5.0, 7.0)}, "actuators.vectoring_range_rad"),
    ({"adapt_when_saturated": "stop"}, "actuators.adapt_when_saturated"),
]


@pytest.mark.parametrize("kwargs, param", ACTUATOR_CASES)
def test_actuator_validation_names_the_parameter_in_python_and_core(kwargs, param):
    with pytest.raises(ConfigurationError) as e:
        st.Actuators(**kwargs)
    assert e.value.param == param
    assert isinstance(e.value, ValueError)
    # The core refuses the same dict with the same name.
    raw = {k: (list(v) if isinstance(v, tuple) else v) for k, v in kwargs.items()}
    with pytest.raises(ConfigurationError) as e2:
        _core.check_actuators(raw)
    assert e2.value.param == param


def test_rate_without_lag_says_why():
    with pytest.raises(ConfigurationError, match="needs a lag"):
        st.Actuators(rudder_rate_rad_s=0.3)


def test_core_rejects_wrong_types():
    with pytest.raises(ConfigurationError) as e:
        _core.check_actuators({"thrust_max_n": "big"})
    assert e.value.param == "actuators.thrust_max_n"
    with pytest.raises(ConfigurationError) as e:
        _core.check_actuators({"vectoring_range_rad": [0.0]})
    assert e.value.param == "actuators.vectoring_range_rad"


def dryden_wind(seed=7, mean=(3.0, 4.0, 0.0)):
    return st.Wind(
        mean_m_s=mean,
        turbulence=st.Dryden(sigma_m_s=(0.9, 1.3, 0.5), length_m=533.0, v_ref_m_s=10.0, seed=seed),
    )


def test_dryden_exposes_its_sinusoids():
    w = dryden_wind()
    d = w.turbulence
    assert d.length_m == (533.0, 533.0, 533.0) and d.n_per_axis == 64
    terms = w.sinusoids().terms
    # u and v terms project on north and east (mean wind (3, 4)), w terms on down.
    assert len(terms) == 64 * 2 + 64 * 2 + 64
    var = np.zeros(3)
    for axis, amp, omega, phase in terms:
        assert axis in (0, 1, 2) and omega > 0.0 and 0.0 <= phase < 2 * math.pi
        var[axis] += amp**2 / 2
    # Cut at the hull (230 m): integral_0^omega_hull Phi, x = L omega_hull / V (closed form).
    hi = 2 * math.pi * 10.0 / 230.0
    x = 533.0 * hi / 10.0
    kept_u, kept_vw = 2 / math.pi * math.atan(x), (2 * math.atan(x) - x / (1 + x * x)) / math.pi
    # The rotation keeps the horizontal variance: u + v; down: w.
    assert var[0] + var[1] == pytest.approx(0.9**2 * kept_u + 1.3**2 * kept_vw, rel=1e-13)
    assert var[2] == pytest.approx(0.5**2 * kept_vw, rel=1e-13)
    lo = 1e-2 * 10.0 / 533.0
    assert all(lo <= t[2] <= hi for t in terms)
    # Without a horizontal mean wind u = north: 64 terms per axis.
    plain = dryden_wind(mean=(0.0, 0.0, 1.0)).sinusoids().terms
    assert len(plain) == 3 * 64
    assert [t[0] for t in plain] == [0] * 64 + [1] * 64 + [2] * 64
    # Dryden.sinusoids is the same thing.
    assert d.sinusoids((3.0, 4.0, 0.0)).terms == terms


def test_replaying_the_sinusoids_gives_the_same_wind():
    w = dryden_wind()
    replay = st.Wind(mean_m_s=w.mean_m_s, turbulence=w.sinusoids())
    t = np.linspace(0.0, 3000.0, 301)
    v1, d1 = w.eval(t)
    v2, d2 = replay.eval(t)
    assert np.max(np.abs(v1 - v2)) < 1e-12
    assert np.max(np.abs(d1 - d2)) < 1e-12
    assert np.max(np.abs(v1 - np.array(w.mean_m_s))) > 0.1


def test_seeds():
    a, b, c = dryden_wind(1).sinusoids(), dryden_wind(1).sinusoids(), dryden_wind(2).sinusoids()
    assert a == b
    assert a != c


def test_wind_eval_mean_and_shear():
    w = st.Wind(mean_m_s=(5.0, -1.0, 0.0), shear_per_m=(1e-3, 0.0, 0.0), h_ref_m=20000.0)
    v, vd = w.eval(0.0, zeta_m=(0.0, 0.0, -20100.0), zetadot_m_s=(0.0, 0.0, -2.0))
    np.testing.assert_allclose(v[0], [5.1, -1.0, 0.0], rtol=0, atol=1e-12)
    # wdot = shear * hdot = 1e-3 * 2 m/s.
    np.testing.assert_allclose(vd[0], [2e-3, 0.0, 0.0], rtol=0, atol=1e-15)
    g = st.Wind(turbulence=st.WindSinusoids(terms=[(2, 0.5, 0.2, 0.1)]))
    t = np.array([0.0, 1.0, 7.5])
    v, vd = g.eval(t)
    np.testing.assert_allclose(v[:, 2], 0.5 * np.sin(0.2 * t + 0.1), rtol=0, atol=1e-15)
    np.testing.assert_allclose(vd[:, 2], 0.1 * np.cos(0.2 * t + 0.1), rtol=0, atol=1e-15)
    assert np.all(v[:, :2] == 0.0)


WIND_CASES = [
    (lambda: st.Dryden(sigma_m_s=-0.1), "wind.turbulence.sigma_m_s[0]"),
    (lambda: st.Dryden(sigma_m_s=(0.9, float("nan"), 0.9)), "wind.turbulence.sigma_m_s[1]"),
    (lambda: st.Dryden(length_m=0.0), "wind.turbulence.length_m[0]"),
    (lambda: st.Dryden(length_m=(1.0, 2.0)), "wind.turbulence.length_m"),
    (lambda: st.Dryden(v_ref_m_s=-5.0), "wind.turbulence.v_ref_m_s"),
    (lambda: st.Dryden(seed=-1), "wind.turbulence.seed"),
    (lambda: st.Dryden(seed=1.5), "wind.turbulence.seed"),
    (lambda: st.Dryden(n_per_axis=0), "wind.turbulence.n_per_axis"),
    (lambda: st.Dryden(band_v_per_l=(1.0, 0.1)), "wind.turbulence.band_v_per_l"),
    (lambda: st.Dryden(hull_length_m=-1.0), "wind.turbulence.hull_length_m"),
    (lambda: st.Dryden(hull_length_m="long"), "wind.turbulence.hull_length_m"),
    (lambda: st.Dryden(hull_length_m=math.inf), "wind.turbulence.hull_length_m"),
    (lambda: st.Wind(mean_m_s=(1.0, 2.0)), "wind.mean_m_s"),
    (lambda: st.Wind(shear_per_m=(0.0, float("inf"), 0.0)), "wind.shear_per_m[1]"),
    (lambda: st.Wind(h_ref_m="high"), "wind.h_ref_m"),
    (lambda: st.Wind(turbulence=0.9), "wind.turbulence"),
    (lambda: st.WindSinusoids(terms=[(3, 1.0, 1.0, 0.0)]), "wind.turbulence.terms[0].axis"),
    (lambda: st.WindSinusoids(terms=[(0, 1.0, 1.0)]), "wind.turbulence.terms[0]"),
    (
        lambda: st.WindSinusoids(terms=[(0, 1.0, 1.0, 0.0), (1, float("nan"), 1.0, 0.0)]),
        "wind.turbulence.terms[1].amplitude_m_s",
    ),
    (lambda: st.Wind(turbulence=st.Dryden()).to_config(), "wind.turbulence.v_ref_m_s"),
]


@pytest.mark.parametrize("make, param", WIND_CASES)
def test_wind_validation_names_the_parameter(make, param):
    with pytest.raises(ConfigurationError) as e:
        make()
    assert e.value.param == param


@pytest.mark.parametrize(
    "turbulence, param",
    [
        (
            {
                "kind": "dryden",
                "sigma_m_s": [-1.0, 0.9, 0.9],
                "length_m": [533.0] * 3,
                "v_ref_m_s": 10.0,
                "seed": 0,
                "n_per_axis": 64,
                "band_v_per_l": [0.01, 100.0],
                "hull_length_m": 230.0,
            },
            "wind.turbulence.sigma_m_s[0]",
        ),
        (
            {
                "kind": "dryden",
                "sigma_m_s": [0.9] * 3,
                "length_m": [533.0, -1.0, 533.0],
                "v_ref_m_s": 10.0,
                "seed": 0,
                "n_per_axis": 64,
                "band_v_per_l": [0.01, 100.0],
                "hull_length_m": 230.0,
            },
            "wind.turbulence.length_m[1]",
        ),
        (
            {
                "kind": "dryden",
                "sigma_m_s": [0.9] * 3,
                "length_m": [533.0] * 3,
                "v_ref_m_s": 10.0,
                "seed": -3,
                "n_per_axis": 64,
                "band_v_per_l": [0.01, 100.0],
                "hull_length_m": 230.0,
            },
            "wind.turbulence.seed",
        ),
        (
            {"kind": "sinusoids", "terms": [[0, 1.0, "fast", 0.0]]},
            "wind.turbulence.terms[0].omega_rad_s",
        ),
        ({"kind": "gusty"}, "wind.turbulence.kind"),
    ],
)
def test_core_wind_validation_names_the_parameter(turbulence, param):
    cfg = st.Wind().to_config()
    cfg["turbulence"] = turbulence
    with pytest.raises(ConfigurationError) as e:
        _core.dryden_sinusoids(cfg)
    assert e.value.param == param
