"""Trajectories from Python: the Fourier family (line + sinusoids) against the built-in helix,
a figure-eight whose Frenet frame flips (reported at the right time) and that runs in level mode,
and the validation of its terms."""

import dataclasses
import math

import numpy as np
import pytest

import stratotrack as st

PAPER_AS_FOURIER = st.Fourier(offset_m=(0, 0, -20000), velocity_m_s=(0, 0, -2),
                              terms=[("x", 500, 0.01, 0.0), ("y", 500, 0.01, math.pi / 2)])


def test_fourier_helix_equals_builtin_helix():
    base = st.paper_scenario("ii")
    a = st.Simulator(dataclasses.replace(base, trajectory=PAPER_AS_FOURIER)).run(t_final_s=20.0, record_every=50)
    b = st.Simulator(base).run(t_final_s=20.0, record_every=50)
    np.testing.assert_allclose(a.x_ref, b.x_ref, rtol=0, atol=1e-10)
    np.testing.assert_allclose(a.y_ref, b.y_ref, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(a.x, b.x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(a.theta_est, b.theta_est, rtol=1e-12)


# A horizontal figure-eight (Lissajous 1:2). Its binormal is vertical with e_b3 of the sign of
# c_z = x' y'' - y' x'', which changes at every inflection point.
EIGHT = st.Fourier(offset_m=(0, 0, -20000), velocity_m_s=(0, 0, 0),
                   terms=[("x", 400, 0.01, 1.0), ("y", 200, 0.02, 2.0)])


def _cz(t):
    x1, x2 = 4 * np.cos(0.01 * t + 1), -0.04 * np.sin(0.01 * t + 1)
    y1, y2 = 4 * np.cos(0.02 * t + 2), -0.08 * np.sin(0.02 * t + 2)
    return x1 * y2 - y1 * x2


def test_figure_eight_frame_flip_is_reported_when_it_happens():
    t = np.linspace(0, 400, 400001)
    cz = _cz(t)
    assert cz[0] != 0
    t_flip = t[np.argmax(np.sign(cz) != np.sign(cz[0]))]
    start = st.InitialState(zeta_m=(400 * math.sin(1.0), 200 * math.sin(2.0), -20000.0), upsilon_m_s=(4.0, 0, 0))
    scn = dataclasses.replace(st.paper_scenario("ii"), trajectory=EIGHT, initial=start)
    with pytest.raises(st.TrajectoryError) as info:
        st.Simulator(scn).run(t_final_s=400.0, dt_s=1e-2, record_every=10)
    e = info.value
    # e_b3 is checked at every stage time: the run fails within a step of the sign change.
    assert t_flip - 0.05 <= e.t_s <= t_flip + 0.02, (e.t_s, t_flip)
    # The path is horizontal, so the binormal is vertical: e_b3 jumps from -1 to +1.
    assert e.state == "e_b3" and e.value == pytest.approx(1.0)
    assert e.partial.t[-1] <= e.t_s and np.isfinite(e.partial.x).all()


def test_figure_eight_in_level_mode_tracks():
    start = st.InitialState(zeta_m=(400 * math.sin(1.0), 200 * math.sin(2.0), -20000.0), upsilon_m_s=(4.0, 0, 0))
    scn = dataclasses.replace(st.paper_scenario("ii"), trajectory=EIGHT, initial=start, attitude_mode="level")
    res = st.Simulator(scn).run(t_final_s=400.0, dt_s=1e-2, record_every=100)
    assert res.success
    np.testing.assert_array_equal(res.x_ref[:, 0], 0.0)  # level: no desired roll
    late = res.t > 100
    assert np.linalg.norm(res.z1[late, 3:], axis=1).max() < 0.5


@pytest.mark.parametrize(
    "terms, param",
    [
        ([(3, 1.0, 0.1, 0.0)], "trajectory.terms[0].axis"),
        ([("w", 1.0, 0.1, 0.0)], "trajectory.terms[0].axis"),
        ([(0, float("nan"), 0.1, 0.0)], "trajectory.terms[0].amplitude_m"),
        ([(0, 1.0, 0.1)], "trajectory.terms[0]"),
        ("x", "trajectory.terms"),
        ([(0, 1.0, 0.1, 0.0)] * 65, "trajectory.terms"),
    ],
)
def test_bad_fourier_terms(terms, param):
    with pytest.raises(st.ConfigurationError) as info:
        st.Fourier(terms=terms)
    assert info.value.param == param


def test_fourier_line_needs_level_mode():
    line = st.Fourier(offset_m=(0, 0, -20000), velocity_m_s=(5, 0, 0))
    with pytest.raises(st.ConfigurationError, match="curvature"):
        dataclasses.replace(st.paper_scenario("ii"), trajectory=line)
    scn = dataclasses.replace(st.paper_scenario("ii"), trajectory=line, attitude_mode="level")
    assert st.Simulator(scn).run(t_final_s=2.0).success
