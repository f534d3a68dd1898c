"""One run entry point (issue 19): single runs and batches with either integrator go through
``_core.run``; one argument checker serves both integrators; every attribute of a result is
set at construction."""

import numpy as np
import pytest
import stratotrack as st
from stratotrack import _core
from stratotrack.results.result import SimulationResult

PAPER = st.paper_scenario("ii")
INTEGRATORS = [None, st.RK4(dt_s=1e-3), st.Adaptive(rtol=1e-8)]
IDS = ["default", "rk4", "adaptive"]


@pytest.fixture(scope="module")
def sim():
    return st.Simulator(PAPER)


def test_the_core_has_one_run_entry_point():
    for old in ("run_batch", "run_adaptive", "run_batch_adaptive", "time_run_adaptive"):
        assert not hasattr(_core, old), old
    assert not hasattr(_core.Simulator, "run") and not hasattr(_core.Simulator, "time_run")


@pytest.mark.parametrize("integrator", INTEGRATORS, ids=IDS)
@pytest.mark.parametrize("kw, param", [
    ({"record_every": "10"}, "record_every"),
    ({"record_every": 2.0}, "record_every"),
    ({"dt_s": "0.001"}, "dt_s"),
    ({"dt_s": -1.0}, "dt_s"),
    ({"t_final_s": "1"}, "t_final_s"),
    ({"progress": 3}, "progress"),
])
def test_one_checker_for_both_integrators(sim, integrator, kw, param):
    args = dict(t_final_s=1.0, dt_s=1e-3, record_every=100, integrator=integrator)
    args.update(kw)
    if param == "dt_s" and isinstance(integrator, st.RK4):
        args["integrator"] = None  # RK4(dt_s=...) replaces dt_s
    with pytest.raises(st.ConfigurationError) as info:
        sim.run(**args)
    assert info.value.param == param
    with pytest.raises(st.ConfigurationError) as info:
        st.run_batch([PAPER], **args)
    assert info.value.param == param


def test_a_bad_integrator_is_named(sim):
    for bad in ("adaptive", 1e-3, st.Scenario):
        with pytest.raises(st.ConfigurationError) as info:
            sim.run(t_final_s=1.0, integrator=bad)
        assert info.value.param == "integrator"


@pytest.mark.parametrize("integrator", INTEGRATORS, ids=IDS)
def test_results_say_what_ran(sim, integrator):
    res = sim.run(t_final_s=1.0, record_every=100, integrator=integrator)
    kind = "adaptive" if isinstance(integrator, st.Adaptive) else "rk4"
    assert res.integrator == kind and res.t_final_s == 1.0 and res.error is None
    assert set(res.step_stats) == {"accepted", "rejected", "rhs_evals"}
    if kind == "rk4":
        assert res.step_stats == {"accepted": 1000, "rejected": 0, "rhs_evals": 4000}
    [b] = st.run_batch([PAPER], t_final_s=1.0, record_every=100, integrator=integrator)
    assert b.integrator == kind and b.step_stats == res.step_stats and b.t_final_s == 1.0
    assert b.x.tobytes() == res.x.tobytes()


@pytest.mark.parametrize("integrator", INTEGRATORS, ids=IDS)
def test_no_attribute_is_added_after_construction(sim, integrator):
    arrays = {k: np.zeros((1, 6)) for k in ("x", "y", "x_ref", "y_ref", "z1", "z2", "u", "tau")}
    arrays.update(t=np.zeros(1), theta_est=np.zeros((1, 8)))
    declared = set(vars(SimulationResult(arrays, PAPER, 1e-3, 1)))
    assert {"integrator", "step_stats", "step_t", "step_h", "error"} <= declared
    res = sim.run(t_final_s=0.5, record_every=100, integrator=integrator)
    assert set(vars(res)) == declared
    bad = st.Simulator(st.paper_scenario("pid", pid_mode="actuator"))
    with pytest.raises(st.DivergenceError) as info:
        bad.run(t_final_s=2.0, record_every=10, integrator=integrator)
    assert set(vars(info.value.partial)) == declared and info.value.partial.error is info.value
    [b] = st.run_batch([bad.scenario], t_final_s=2.0, record_every=10, integrator=integrator)
    assert set(vars(b)) == declared and isinstance(b.error, st.DivergenceError)


def test_core_run_single_and_batch_agree(sim):
    cfg = st.Adaptive(rtol=1e-8).to_config(0.1, [sim.n_states])
    arrays, err, stats = _core.run(sim._core, cfg, 1.0)
    [(arrays2, err2, stats2)] = _core.run([sim._core], cfg, 1.0, threads=1)
    assert err is None and err2 is None and stats["accepted"] == stats2["accepted"]
    assert all(np.array_equal(arrays[k], arrays2[k]) for k in arrays)
    with pytest.raises(st.ConfigurationError) as info:
        _core.run(sim._core, cfg, 1.0, threads=2)
    assert info.value.param == "threads"
    with pytest.raises(st.ConfigurationError) as info:
        _core.run(sim._core, {"kind": "rk4", "dt_s": "x", "record_every": 1}, 1.0)
    assert info.value.param == "dt_s"
    with pytest.raises(st.ConfigurationError) as info:
        _core.run(sim._core, {"kind": "euler"}, 1.0)
    assert info.value.param == "kind"


def test_one_signal_table_on_both_sides(sim):
    """The core's table names the binding's arrays and the result's attributes; the bytes per
    sample come from its widths."""
    from stratotrack.results import result
    from stratotrack.run import args

    names = tuple(name for name, _, _, _ in _core.SIGNALS)
    assert names[0] == "t" and "tau" in names and "raw" not in names
    assert result.ARRAY_NAMES == names
    declared = [k for k, v in SimulationResult.__annotations__.items() if v == "np.ndarray"]
    assert declared == list(names)
    assert args.BYTES_PER_SAMPLE == result.BYTES_PER_SAMPLE == 8 * sum(w for _, w, _, _ in _core.SIGNALS) == 648
    arrays, _, _ = _core.run(sim._core, st.RK4(1e-3).to_config(1), 0.01)
    assert set(arrays) == set(names) | {"steps", "position_limited_steps", "rate_limited_steps", "event_counts"}
    res = sim.run(t_final_s=0.01, record_every=1)
    for name, width, unit, label in _core.SIGNALS:
        a = getattr(res, name)
        assert a.shape == ((11,) if width == 1 else (11, width)), name
        assert np.array_equal(a, arrays[name]) and unit and label
        assert len(unit.split(",")) in (1, width), (name, unit)
    assert set(result.COLUMN_LABELS) == set(names) - {"t"}
    assert all(len(result.COLUMN_LABELS[n]) == w for n, w, _, _ in _core.SIGNALS if n != "t")
