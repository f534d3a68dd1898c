"""Reliability of scenario and study files (issue 23): study files are validated when loaded
(with the file, the key and its line, exit status 2 in the CLI), ``MetricSettings`` checks its
fields, the core's kind names are accepted as tags, deep nesting is a clear error."""

from __future__ import annotations

import math

import pytest

import stratotrack as st
from stratotrack.cli import main
from stratotrack.study import MetricSettings, loads_scenario, scenario_to_toml
from stratotrack.study.spec import loads_study

_STUDY = """name = "x"

[scenario.controller]
kind = "pid"

[run]
t_final_s = 2.0
{run}

[monte_carlo]
n = {n}
seed = 1

[metrics]
{metrics}
"""


def _study(run="", n=4, metrics=""):
    return _STUDY.format(run=run, n=n, metrics=metrics)


@pytest.mark.parametrize("run, key, line", [
    ("chunk_size = 0", "run.chunk_size", 8),
    ("dt_s = 0.0", "run.dt_s", 8),
    ("dt_s = -1e-3", "run.dt_s", 8),
    ("dt_s = 0.3", "run.t_final_s", 7),        # not a whole number of steps
    ("record_every = 0", "run.record_every", 8),
    ("dt_s = 1e-12", "run.dt_s", 8),           # over the step limit
])
def test_run_settings_are_checked_when_the_file_is_read(run, key, line):
    with pytest.raises(st.ConfigurationError) as e:
        loads_study(_study(run=run), "s.toml")
    assert e.value.param == key and e.value.line == line and str(e.value).startswith("s.toml: ")


@pytest.mark.parametrize("metrics, key", [
    ("position_band_m = -1.0", "metrics.position_band_m"),
    ("position_band_m = nan", "metrics.position_band_m"),
    ("attitude_band_rad = 0.0", "metrics.attitude_band_rad"),
    ("energy_t_s = -5.0", "metrics.energy_t_s"),
    ("energy_t_s = nan", "metrics.energy_t_s"),
])
def test_metric_settings_are_checked_when_the_file_is_read(metrics, key):
    with pytest.raises(st.ConfigurationError) as e:
        loads_study(_study(metrics=metrics), "s.toml")
    assert e.value.param == key and e.value.line == 15


def test_monte_carlo_n_over_the_cap_is_refused_when_the_file_is_read():
    with pytest.raises(st.ConfigurationError) as e:
        loads_study(_study(n=10**6), "s.toml")
    assert e.value.param == "monte_carlo.n" and e.value.line == 11


def test_the_cli_refuses_a_bad_study_file_with_exit_status_2_before_simulating(tmp_path, capsys):
    f = tmp_path / "s.toml"
    f.write_text(_study(run="chunk_size = 0"))
    assert main(["study", str(f), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "run.chunk_size" in err and "line 8" in err and str(f) in err
    assert not (tmp_path / "out" / "study.nc").exists()


@pytest.mark.parametrize("kw, name", [
    ({"position_band_m": -1.0}, "position_band_m"),
    ({"position_band_m": math.nan}, "position_band_m"),
    ({"attitude_band_rad": -0.1}, "attitude_band_rad"),
    ({"energy_t_s": -1.0}, "energy_t_s"),
    ({"energy_t_s": math.nan}, "energy_t_s"),
    ({"energy_t_s": "10"}, "energy_t_s"),
])
def test_metric_settings_check_their_own_fields(kw, name):
    with pytest.raises(st.ConfigurationError) as e:
        MetricSettings(**kw)
    assert e.value.param == name


def test_metric_settings_accept_an_infinite_energy_horizon():
    assert MetricSettings(energy_t_s=math.inf).energy_t_s == math.inf


def test_the_cores_kind_names_are_accepted_as_tags():
    s = st.stratosphere_scenario("ii")
    text = scenario_to_toml(s)
    assert 'kind = "Dryden"' in text
    assert loads_scenario(text.replace('kind = "Dryden"', 'kind = "dryden"')) == s


@pytest.mark.parametrize("text", ["a = " + "[" * 5000 + "]" * 5000, "a = " + "{b = " * 5000 + "}" * 5000])
def test_deeply_nested_input_is_a_clear_error_with_the_file_name(text):
    with pytest.raises(st.ConfigurationError, match="nested too deeply") as e:
        loads_scenario(text, "deep.toml")
    assert str(e.value).startswith("deep.toml: ")
    with pytest.raises(st.ConfigurationError, match="nested too deeply"):
        loads_study(text, "deep-study.toml")
