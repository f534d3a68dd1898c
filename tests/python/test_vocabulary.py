"""One vocabulary (issue 19): each controller has one name in code, files, the CLI and the
summaries (``"ii"``, ``"ce"``, ``"pid"``, ``"open_loop"``), units are suffixed in lower case
(``_n`` for newtons), recording is ``record_every`` (steps) or ``record_dt_s`` (seconds). The
former spellings still work for one release, with a DeprecationWarning.
"""

import dataclasses
import re
import typing
import warnings

import numpy as np
import pytest

import stratotrack as st
from stratotrack.config import controllers
from stratotrack.experiments import paper
from stratotrack.study import metrics


def test_each_controller_has_one_kind():
    assert [c.kind for c in controllers.CONTROLLER_TYPES] == ["ii", "pid", "ce", "open_loop", "external", "lqr"]
    assert st.paper_scenario().controller_kind == "ii" and st.paper_scenario().name == "ii-A"
    assert st.paper_scenario("ii", gains="B").name == "ii-B"
    assert st.stratosphere_scenario("ii").controller_kind == "ii"
    for cls in controllers.CONTROLLER_TYPES:
        assert cls().describe()["kind"] == cls.kind  # the summaries' name
    assert st.paper_scenario().controller.label().startswith("ii ")
    assert 'kind = "ii"' in st.paper_scenario().to_toml()
    assert list(paper.CASES)[:2] == ["ii-A", "ii-B"]


def test_paper_scenario_keeps_the_pid_mode_as_second_argument():
    assert st.paper_scenario("pid", "force").controller == st.PidGains(mode="force")
    with pytest.raises(st.ConfigurationError) as info:
        st.paper_scenario("ii", gains="C")
    assert info.value.param == "gains"


def test_the_former_gain_set_spelling_warns_and_still_works():
    for old in ("A", "B", "a"):
        with pytest.warns(DeprecationWarning, match=r'paper_scenario\("ii", gains='):
            scn = st.paper_scenario(old)
        assert scn == st.paper_scenario("ii", gains=old.upper())


def test_the_former_controller_kind_warns_and_still_reads():
    with pytest.warns(DeprecationWarning, match="'adaptive'.*'ii'"):
        scn = st.study.loads_scenario('[controller]\nkind = "adaptive"\nk_p = 1.0\nk_d = 1.0\nk_z = 3.0\ndelta = 10.0\n')
    assert scn.controller == st.AdaptiveGains(1.0, 1.0, 3.0, 10.0)
    with pytest.warns(DeprecationWarning, match="'adaptive'"):
        assert controllers.controller_type("adaptive") is st.AdaptiveGains
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert controllers.controller_type("ii") is st.AdaptiveGains
    with pytest.raises(st.ConfigurationError):
        controllers.controller_type("I&I")


def test_the_former_case_names_warn_and_still_run():
    with pytest.warns(DeprecationWarning, match="'adaptive-B'.*'ii-B'"):
        runs = paper.run_cases(t_final_s=0.2, record_every=100, cases=["adaptive-B"])
    assert list(runs) == ["ii-B"] and runs["ii-B"].scenario == st.paper_scenario("ii", gains="B")


def _fields(cls):
    return [f.name for f in dataclasses.fields(cls)]


def test_units_are_suffixed_in_lower_case():
    parts = [st.AirshipParams, st.InitialState, st.Limits, st.Scenario, st.Helix, st.Line, st.Fourier,
             st.Actuators, st.Wind, st.Dryden, st.WindSinusoids, st.RK4, st.Adaptive, *controllers.CONTROLLER_TYPES]
    names = [n for cls in parts for n in _fields(cls)] + [m.name for m in metrics.registered_metrics()
                                                           if not m.description.startswith("deprecated")]
    upper = [n for n in names if re.search(r"_[A-Z]+$", n)]
    assert upper == [], upper
    assert "thrust_max_n" in _fields(st.Actuators)


def test_the_former_metric_names_are_kept_for_one_release():
    res = st.Simulator(st.paper_scenario()).run(t_final_s=0.5, record_every=10)
    row = metrics.extract(res, metrics.MetricSettings())
    for i in (1, 2):
        assert np.array_equal(row[f"peak_thrust_{i}_N"], row[f"peak_thrust_{i}_n"])
    old = {m.name: m for m in metrics.registered_metrics()}["peak_thrust_1_N"]
    assert old.description.startswith("deprecated") and "peak_thrust_1_n" in old.description


def test_recording_is_record_every_steps_or_record_dt_s_seconds():
    run_hints = typing.get_type_hints(st.Simulator.run)
    assert "record_every" in run_hints and "record_dt_s" in _fields(st.Adaptive)
    assert "record_every" in _fields(st.study.spec.RunSettings)
    runs = paper.run_cases(t_final_s=0.2, record_every=100, cases=["ce"])
    s = paper.summarize(runs)
    assert s["settings"]["record_dt_s"] == pytest.approx(0.1) and "sample_dt_s" not in s["settings"]
    assert s["cases"]["ce"]["record_dt_s"] == pytest.approx(0.1)
