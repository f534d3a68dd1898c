"""Studies on a real dask.distributed LocalCluster of 2 worker processes: the same dataset as
the local run, bit for bit; a worker killed mid-study; bad runs as statuses."""

from __future__ import annotations

import os
import signal

import pytest

import stratotrack as st

xr = pytest.importorskip("xarray")
distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=40)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def _strip(ds):
    return ds.drop_vars("wall_time_s")  # a measurement, not a result


def test_sweep_on_the_cluster_is_bit_identical_to_the_local_run(client):
    plan = st.sweep(st.paper_scenario("pid"), {"controller.mode": ["acceleration", "actuator", "force"],
                                                "controller.k_d[3]": [12.0, 16.0, 20.0],
                                                "limits.max_position_error_m": [1e6, 400.0]})
    seen = []
    kw = dict(t_final_s=2.0, record_every=50, traces_every=4)
    remote = plan.run(client=client, chunk_size=2, progress=lambda d, n: seen.append((d, n)), **kw)
    local = plan.run(**kw)
    xr.testing.assert_identical(_strip(remote), _strip(local))
    assert set(remote["status"].values.ravel()) == {"ok", "DivergenceError", "ConfigurationError"}
    # 9 valid runs in 5 chunks of <= 2; the 9 invalid points count as done when the lazy
    # sweep reaches them (they are not built before)
    assert seen[-1] == (18, 18) and 5 <= len(seen) <= 6
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_monte_carlo_on_the_cluster_is_bit_identical_to_the_local_run(client):
    scns = st.monte_carlo(st.paper_scenario("ii"), 12, seed=7)
    remote = st.run_study(scns, t_final_s=2.0, record_every=100, client=client, chunk_size=3)
    local = st.run_study(scns, t_final_s=2.0, record_every=100)
    xr.testing.assert_identical(_strip(remote), _strip(local))
    assert remote.sizes["run"] == 12 and (remote["status"] == "ok").all()


def test_a_worker_killed_mid_study_loses_nothing(client):
    """Kill (SIGKILL) the worker process that is running a chunk as soon as the first chunk
    is back: the scheduler reruns its chunks on the other worker (and the restarted one)."""
    scns = st.monte_carlo(st.paper_scenario("ii"), 16, seed=11)
    kw = dict(t_final_s=30.0, record_every=500)
    killed = []

    def kill_once(done, total):
        if killed or done >= total:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if not busy:
            return
        pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append((busy[0], pid, done))

    remote = st.run_study(scns, client=client, chunk_size=2, progress=kill_once, **kw)
    assert killed and killed[0][2] < 16, "the kill must land before the study ends"

    def reruns(dask_scheduler):
        starts = {}
        for key, _start, finish, *_ in dask_scheduler.transition_log:
            if str(key).startswith("stratotrack-chunk-") and finish == "processing":
                starts[str(key)] = starts.get(str(key), 0) + 1
        return sorted(k for k, n in starts.items() if n > 1)

    assert client.run_on_scheduler(reruns), "the killed worker's chunk was scheduled again"
    local = st.run_study(scns, **kw)
    xr.testing.assert_identical(_strip(remote), _strip(local))
    assert remote.sizes["run"] == 16 and (remote["status"] == "ok").all()


def test_study_command_on_a_local_cluster_writes_the_same_dataset(tmp_path):
    from stratotrack.cli import main
    from stratotrack.study.io import open_dataset

    (tmp_path / "mc.toml").write_text('name = "mc"\n[run]\nt_final_s = 1.0\nchunk_size = 2\n'
                                      '[monte_carlo]\nn = 5\nseed = 2\n[monte_carlo.spread]\nmass_kg = 0.1\n'
                                      '[outputs]\nplots = false\n')
    assert main(["study", str(tmp_path / "mc.toml"), "--out", str(tmp_path / "d"), "--workers", "2", "-q"]) == 0
    assert main(["study", str(tmp_path / "mc.toml"), "--out", str(tmp_path / "l"), "-q"]) == 0
    remote, local = open_dataset(tmp_path / "d" / "study.nc"), open_dataset(tmp_path / "l" / "study.nc")
    xr.testing.assert_identical(_strip(remote), _strip(local))
    # (the actuator-saturation metrics are always there: zero fractions with ideal actuators)
    assert set(remote.coords) == {"run", "plant.mass_kg", "actuator"} and remote.sizes["run"] == 5
    assert float(abs(remote["position_limited_fraction"]).max()) == 0.0
