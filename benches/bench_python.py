"""Python-side benchmark: the Rust core against the numpy yardstick, in the same process.

    python benches/bench_python.py [--json out.json] [--quick]

Prints (and optionally writes as JSON):
* microseconds per RK4 step of the numpy yardstick (benches/numpy_yardstick.py, the same
  80-state closed loop written the way a researcher would) and of the Rust core, and their
  ratio;
* the real-time factor of the Rust core at the documented step (simulated s per wall s);
* the same for the PID and the certainty-equivalence loop (and the CE loop of the yardstick,
  whose W is built column by column from dense matrices);
* where the CPU has AVX2, the same figures for the baseline (SSE2) build of the step loop;
* the cost of the Python call: a 1 s simulated run through ``Simulator.run`` (arrays, result
  object) against the same run timed inside Rust (``_core.time_run``);
* batch throughput on 1 thread and on all cores (``run_batch``) and the speed-up;
* peak memory of a long run recording 1 sample in 1000 against recording every step.
Figures are best-of-N wall times; run on an otherwise idle machine.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time


sys.path.insert(0, os.path.dirname(__file__))

import numpy_yardstick as ny  # noqa: E402

import stratotrack as st  # noqa: E402
from stratotrack import _core  # noqa: E402


def best_of(fn, repeats):
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} logical cores, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def peak_rss_mb(t_final_s: float, record_every: int) -> float:
    code = (
        "import resource, stratotrack as st;"
        f"st.Simulator().run(t_final_s={t_final_s}, dt_s=1e-3, record_every={record_every});"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", help="write the figures to this JSON file")
    ap.add_argument("--quick", action="store_true", help="fewer repeats (for a smoke run)")
    args = ap.parse_args()
    rep = 2 if args.quick else 5
    dt = st.DEFAULT_DT_S
    fig = {"machine": machine(), "dt_s": dt}

    # numpy yardstick: 0.2 s = 200 steps.
    steps_np = 100 if args.quick else 200
    t_np = best_of(lambda: ny.simulate("A", t_final_s=steps_np * dt, dt_s=dt, record_every=steps_np), max(1, rep // 2))
    fig["numpy_us_per_step"] = t_np / steps_np * 1e6

    # Rust core: 100 s, timed inside Rust.
    sim = st.Simulator(st.paper_scenario("ii"))
    t_final = 20.0 if args.quick else 100.0
    t_rs = _core.time_run(sim._core, st.RK4(dt_s=dt).to_config(1000), t_final, rep)
    steps_rs = round(t_final / dt)
    fig["rust_us_per_step"] = t_rs / steps_rs * 1e6
    fig["speedup_vs_numpy"] = fig["numpy_us_per_step"] / fig["rust_us_per_step"]
    fig["real_time_factor"] = t_final / t_rs
    fig["simd_build"] = st._core.simd_build()
    if fig["simd_build"] == "avx2":
        # The same source compiled for the baseline x86-64 instruction set (bit-identical).
        st._core.set_baseline_only(True)
        try:
            t_base = _core.time_run(sim._core, st.RK4(dt_s=dt).to_config(1000), t_final, rep)
        finally:
            st._core.set_baseline_only(False)
        fig["rust_baseline_build_us_per_step"] = t_base / steps_rs * 1e6
        fig["speedup_vs_numpy_baseline_build"] = fig["numpy_us_per_step"] / fig["rust_baseline_build_us_per_step"]

    # PID acceleration loop.
    pid = st.Simulator(st.paper_scenario("pid", pid_mode="acceleration"))
    fig["rust_pid_us_per_step"] = _core.time_run(pid._core, st.RK4(dt_s=dt).to_config(1000), t_final, rep) / steps_rs * 1e6

    # Certainty-equivalence loop (20 states), Rust and yardstick.
    ce = st.Simulator(st.paper_scenario("ce"))
    fig["rust_ce_us_per_step"] = _core.time_run(ce._core, st.RK4(dt_s=dt).to_config(1000), t_final, rep) / steps_rs * 1e6
    steps_ce = 20 if args.quick else 50
    t_np_ce = best_of(lambda: ny.simulate_ce("tuned", t_final_s=steps_ce * dt, dt_s=dt, record_every=steps_ce),
                      max(1, rep // 2))
    fig["numpy_ce_us_per_step"] = t_np_ce / steps_ce * 1e6
    fig["ce_over_adaptive_rust"] = fig["rust_ce_us_per_step"] / fig["rust_us_per_step"]

    # Python call overhead on a 1 s run (record every step: the worst case for conversion).
    for every in (1, 100):
        t_core = _core.time_run(sim._core, st.RK4(dt_s=dt).to_config(every), 1.0, rep * 4)
        t_py = best_of(lambda: sim.run(t_final_s=1.0, dt_s=dt, record_every=every), rep * 4)
        fig[f"call_overhead_ratio_1s_record{every}"] = t_py / t_core
    fig["rust_1s_run_ms"] = _core.time_run(sim._core, st.RK4(dt_s=dt).to_config(100), 1.0, rep * 4) * 1e3

    # Batch scaling: the paper scenario repeated (controller model = plant, the wrench is applied
    # directly) and Monte-Carlo samples (plant mass, inertia and air density drawn around the
    # model's, so both N3 are evaluated in every stage). 1-thread and all-core batches
    # alternate, best of 3 each, so that a drift of the VM's speed hits both alike.
    horizon = 5.0 if args.quick else 20.0
    n_runs = 16 if args.quick else 32
    for label, scns in (("paper", [st.paper_scenario("ii")] * n_runs),
                        ("monte_carlo", st.monte_carlo(st.paper_scenario("ii"), n=n_runs, seed=0))):
        t1 = tn = float("inf")
        for _ in range(max(1, rep // 2) + 1):
            t1 = min(t1, best_of(lambda: st.run_batch(scns, t_final_s=horizon, record_every=1000, threads=1), 1))
            tn = min(tn, best_of(lambda: st.run_batch(scns, t_final_s=horizon, record_every=1000), 1))
        fig[f"batch_{label}_runs_per_s_1_thread"] = len(scns) / t1
        fig[f"batch_{label}_runs_per_s_all_cores"] = len(scns) / tn
        fig[f"batch_{label}_speedup"] = t1 / tn
    fig["batch_runs"] = n_runs
    fig["batch_horizon_s"] = horizon

    # Memory: a long run recording sparsely vs every step.
    long_t = 100.0 if args.quick else 1000.0
    fig["peak_rss_mb_sparse"] = peak_rss_mb(long_t, 1000)
    fig["peak_rss_mb_every_step"] = peak_rss_mb(long_t, 1)
    fig["long_run_s"] = long_t

    width = max(len(k) for k in fig)
    for k, v in fig.items():
        print(f"{k:<{width}}  {v:.4g}" if isinstance(v, float) else f"{k:<{width}}  {v}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(fig, f, indent=2)


if __name__ == "__main__":
    main()
