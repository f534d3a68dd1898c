"""Study throughput: one ``run_batch`` against the study runner, locally and on a Dask
``LocalCluster`` of worker processes, on the same Monte-Carlo study and the same cores.

    python benches/bench_study.py [--runs 32] [--t-final 60] [--workers 2] [--repeats 3] [--json out.json]

Prints, best of ``--repeats`` (the variants alternate inside each repeat so that a change of
machine load hits them alike):
* ``run_batch`` of every scenario on all cores (rayon threads): the yardstick;
* ``run_study`` locally (chunks of 4 per core, metrics extracted);
* ``run_study(client=...)`` on ``--workers`` worker processes of 1 thread each at the default
  chunk size, and its overhead against ``run_batch``;
* the same at chunk sizes 1, 2, 4, 8, 16 (the chunk-size trade-off).
The cluster is started once, before timing (its start-up is reported apart).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import time

import stratotrack as st
from stratotrack.study.runner import DEFAULT_CHUNK_SIZE


def _cpu_self() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _cpu_all(client) -> float:
    """CPU seconds used so far by this process (client, and the scheduler of a LocalCluster)
    and by every worker process."""
    workers = client.run(_cpu_self) if client is not None else {}
    return _cpu_self() + sum(workers.values())


def timed(fn, client):
    c0 = _cpu_all(client)
    t0 = time.perf_counter()
    fn()
    wall = time.perf_counter() - t0
    return wall, _cpu_all(client) - c0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=32)
    ap.add_argument("--t-final", type=float, default=60.0)
    ap.add_argument("--dt", type=float, default=1e-3)
    ap.add_argument("--record-every", type=int, default=1000)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--chunks", type=int, nargs="*", default=[1, 2, 4, 8, 16])
    ap.add_argument("--no-profile", action="store_true",
                    help="start the workers with Dask's statistical profiler off (distributed.worker.profile)")
    ap.add_argument("--json", metavar="PATH")
    a = ap.parse_args()

    import dask
    import distributed

    if a.no_profile:
        dask.config.set({"distributed.worker.profile.enabled": False})

    load0 = ", ".join(f"{x:.1f}" for x in os.getloadavg())
    scns = st.monte_carlo(st.paper_scenario("ii"), a.runs, seed=1)
    kw = dict(t_final_s=a.t_final, dt_s=a.dt, record_every=a.record_every)
    t0 = time.perf_counter()
    cluster = distributed.LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=40)
    client = distributed.Client(cluster)
    startup = time.perf_counter() - t0
    client.run(lambda: __import__("stratotrack"))  # import on the workers before timing
    st.run_study(scns[:2], client=client, **kw)  # warm up
    st.run_batch(scns[:2], **kw)

    variants = {
        "run_batch": lambda: st.run_batch(scns, **kw),
        "run_study_local": lambda: st.run_study(scns, **kw),
    }
    for c in sorted(set(a.chunks) | {DEFAULT_CHUNK_SIZE}):
        variants[f"dask_chunk_{c}"] = (lambda c=c: st.run_study(scns, client=client, chunk_size=c, **kw))
    best = {k: float("inf") for k in variants}
    cpu = {k: float("inf") for k in variants}
    for _ in range(a.repeats):
        for k, fn in variants.items():
            wall, used = timed(fn, client)
            best[k] = min(best[k], wall)
            cpu[k] = min(cpu[k], used)
    # background CPU of the idle cluster (heartbeats, monitors, profiler), per second of wall
    c0, t0 = _cpu_all(client), time.perf_counter()
    time.sleep(3.0)
    idle_rate = (_cpu_all(client) - c0) / (time.perf_counter() - t0)
    client.close()
    cluster.close()

    steps = a.runs * round(a.t_final / a.dt)
    rows = []
    print(f"{a.runs} Monte-Carlo runs of {a.t_final:g} s at dt = {a.dt:g} s ({steps:.3g} RK4 steps), "
          f"{os.cpu_count()} cores, {a.workers} Dask worker processes x 1 thread; best of {a.repeats}")
    print(f"cluster start-up: {startup:.2f} s (not in the figures); load average before: {load0}")
    print("CPU = seconds of CPU used by this process (client, scheduler) and every worker process")
    print(f"{'variant':<22} {'wall (s)':>9} {'runs/s':>8} {'wall vs batch':>14} {'CPU (s)':>8} "
          f"{'CPU vs batch':>13} {'us/step (CPU)':>14}")
    for k in variants:
        w, c = best[k], cpu[k]
        ow, oc = 100.0 * (w / best["run_batch"] - 1.0), 100.0 * (c / cpu["run_batch"] - 1.0)
        rows.append({"variant": k, "wall_s": w, "cpu_s": c, "runs_per_s": a.runs / w, "wall_overhead_pct": ow,
                     "cpu_overhead_pct": oc})
        tag = " (default)" if k == f"dask_chunk_{DEFAULT_CHUNK_SIZE}" else ""
        print(f"{k + tag:<22} {w:>9.3f} {a.runs / w:>8.2f} {ow:>+13.1f}% {c:>8.3f} {oc:>+12.1f}% "
              f"{1e6 * c / steps:>14.3f}")
    print(f"idle cluster background: {idle_rate:.3f} CPU s per wall s (heartbeats, monitors, profiler)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"args": vars(a), "startup_s": startup, "idle_cpu_rate": idle_rate, "load0": load0,
                       "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
