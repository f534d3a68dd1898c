"""Reliability of sweeps (issue 23, third round): a sweep's points are built lazily, chunk by
chunk, so a study's memory does not grow with its grid; the run limit stays as a deliberate,
documented cap checked before anything is built."""

from __future__ import annotations

import gc
import time

import pytest

import stratotrack as st
from stratotrack.config.scenario import Scenario
from stratotrack.study import plan as plan_mod
from stratotrack.study.plan import MAX_STUDY_RUNS, SweepPoints

xr = pytest.importorskip("xarray")

BASE = st.paper_scenario("ii")


def _alive() -> int:
    gc.collect()
    return sum(1 for o in gc.get_objects() if isinstance(o, Scenario))


def _counting(monkeypatch):
    built = [0]
    real = plan_mod.set_paths

    def counted(*a, **k):
        built[0] += 1
        return real(*a, **k)

    monkeypatch.setattr(plan_mod, "set_paths", counted)
    return built


def test_sweep_builds_no_point(monkeypatch):
    built = _counting(monkeypatch)
    t0 = time.perf_counter()
    plan = st.sweep(BASE, {"controller.k_p": [1.0 + 1e-3 * i for i in range(300)],
                           "plant.mass_kg": [5.0e4 + i for i in range(300)]})
    assert time.perf_counter() - t0 < 2.0
    assert built[0] == 0 and len(plan) == 90_000 and plan.shape == (300, 300)
    assert isinstance(plan.scenarios, SweepPoints) and len(plan.scenarios) == 90_000
    assert "90000 runs" in repr(plan) and built[0] == 0


def test_points_are_built_on_demand_in_c_order(monkeypatch):
    plan = st.sweep(BASE, {"controller.k_p": [1.0, 2.0, 3.0], "plant.mass_kg": [5.0e4, 6.0e4]})
    pts = plan.scenarios
    got = [(s.controller.k_p, s.plant.mass_kg) for s in pts]
    assert got == [(1.0, 5e4), (1.0, 6e4), (2.0, 5e4), (2.0, 6e4), (3.0, 5e4), (3.0, 6e4)]
    assert [(pts[i].controller.k_p, pts[i].plant.mass_kg) for i in range(6)] == got
    assert pts[-1] == pts[5] and pts[2:4] == [pts[2], pts[3]]
    assert pts[4].name == "ii-A[controller.k_p=3.0, plant.mass_kg=50000.0]"
    with pytest.raises(IndexError):
        pts[6]
    with pytest.raises(IndexError):
        pts[-7]


def test_a_large_grid_starts_its_first_chunk_without_building_the_rest(monkeypatch):
    built = _counting(monkeypatch)
    plan = st.sweep(BASE, {"controller.k_p": [1.0 + 1e-3 * i for i in range(100)],
                           "plant.mass_kg": [5.0e4 + i for i in range(100)]})
    seen = []

    def stop(done, total):
        seen.append((done, total, built[0]))
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as e:
        st.run_study(plan, t_final_s=0.01, record_every=10, chunk_size=4, threads=1, progress=stop)
    assert seen == [(4, 10_000, 4)]  # one chunk built and run, nothing else
    ds = e.value.partial
    assert ds["status"].shape == (100, 100)
    status = ds["status"].values.ravel()
    assert list(status[:4]) == ["ok"] * 4 and set(status[4:]) == {"KeyboardInterrupt"}
    assert "4 of 10000 runs had finished" in str(e.value)


def test_scenarios_alive_during_a_study_are_bounded_by_the_chunk_size():
    plan = st.sweep(BASE, {"controller.k_p": [1.0 + 0.01 * i for i in range(8)],
                           "controller.k_d": [2.0 + 0.01 * i for i in range(5)]})
    before = _alive()
    peak = [0]

    def watch(done, total):
        peak[0] = max(peak[0], _alive() - before)

    ds = st.run_study(plan, t_final_s=0.01, record_every=10, chunk_size=5, threads=1, progress=watch)
    assert ds["status"].shape == (8, 5)
    assert bool((ds["status"] == "ok").all())
    # 40 points, chunks of 5: at most the chunk just run is alive (on main: all 40 held)
    assert peak[0] <= 5 + 1
    assert _alive() - before <= 0


def test_lazy_sweep_dataset_is_the_same_as_a_list_of_its_points():
    axes = {"controller.k_d": [0.005, 3.0], "controller.delta": [1.0, 100.0]}  # k_d = 0.005: invalid
    plan = st.sweep(BASE, axes)
    ds = plan.run(t_final_s=0.5, record_every=100, chunk_size=1)
    status = ds["status"].values.ravel().tolist()
    assert status.count("ConfigurationError") >= 1 and "ok" in status
    pts = list(plan.scenarios)
    valid = [s for s in pts if isinstance(s, Scenario)]
    alone = st.run_study(valid, t_final_s=0.5, record_every=100)
    got = ds["final_position_error_m"].values.ravel()[[isinstance(s, Scenario) for s in pts]]
    assert got.tolist() == alone["final_position_error_m"].values.tolist()
    bad = [str(s) for s in pts if not isinstance(s, Scenario)]
    assert ds["message"].values.ravel()[[not isinstance(s, Scenario) for s in pts]].tolist() == bad
    assert bool(ds["wall_time_s"].values.ravel()[[not isinstance(s, Scenario) for s in pts]].size)


def test_invalid_points_after_the_last_chunk_are_counted_in_the_progress():
    plan = st.sweep(BASE, {"controller.k_d": [3.0, 0.005]})  # the last point is invalid
    seen = []
    ds = plan.run(t_final_s=0.1, record_every=100, chunk_size=1, progress=lambda d, n: seen.append((d, n)))
    assert seen[-1] == (2, 2)
    assert list(ds["status"].values) == ["ok", "ConfigurationError"]


def test_the_run_cap_is_documented_and_checked_before_building(monkeypatch):
    built = _counting(monkeypatch)
    axes = {"plant.mass_kg": [5.0e4 + i for i in range(1000)],
            "plant.rho_kg_m3": [0.1 + 1e-4 * i for i in range(MAX_STUDY_RUNS // 1000 + 1)]}
    with pytest.raises(st.ConfigurationError, match="MAX_STUDY_RUNS") as e:
        st.sweep(BASE, axes)
    assert e.value.param == "axes" and built[0] == 0
    assert MAX_STUDY_RUNS == 100_000
