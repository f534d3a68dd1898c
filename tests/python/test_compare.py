"""st.compare: named entries in one batch, the study metrics on an ``entry`` dimension, one
figure whose title comes from the entries and the scenarios (never fixed text)."""

import dataclasses
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

import stratotrack as st  # noqa: E402
from stratotrack.plot import figures  # noqa: E402
from stratotrack.study.metrics import MetricSettings, extract  # noqa: E402

pytest.importorskip("xarray")

T, DT, EVERY = 2.0, 1e-2, 10


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


@pytest.fixture(scope="module")
def cmp():
    entries = {
        "I&I A": st.paper_scenario("ii"),
        "PID": st.PidGains(),
        "PID actuator": st.PidGains(mode="actuator"),  # diverges within 1 s
        "strato CE": st.stratosphere_scenario("ce"),
    }
    return st.compare(entries, t_final_s=T, dt_s=DT, record_every=EVERY, traces=True)


def test_dataset_is_the_study_metrics_of_independent_runs(cmp):
    ds = cmp.dataset
    assert list(ds["entry"].values) == ["I&I A", "PID", "PID actuator", "strato CE"]
    assert cmp.names == list(ds["entry"].values)
    # every entry against its own single run: the same metrics bit for bit (wall time aside)
    for name in ("I&I A", "strato CE"):
        alone = st.Simulator(cmp.scenarios[name]).run(t_final_s=T, dt_s=DT, record_every=EVERY)
        want = extract(alone, MetricSettings())
        for key, val in want.items():
            if key in ("wall_time_s", "status", "message"):
                continue
            got = ds[key].sel(entry=name).values
            np.testing.assert_array_equal(got, val, err_msg=f"{name}: {key}")
        np.testing.assert_array_equal(ds["trace_x"].sel(entry=name).values, alone.x)
        np.testing.assert_array_equal(ds["trace_u"].sel(entry=name).values, alone.u)
    assert ds.attrs["t_final_s"] == T and ds.attrs["dt_s"] == DT


def test_controller_entries_are_applied_to_base(cmp):
    base = st.paper_scenario("ii")
    pid = cmp.scenarios["PID"]
    assert pid.controller == st.PidGains() and pid.name == "PID"
    assert dataclasses.replace(pid, controller=base.controller, name=base.name) == base
    assert cmp["PID"].name == "PID"
    # another base
    strato = st.stratosphere_scenario("ii")
    c = st.compare({"pid": st.PidGains()}, t_final_s=0.5, dt_s=DT, record_every=5, base=strato)
    assert c.scenarios["pid"].actuators == strato.actuators and c.scenarios["pid"].wind == strato.wind


def test_a_failed_entry_is_a_status_not_an_exception(cmp):
    ds = cmp.dataset
    with pytest.raises(st.SimulationError) as e:
        st.Simulator(cmp.scenarios["PID actuator"]).run(t_final_s=T, dt_s=DT, record_every=EVERY)
    assert ds["status"].sel(entry="PID actuator").item() == type(e.value).__name__
    assert not bool(ds["success"].sel(entry="PID actuator"))
    assert float(ds["failure_time_s"].sel(entry="PID actuator")) == e.value.t_s < 1.0
    assert bool(ds["success"].sel(entry="PID"))
    # NaN after the failure in the traces
    tx = ds["trace_x"].sel(entry="PID actuator").values
    assert np.isnan(tx[-1]).all() and np.isfinite(tx[0]).all()


def test_figure_titles_come_from_the_entries_and_scenarios(cmp):
    fig = cmp.plot()
    title = fig._suptitle.get_text()
    for name in cmp.names:
        assert name in title
    assert "paper helix" not in title
    assert "helix climbing 2 m/s, R = 500 m" in title  # the paper's set-up
    assert "circle, R = 3000 m" in title and "physical actuators" in title and "turbulence" in title
    axs = [a for a in fig.axes if a.get_visible()]
    assert len(axs) == 6
    # the first panel draws the position error of each entry, labelled by its name
    lines = {ln.get_label(): ln for ln in axs[0].get_lines() if not ln.get_label().startswith("_")}
    np.testing.assert_allclose(lines["I&I A"].get_ydata(), np.linalg.norm(cmp["I&I A"].z1[:, 3:], axis=1))
    assert any(lab.startswith("PID actuator (stopped at") for lab in lines)
    assert "rad" in axs[1].get_ylabel() and "(N)" in axs[3].get_ylabel()


def test_plot_comparison_title_and_paper_energy_follow_the_scenarios(cmp):
    # the paper's energy figures only for runs of the paper's set-up
    paper = figures.plot_comparison({"I&I A": cmp["I&I A"], "PID": cmp["PID"]})
    energy = [ln.get_label() for ln in paper.axes[3].get_lines()]
    assert any("4.334e+09" in lab for lab in energy)
    assert "I&I A, PID" in paper._suptitle.get_text() and "paper helix" not in paper._suptitle.get_text()
    other = figures.plot_comparison({"I&I A": cmp["I&I A"], "strato CE": cmp["strato CE"]})
    assert not any("e+09" in ln.get_label() for ln in other.axes[3].get_lines())
    assert "physical actuators" in other._suptitle.get_text()
    fig3d = figures.plot_path_3d(cmp["strato CE"])
    assert "helix" not in fig3d.axes[0].get_title() and "circle" in fig3d.axes[0].get_title()


def test_bad_entries_are_named():
    with pytest.raises(st.ConfigurationError) as e:
        st.compare({"a": st.paper_scenario("ii"), "b": 3.0}, t_final_s=0.1)
    assert e.value.param == "entries['b']"
    with pytest.raises(st.ConfigurationError) as e:
        st.compare({}, t_final_s=0.1)
    assert e.value.param == "entries"
    with pytest.raises(st.ConfigurationError) as e:
        st.compare({"a": st.PidGains()}, t_final_s=0.1, base="paper")
    assert e.value.param == "base"
