"""Validation where the value is made (issue 19): every configuration dataclass checks its own
fields when it is built, not when a Scenario is, and its errors name the dotted path that sweeps
and scenario files use (``controller.k_p``, ``plant.mass_kg``, ``trajectory.radius_m``).

A part built on its own names its canonical path (the Scenario field it goes in); a part built
inside a scenario at another path (an AirshipParams as ``model``, by a sweep or a file) names
that path.
"""

import dataclasses
import math

import pytest

import stratotrack as st
from stratotrack.config.checks import renamed

# (builder of the part alone, param, text in the message)
OWN_CHECKS = [
    (lambda: st.AirshipParams(mass_kg=-5.6e4), "plant.mass_kg", "> 0"),
    (lambda: st.AirshipParams(volume_m3=0.0), "plant.volume_m3", "> 0"),
    (lambda: st.AirshipParams(i_y_kg_m2=-1.0), "plant.i_y_kg_m2", "> 0"),
    (lambda: st.AirshipParams(y_p_m=0.0), "plant.y_p_m", "singular"),
    (lambda: st.AirshipParams(xi_rad=math.pi / 2), "plant.xi_rad", "cos(xi)"),
    (lambda: st.AirshipParams(k=(0.1, 1.2, 0.5)), "plant.k[1]", "[0, 1]"),
    (lambda: st.AirshipParams(i_xz_kg_m2=1e9), "plant.i_xz_kg_m2", "I_xz"),
    (lambda: st.AdaptiveGains(k_p=-3.0), "controller.k_p", "> 0"),
    (lambda: st.AdaptiveGains(k_d=3.0, delta=0.1), "controller.delta", "1/k_d"),
    (lambda: st.AdaptiveGains(k_p=2.0, k_d=3.0, k_z=1.0), "controller.k_z", "k_z^2 - k_z k_d + k_p"),
    (lambda: st.PidGains(k_d=(1.0, 1.0, -1.0, 1.0, 1.0, 1.0)), "controller.k_d[2]", ">= 0"),
    (lambda: st.CEGains(lambda_per_s=0.0), "controller.lambda_per_s", "> 0"),
    (lambda: st.CEGains(gamma_per_j=-1e-12), "controller.gamma_per_j", ">= 0"),
    (lambda: st.OpenLoop(u_trim=(0.0,) * 5), "controller.u_trim", "exactly 6"),
    (lambda: st.Helix(radius_m=-500.0), "trajectory.radius_m", "> 0"),
    (lambda: st.Helix(rate_rad_s=0.0), "trajectory.rate_rad_s", "nonzero"),
    (lambda: st.Line(velocity_m_s=(0.0, 0.0, 0.0)), "trajectory.velocity_m_s", "speed"),
    (lambda: st.Fourier(terms=[("w", 1.0, 0.1, 0.0)]), "trajectory.terms[0].axis", "'w'"),
    (lambda: st.Limits(max_pitch_rad=2.0), "limits.max_pitch_rad", "pi/2"),
    (lambda: st.Limits(min_airspeed_m_s=0.0), "limits.min_airspeed_m_s", "> 0"),
    (lambda: st.InitialState(zeta_m=(0.0, 0.0)), "initial.zeta_m", "exactly 3"),
    (lambda: st.Actuators(thrust_max_n=-1.0), "actuators.thrust_max_n", "> 0"),
    (lambda: st.Dryden(sigma_m_s=-1.0), "wind.turbulence.sigma_m_s[0]", ">= 0"),
]


@pytest.mark.parametrize("build, param, text", OWN_CHECKS, ids=[c[1] for c in OWN_CHECKS])
def test_each_part_checks_its_own_fields_when_built(build, param, text):
    with pytest.raises(st.ConfigurationError) as info:
        build()  # no Scenario: the part alone
    e = info.value
    assert e.param == param, str(e)
    assert text in str(e) and param in str(e), str(e)
    assert e.reason and e.value is not None


def test_the_paths_are_those_of_the_scenario_fields():
    names = {f.name for f in dataclasses.fields(st.Scenario)}
    for _, param, _ in OWN_CHECKS:
        assert param.split(".")[0] in names, param


def test_a_sweep_names_the_scenario_path_of_the_part():
    base = dataclasses.replace(st.paper_scenario("ii"), model=st.AirshipParams())
    plan = st.sweep(base, {"model.mass_kg": [5.6e4, -5.6e4], "controller.k_p": [3.0, -3.0]})
    errors = {str(s): s for s in plan.scenarios if isinstance(s, st.ConfigurationError)}
    assert {e.param for e in errors.values()} == {"model.mass_kg", "controller.k_p"}, list(errors)
    bad_plant = st.sweep(base, {"plant.k[1]": [0.5, 2.0]}).scenarios[1]
    assert isinstance(bad_plant, st.ConfigurationError) and bad_plant.param == "plant.k[1]"
    bad_model = st.sweep(base, {"model.k[1]": [0.5, 2.0]}).scenarios[1]
    assert isinstance(bad_model, st.ConfigurationError) and bad_model.param == "model.k[1]", str(bad_model)


def test_a_scenario_file_names_the_scenario_path_of_the_part():
    with pytest.raises(st.ConfigurationError) as info:
        st.study.loads_scenario("[model]\nmass_kg = -5.6e4\n")
    assert info.value.param == "model.mass_kg" and "line 2" in str(info.value), str(info.value)
    assert "= -56000.0 " in str(info.value)  # the value, not its quoted text
    with pytest.raises(st.ConfigurationError) as info:
        st.study.loads_scenario('[controller]\nkind = "ii"\nk_p = -1.0\n')
    assert info.value.param == "controller.k_p"


def test_renamed_moves_an_error_to_the_path_of_its_part():
    e = st.ConfigurationError("invalid plant.mass_kg = -1.0: must be > 0")
    e.param, e.value, e.reason = "plant.mass_kg", "-1.0", "must be > 0"
    out = renamed(e, "model", ["mass_kg"])
    assert (out.param, out.value, out.reason) == ("model.mass_kg", "-1.0", "must be > 0")
    assert str(out) == "invalid model.mass_kg = -1.0: must be > 0"
    assert renamed(e, "plant", ["mass_kg"]) is e  # already there
    assert renamed(e, "model", ["volume_m3"]).param == "model"  # not a field of that part: the part


def test_a_valid_part_builds_as_before():
    # the presets and the defaults pass their own checks unchanged
    for scn in (st.paper_scenario("ii"), st.paper_scenario("ii", gains="B"), st.paper_scenario("pid"), st.paper_scenario("ce"),
                st.stratosphere_scenario("ii"), st.stratosphere_scenario("ce"), st.stratosphere_scenario("pid")):
        assert dataclasses.replace(scn) == scn
    assert st.AdaptiveGains(k_p=3.0, k_d=3.0, k_z=10.0, delta=1.0 / 3.0).delta == 1.0 / 3.0  # delta = 1/k_d is allowed
