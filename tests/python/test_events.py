"""The located actuator switches as the Python result reports them (docs/model.md section 19):
``SimulationResult.event_counts`` / ``events``, through RK4, the adaptive integrator, a stepped
run and a file."""

import numpy as np
import pytest

import stratotrack as st
from stratotrack.results.result import EVENT_KINDS

# The stratosphere preset over its first 60 s: its I&I run meets a few switches (a thrust limit
# entered, rate limits) in that window, at either integrator.
T_S = 60.0


@pytest.fixture(scope="module")
def strato():
    return st.stratosphere_scenario("ii")


@pytest.fixture(scope="module")
def rk4_run(strato):
    return st.Simulator(strato).run(t_final_s=T_S, dt_s=0.01, record_every=100)


def test_kinds_are_the_cores_in_order():
    assert EVENT_KINDS == ("position_entered", "position_left", "rate_entered", "rate_left", "weight_saturated",
                           "weight_linear", "branch_flip", "freeze_on", "freeze_off")


def test_ideal_actuators_have_no_events():
    res = st.Simulator(st.paper_scenario()).run(t_final_s=5.0)
    assert list(res.events) == list(EVENT_KINDS)
    assert res.event_counts.dtype == np.int64 and res.event_counts.shape == (len(EVENT_KINDS),)
    assert not res.event_counts.any()


def test_physical_actuators_report_their_switches(rk4_run):
    ev = rk4_run.events
    assert rk4_run.success
    assert sum(ev.values()) > 0
    # a limit is left only after it was entered, and at most one per channel is pending at the end
    for kind in ("position", "rate"):
        pending = ev[f"{kind}_entered"] - ev[f"{kind}_left"]
        assert 0 <= pending <= 6, (kind, ev)


def test_rk4_halving_and_the_adaptive_run_locate_the_same_switches(strato, rk4_run):
    fine = st.Simulator(strato).run(t_final_s=T_S, dt_s=0.005, record_every=200)
    adaptive = st.Simulator(strato).run(t_final_s=T_S, integrator=st.Adaptive(rtol=1e-8, record_dt_s=1.0))
    assert fine.events == rk4_run.events
    assert adaptive.events == rk4_run.events


def test_a_stepped_run_counts_what_one_run_counts(strato, rk4_run):
    run = st.Simulator(strato).start(dt_s=0.01, record_every=100)
    for t in (7.0, 21.5, 40.0, T_S):
        run.advance(t)
    assert run.result().events == rk4_run.events


def test_counts_survive_a_file(rk4_run, tmp_path):
    path = tmp_path / "run.npz"
    rk4_run.to_npz(path)
    back = st.SimulationResult.from_npz(path)
    assert back.events == rk4_run.events
    assert back == rk4_run


def test_a_file_without_counts_reads_as_zero(rk4_run, tmp_path):
    path = tmp_path / "old.npz"
    entries = dict(np.load(_write(rk4_run, tmp_path / "new.npz")))
    del entries["event_counts"]
    np.savez(path, **entries)
    assert not st.SimulationResult.from_npz(path).event_counts.any()


def test_bad_counts_in_a_file_are_refused(rk4_run, tmp_path):
    entries = dict(np.load(_write(rk4_run, tmp_path / "new.npz")))
    entries["event_counts"] = np.array([1, 2])
    path = tmp_path / "bad.npz"
    np.savez(path, **entries)
    with pytest.raises(st.ConfigurationError, match="event_counts"):
        st.SimulationResult.from_npz(path)


def _write(res, path):
    res.to_npz(path)
    return path
