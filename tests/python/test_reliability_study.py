"""Reliability of studies (issue 23): a sweep has a size limit, Ctrl-C keeps every finished
run's metrics, a Dask client in a bad state is named, a list of scenarios of different kinds
runs, gathered traces are checked against a memory cap before anything runs."""

from __future__ import annotations

import dataclasses
import threading
import time

import pytest

import stratotrack as st
from stratotrack.study import runner

xr = pytest.importorskip("xarray")


def test_sweep_over_the_run_limit_is_refused_before_building_anything():
    from stratotrack.study.plan import MAX_STUDY_RUNS

    base = st.paper_scenario("ii")
    n = 1000
    axes = {"plant.mass_kg": [5.0e4 + i for i in range(n)],
            "plant.rho_kg_m3": [0.1 + 1e-4 * i for i in range(MAX_STUDY_RUNS // n + 1)]}
    start = time.perf_counter()
    with pytest.raises(st.ConfigurationError, match="over the limit") as e:
        st.sweep(base, axes)
    assert time.perf_counter() - start < 5.0
    assert e.value.param == "axes" and "101000 runs" in str(e.value)


def test_ctrl_c_between_chunks_keeps_the_finished_runs():
    scns = st.monte_carlo(st.paper_scenario("ii"), 6, seed=3)

    def stop(done, total):
        if done >= 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt) as e:
        st.run_study(scns, t_final_s=1.0, record_every=100, chunk_size=2, progress=stop)
    ds = e.value.partial
    assert ds.sizes["run"] == 6
    status = list(ds["status"].values)
    assert status[:2] == ["ok", "ok"] and status[2:] == ["KeyboardInterrupt"] * 4
    full = st.run_study(scns, t_final_s=1.0, record_every=100)
    xr.testing.assert_identical(ds["final_position_error_m"][:2], full["final_position_error_m"][:2])
    assert "2 of 6 runs had finished" in str(e.value)


def test_an_exception_of_the_progress_callback_keeps_the_finished_runs_too():
    scns = st.monte_carlo(st.paper_scenario("ii"), 4, seed=3)

    def boom(done, total):
        raise RuntimeError("callback failed")

    with pytest.raises(RuntimeError, match="callback failed") as e:
        st.run_study(scns, t_final_s=1.0, record_every=100, chunk_size=2, progress=boom)
    assert list(e.value.partial["status"].values) == ["ok", "ok", "RuntimeError", "RuntimeError"]


def test_ctrl_c_inside_a_chunk_keeps_the_runs_of_that_chunk_that_finished():
    import _thread

    scns = st.monte_carlo(st.paper_scenario("ii"), 6, seed=5)
    kw = dict(t_final_s=20.0, record_every=1000, threads=1)
    t0 = time.perf_counter()
    st.run_study(scns[:1], **kw)
    one = time.perf_counter() - t0
    timer = threading.Timer(2.5 * one, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt) as e:
            st.run_study(scns, chunk_size=6, **kw)  # one chunk: every run in the same batch
    finally:
        timer.cancel()
    ds = e.value.partial
    ok = int((ds["status"] == "ok").sum())
    assert 1 <= ok < 6
    assert set(ds["status"].values[ok:]) == {"KeyboardInterrupt"}
    assert bool(ds["final_position_error_m"][:ok].notnull().all())
    assert f"{ok} of 6 runs had finished" in str(e.value)


def test_a_list_of_scenarios_of_different_kinds_runs():
    a = st.paper_scenario("ii")
    line = dataclasses.replace(a, trajectory=st.Line(), attitude_mode="level", name="line")
    ds = st.run_study([a, line], t_final_s=0.5, record_every=100)
    assert ds.sizes["run"] == 2 and ds["status"].values[0] == "ok"
    assert "trajectory.radius_m" not in ds.coords  # a field only the helix has


def test_print_plan_is_compact():
    plan = st.sweep(st.paper_scenario("ii"), {"controller.k_p": [1.0, 2.0, 3.0], "plant.mass_kg": [5e4, 6e4]})
    text = repr(plan)
    assert len(text) < 200 and "6 runs" in text and "controller.k_p: 3" in text
    mc = st.study.runs(st.monte_carlo(st.paper_scenario("ii"), 50, seed=1))
    assert len(repr(mc)) < 400 and "50 runs" in repr(mc)


def test_gathered_traces_over_the_cap_are_refused_before_anything_runs(monkeypatch):
    monkeypatch.setattr(runner, "MAX_TRACE_SAMPLES", 1000)
    seen = []
    scns = st.monte_carlo(st.paper_scenario("ii"), 4, seed=1)
    with pytest.raises(st.ConfigurationError, match="trace samples") as e:
        st.run_study(scns, t_final_s=10.0, record_every=10, traces_every=1, progress=lambda d, n: seen.append(d))
    assert e.value.param == "traces_every" and not seen
    assert "4 runs x 1001 samples" in str(e.value)


def test_gathered_traces_larger_than_the_memory_are_refused(monkeypatch):
    monkeypatch.setattr(runner, "available_memory_bytes", lambda: 10_000)
    with pytest.raises(st.ConfigurationError, match="memory available"):
        st.run_study(st.monte_carlo(st.paper_scenario("ii"), 2, seed=1), t_final_s=1.0, record_every=1,
                     traces_every=1)


distributed = pytest.importorskip("distributed")


def test_a_closed_dask_client_is_named():
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    client = distributed.Client(cluster)
    client.close()
    try:
        with pytest.raises(st.ConfigurationError, match="client is closed") as e:
            st.run_study(st.monte_carlo(st.paper_scenario("ii"), 2, seed=1), t_final_s=0.5, client=client)
        assert e.value.param == "client"
    finally:
        cluster.close()


def test_a_cluster_with_no_worker_times_out_with_a_clear_message(monkeypatch):
    monkeypatch.setattr(runner, "WORKER_TIMEOUT_S", 1.0)
    cluster = distributed.LocalCluster(n_workers=0, processes=False, dashboard_address=None)
    client = distributed.Client(cluster)
    box = {}

    def go():
        try:
            st.run_study(st.monte_carlo(st.paper_scenario("ii"), 2, seed=1), t_final_s=0.5, client=client)
        except BaseException as e:  # noqa: BLE001 - reported to the test thread
            box["error"] = e

    th = threading.Thread(target=go, daemon=True)
    th.start()
    th.join(30.0)
    try:
        assert not th.is_alive(), "run_study blocked on a cluster with no worker"
        assert isinstance(box.get("error"), TimeoutError)
        assert "no worker" in str(box["error"]) and "1 s" in str(box["error"])
    finally:
        client.close()
        cluster.close()


def test_ctrl_c_during_a_dask_study_keeps_the_finished_runs():
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    client = distributed.Client(cluster)
    scns = st.monte_carlo(st.paper_scenario("ii"), 6, seed=3)

    def stop(done, total):
        raise KeyboardInterrupt

    try:
        with pytest.raises(KeyboardInterrupt) as e:
            st.run_study(scns, t_final_s=1.0, record_every=100, chunk_size=2, client=client, progress=stop)
        status = e.value.partial["status"].values
        assert (status == "ok").sum() == 2 and (status == "KeyboardInterrupt").sum() == 4
    finally:
        client.close()
        cluster.close()


def test_a_client_whose_scheduler_is_gone_is_named():
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    client = distributed.Client(cluster)
    cluster.close()  # the scheduler stops; the client object stays "running" for a moment or is closed
    try:
        with pytest.raises((st.ConfigurationError, TimeoutError)) as e:
            st.run_study(st.monte_carlo(st.paper_scenario("ii"), 2, seed=1), t_final_s=0.5, client=client)
        assert not isinstance(e.value, AttributeError)
        assert "client" in str(e.value) or "worker" in str(e.value)
    finally:
        client.close()
