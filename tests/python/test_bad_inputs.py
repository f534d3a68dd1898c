"""Bad inputs and faults, second round (issue 14): hangs, unbounded memory, Ctrl-C in worker
threads, silent garbage, late failures of from_npz, CLI output checks, argument errors of the
batch helpers, and summary() of a run that recorded only t = 0.

Tests that could hang on a faulty version run in a subprocess with a timeout.
"""

from __future__ import annotations

import dataclasses as dc
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
import zipfile

import numpy as np
import pytest

import stratotrack as st
from stratotrack import _core, cli
from stratotrack.run import args as _runargs
from stratotrack.run import batch

PAPER = st.paper_scenario("ii")


def _script(code: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=timeout)


# --------------------------------------------------------------------------- hangs
def test_monte_carlo_gives_up_on_a_spread_that_cannot_give_a_valid_plant():
    # g_m_s2 must be the same in the plant and the controller's model: every draw is invalid.
    r = _script("""
        import time, stratotrack as st
        t0 = time.perf_counter()
        try:
            st.monte_carlo(st.paper_scenario("ii"), n=5, seed=1, spread={"g_m_s2": 0.01})
        except st.ConfigurationError as e:
            print("ok", e.param, round(time.perf_counter() - t0, 3))
            print(e)
    """, timeout=60)
    assert r.stdout.startswith("ok spread"), (r.stdout, r.stderr)
    assert float(r.stdout.split()[2]) < 10.0
    msg = r.stdout.splitlines()[1]
    assert "100 draws in a row" in msg and "g_m_s2" in msg and "0 of 5" in msg, msg


def test_monte_carlo_rejection_bound_resets_on_a_valid_draw():
    # A wide spread makes some draws non-physical (negative mass): they are redrawn, not fatal.
    scns = st.monte_carlo(PAPER, n=30, seed=2, spread={"mass_kg": 0.6})
    assert len(scns) == 30 and all(s.plant.mass_kg > 0 for s in scns)


def test_monte_carlo_huge_n_is_refused_at_once():
    r = _script("""
        import stratotrack as st
        try:
            st.monte_carlo(st.paper_scenario("ii"), n=10**9)
        except st.ConfigurationError as e:
            print("ok", e.param)
            print(e)
    """, timeout=60)
    assert r.stdout.startswith("ok n"), (r.stdout, r.stderr)
    assert str(batch.MAX_MONTE_CARLO_N) in r.stdout and "held in memory" in r.stdout


@pytest.mark.parametrize("n", [batch.MAX_MONTE_CARLO_N + 1, -1, 2.0, True, np.bool_(True), "3", None])
def test_monte_carlo_n_must_be_a_bounded_integer(n):
    with pytest.raises(st.ConfigurationError) as info:
        st.monte_carlo(PAPER, n=n)
    assert info.value.param == "n"


def test_monte_carlo_at_the_bound_is_accepted_quickly():
    assert len(st.monte_carlo(PAPER, n=0)) == 0
    assert batch.MAX_MONTE_CARLO_N == 100_000


# --------------------------------------------------------------------------- memory
def test_batch_total_recording_is_capped_before_anything_runs():
    # 20 runs at just under the per-run cap of 1e7 samples: 2e8 samples (91 GB) in total.
    scns = [PAPER] * 20
    t0 = time.perf_counter()
    with pytest.raises(st.ConfigurationError) as info:
        st.run_batch(scns, t_final_s=9_999_999.0, dt_s=1.0, record_every=1)
    assert time.perf_counter() - t0 < 5.0
    e = info.value
    assert e.param == "record_every"
    msg = str(e)
    assert "20 runs x 10000000 samples = 200000000 samples" in msg and "648 B" in msg, msg
    assert "130 GB" in msg and str(_runargs.MAX_BATCH_SAMPLES) in msg, msg


def test_batch_and_run_are_checked_against_available_memory(monkeypatch):
    monkeypatch.setattr(_runargs, "available_memory_bytes", lambda: 1_000_000_000)
    # 3 runs x 1e6 + 1 samples x 648 B = 1.94 GB > 1 GB available
    with pytest.raises(st.ConfigurationError) as info:
        st.run_batch([PAPER] * 3, t_final_s=1000.0, dt_s=1e-3, record_every=1)
    msg = str(info.value)
    assert info.value.param == "record_every"
    assert "3 runs x 1000001 samples" in msg and "1.94 GB" in msg and "available now (1 GB)" in msg, msg
    with pytest.raises(st.ConfigurationError, match=r"2000001 samples x 648 B = 1.3 GB, more than the memory available now \(0.5 GB\)"):
        monkeypatch.setattr(_runargs, "available_memory_bytes", lambda: 500_000_000)
        st.Simulator(PAPER).run(t_final_s=2000.0, dt_s=1e-3, record_every=1)
    # small runs are unaffected
    assert st.run_batch([PAPER] * 2, t_final_s=0.01, record_every=1)[0].success


def test_available_memory_is_read():
    avail = _runargs.available_memory_bytes()
    assert avail is None or 0 < avail < 2**50


# --------------------------------------------------------------------------- Ctrl-C / cancellation
_THREAD_SCRIPT = """
import sys, time, threading, concurrent.futures as cf
import stratotrack as st
sim = st.Simulator(st.paper_scenario("ii"))
mode = sys.argv[1]
print("ready", flush=True)
if mode == "executor-with":
    with cf.ThreadPoolExecutor(2) as ex:
        ex.submit(sim.run, 1e5, 1e-3, 1000).result()
elif mode == "executor-queued":
    ex = cf.ThreadPoolExecutor(1)
    futs = [ex.submit(sim.run, 1e5, 1e-3, 1000) for _ in range(3)]
    futs[0].result()
elif mode == "after-signal-signal":
    # Python's handler put back (asyncio.run does so on exit): the next run chains again
    import asyncio, signal
    asyncio.run(asyncio.sleep(0))
    signal.signal(signal.SIGINT, signal.default_int_handler)
    with cf.ThreadPoolExecutor(2) as ex:
        ex.submit(sim.run, 1e5, 1e-3, 1000).result()
elif mode == "thread":
    t = threading.Thread(target=sim.run, args=(1e5, 1e-3, 1000))
    t.start()
    t.join()
elif mode == "batch-thread":
    ex = cf.ThreadPoolExecutor(1)
    fut = ex.submit(st.run_batch, [st.paper_scenario("ii")] * 3, 1e4, 1e-3, 1000, 2)
    try:
        fut.result()
    except KeyboardInterrupt:
        e = fut.exception(timeout=5)
        print("worker", type(e).__name__, len(e.partial), all(not r.success for r in e.partial), flush=True)
        raise
"""


@pytest.mark.parametrize("mode", ["executor-with", "executor-queued", "after-signal-signal", "thread", "batch-thread"])
def test_ctrl_c_stops_runs_in_worker_threads(mode, tmp_path):
    path = tmp_path / "threads.py"
    path.write_text(_THREAD_SCRIPT)
    proc = subprocess.Popen([sys.executable, str(path), mode], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(1.0)
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=30)
        latency = time.perf_counter() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode != 0 and "KeyboardInterrupt" in err, (out, err)
    assert latency < 3.0, latency
    if mode == "batch-thread":
        assert out.strip() == "worker KeyboardInterrupt 3 True", (out, err)


def _cancelled_in_a_thread(work) -> KeyboardInterrupt:
    """Run ``work`` in a thread, call ``cancel_runs()`` from this one after 0.5 s; the
    ``KeyboardInterrupt`` the thread got."""
    box = {}

    def target():
        try:
            work()
        except KeyboardInterrupt as e:
            box["e"] = e

    t = threading.Thread(target=target)
    t.start()
    time.sleep(0.5)
    _core.cancel_runs()
    t.join(timeout=20)
    assert not t.is_alive()
    return box["e"]


@pytest.mark.parametrize("integrator", [None, st.Adaptive(rtol=1e-12)], ids=["rk4", "adaptive"])
def test_cancel_runs_stops_a_run_in_another_thread(integrator):
    sim = st.Simulator(PAPER)
    e = _cancelled_in_a_thread(lambda: sim.run(1e5, 1e-3, 1000, integrator=integrator))
    assert "interrupted at t =" in str(e) and 0 < e.t_s < 1e5
    assert e.partial.n >= 1 and e.partial.t[-1] <= e.t_s
    # later runs are not affected
    assert sim.run(0.1, 1e-3, 10, integrator=integrator).success


def test_cancel_runs_stops_an_adaptive_batch_and_keeps_partial_results():
    scns = [dc.replace(PAPER, name=f"run{i}") for i in range(4)]
    e = _cancelled_in_a_thread(lambda: st.run_batch(scns, t_final_s=1e5, record_every=1000, threads=1,
                                                    integrator=st.Adaptive(rtol=1e-12)))
    assert "0 of 4 runs had finished" in str(e)
    assert [r.scenario for r in e.partial] == scns
    for r in e.partial:
        assert not r.success and isinstance(r.error, KeyboardInterrupt) and "interrupted" in r.status


def test_normal_exit_waits_for_runs_in_threads():
    # Without a Ctrl-C the interpreter waits for a non-daemon thread's run, as Python does.
    r = _script("""
        import threading, stratotrack as st
        out = {}
        def work():
            out["n"] = st.Simulator(st.paper_scenario("ii")).run(2.0, 1e-3, 100).n
            print("finished", out["n"], flush=True)
        threading.Thread(target=work).start()
    """)
    assert r.returncode == 0 and r.stdout.strip() == "finished 21", (r.stdout, r.stderr)


def test_batch_stopped_by_the_callback_keeps_finished_results():
    scns = [dc.replace(PAPER, name=f"run{i}") for i in range(6)]

    def cb(done, total):
        if done >= 2:
            raise RuntimeError("enough")

    with pytest.raises(RuntimeError, match="enough") as info:
        st.run_batch(scns, t_final_s=200.0, record_every=1000, threads=1, progress=cb)
    partial = info.value.partial
    assert [r.scenario for r in partial] == scns
    done = [r for r in partial if r.success]
    assert 2 <= len(done) < 6
    single = st.Simulator(PAPER).run(200.0, record_every=1000)
    for r in done:
        assert r.n == single.n and r.x.tobytes() == single.x.tobytes()
    for r in partial:
        if not r.success:
            assert isinstance(r.error, KeyboardInterrupt) and "interrupted" in r.status
            assert r.n == 0 or r.t[-1] < 200.0


def test_ctrl_c_during_a_batch_keeps_finished_results():
    script = """
        import sys, stratotrack as st
        scns = [st.paper_scenario("ii")] * 8
        def cb(done, total):
            if done >= 2 and not getattr(cb, "sent", False):
                import os, signal
                cb.sent = True
                os.kill(os.getpid(), signal.SIGINT)
        try:
            st.run_batch(scns, t_final_s=200.0, record_every=1000, threads=1, progress=cb)
        except KeyboardInterrupt as e:
            ok = [r.success for r in e.partial]
            print("interrupted", len(e.partial), sum(ok), str(e))
    """
    r = _script(script, timeout=120)
    words = r.stdout.split()
    assert words[:2] == ["interrupted", "8"], (r.stdout, r.stderr)
    assert 2 <= int(words[2]) < 8
    assert f"{words[2]} of 8 runs had finished" in r.stdout


# --------------------------------------------------------------------------- silent garbage
GARBAGE = [
    ("set-vector", lambda: st.InitialState(zeta_m={-300.0, 0.0, -19800.0}), "initial.zeta_m", "no order"),
    ("frozenset-vector", lambda: st.Helix(center_m=frozenset({0.0, 1.0, -2e4})), "trajectory.center_m", "no order"),
    ("dict-vector", lambda: st.Line(start_m={0: 0.0, 1: 0.0, 2: -2e4}), "trajectory.start_m", "no order"),
    ("numpy-bool", lambda: st.AirshipParams(mass_kg=np.bool_(True)), "plant.mass_kg", "real number"),
    ("numpy-bool-entry", lambda: st.AirshipParams(k=(np.bool_(True), 0.8, 0.5)), "plant.k[0]", "real number"),
    ("numpy-complex", lambda: st.AdaptiveGains(k_p=np.complex128(1 + 5j)), "controller.k_p", "real number"),
    ("numpy-complex-real", lambda: st.AdaptiveGains(k_p=np.complex64(3)), "controller.k_p", "real number"),
    ("numpy-complex-array", lambda: st.AdaptiveGains(k_p=np.array(3 + 0j)), "controller.k_p", "real number"),
    ("python-complex", lambda: st.AdaptiveGains(k_p=1 + 5j), "controller.k_p", "real number"),
    ("numpy-str", lambda: st.AdaptiveGains(k_p=np.str_("3")), "controller.k_p", "real number"),
    ("pid-mode-list", lambda: st.PidGains(mode=["force"]), "controller.mode", "must be one of"),
]


@pytest.mark.parametrize("case", GARBAGE, ids=[c[0] for c in GARBAGE])
def test_garbage_is_refused(case):
    _, build, param, text = case
    with pytest.raises(st.ConfigurationError) as info:
        build()
    assert info.value.param == param and text in str(info.value), str(info.value)


def test_ordered_inputs_still_accepted():
    a = st.InitialState(zeta_m=np.array([-300.0, 0.0, -19800.0]))
    b = st.InitialState(zeta_m=[np.float32(-300.0), np.int64(0), -19800])
    c = st.InitialState(zeta_m=(x for x in (-300.0, 0.0, -19800.0)))
    assert a == b == c == st.InitialState()


@pytest.mark.parametrize("bad", [True, np.bool_(True), 1j, np.complex128(0.1), "0.1", None, -0.1, float("nan")])
def test_monte_carlo_spread_values_are_checked(bad):
    with pytest.raises(st.ConfigurationError) as info:
        st.monte_carlo(PAPER, n=2, seed=1, spread={"mass_kg": bad})
    assert info.value.param == "spread['mass_kg']"


def test_monte_carlo_spread_accepts_numpy_reals():
    a = st.monte_carlo(PAPER, n=3, seed=1, spread={"mass_kg": np.float32(0.05)})
    b = st.monte_carlo(PAPER, n=3, seed=1, spread={"mass_kg": float(np.float32(0.05))})
    assert a == b


# --------------------------------------------------------------------------- batch helper arguments
BATCH_ARGS = [
    ("mc-base", lambda: st.monte_carlo("A", n=2), "base"),
    ("mc-base-gains", lambda: st.monte_carlo(st.AdaptiveGains(), n=2), "base"),
    ("mc-seed-str", lambda: st.monte_carlo(PAPER, n=2, seed="abc"), "seed"),
    ("mc-seed-float", lambda: st.monte_carlo(PAPER, n=2, seed=1.5), "seed"),
    ("mc-seed-negative", lambda: st.monte_carlo(PAPER, n=2, seed=-1), "seed"),
    ("mc-seed-bool", lambda: st.monte_carlo(PAPER, n=2, seed=True), "seed"),
    ("mc-spread-list", lambda: st.monte_carlo(PAPER, n=2, spread=[("mass_kg", 0.1)]), "spread"),
    ("mc-spread-key", lambda: st.monte_carlo(PAPER, n=2, spread={"mass": 0.1}), "spread"),
    ("mc-spread-vector", lambda: st.monte_carlo(PAPER, n=2, spread={"k": 0.1}), "spread"),
    ("rb-one-scenario", lambda: st.run_batch(PAPER, t_final_s=0.1), "scenarios"),
    ("rb-not-iterable", lambda: st.run_batch(3, t_final_s=0.1), "scenarios"),
    ("rb-string", lambda: st.run_batch("A", t_final_s=0.1), "scenarios"),
    ("rb-bad-item", lambda: st.run_batch([PAPER, "A"], t_final_s=0.1), "scenarios[1]"),
    ("rb-threads-zero", lambda: st.run_batch([PAPER], t_final_s=0.1, threads=0), "threads"),
    ("rb-threads-huge", lambda: st.run_batch([PAPER], t_final_s=0.1, threads=10**30), "threads"),
    ("rb-threads-2000", lambda: st.run_batch([PAPER], t_final_s=0.1, threads=2000), "threads"),
    ("rb-threads-float", lambda: st.run_batch([PAPER], t_final_s=0.1, threads=2.0), "threads"),
    ("rb-threads-bool", lambda: st.run_batch([PAPER], t_final_s=0.1, threads=True), "threads"),
    ("rb-progress", lambda: st.run_batch([PAPER], t_final_s=0.1, progress=3), "progress"),
    ("rb-record", lambda: st.run_batch([PAPER], t_final_s=0.1, record_every=0), "record_every"),
]


@pytest.mark.parametrize("case", BATCH_ARGS, ids=[c[0] for c in BATCH_ARGS])
def test_batch_helper_argument_errors_name_the_argument(case):
    _, call, param = case
    with pytest.raises(st.ConfigurationError) as info:
        call()
    assert info.value.param == param, str(info.value)
    assert param in str(info.value)


def test_batch_accepts_any_iterable_of_scenarios():
    res = st.run_batch((s for s in [PAPER, PAPER]), t_final_s=0.01, record_every=1, threads=np.int64(1))
    assert len(res) == 2 and res[0] == res[1]


# --------------------------------------------------------------------------- from_npz
@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    res = st.Simulator(PAPER).run(0.5, record_every=50)
    path = tmp_path_factory.mktemp("npz") / "run.npz"
    res.to_npz(path)
    return res, path


def _rewrite(src, dst, **changes):
    with np.load(src) as f:
        data = {k: f[k] for k in f.files}
    for k, v in changes.items():
        if v is None:
            del data[k]
        else:
            data[k] = v
    np.savez(dst, **data)


def test_from_npz_round_trip_without_a_made_up_scenario(saved):
    res, path = saved
    back = st.SimulationResult.from_npz(path)
    assert back == res
    assert back.scenario is None and back.name == "ii-A" and back.t_final_s == 0.5
    with pytest.raises(ValueError, match="scenario"):
        _ = back.theta_true
    withs = st.SimulationResult.from_npz(path, scenario=PAPER)
    assert withs.scenario is PAPER and np.array_equal(withs.theta_true, res.theta_true)
    assert back.summary()["scenario"] == "ii-A"


@pytest.mark.parametrize("change, text", [
    ({"x": np.zeros((3, 6))}, "array 'x' has shape (3, 6), expected (11, 6)"),
    ({"theta_est": np.zeros((11, 6))}, "array 'theta_est' has shape (11, 6), expected (11, 8)"),
    ({"t": np.zeros(11)}, "array 't' must start at 0 and increase"),
    ({"u": None}, "array 'u' is missing"),
    ({"tau": np.array(["a"] * 11)}, "array 'tau' has dtype <U1"),
    ({"z1": np.full((11, 6), np.nan)}, "array 'z1' holds NaN"),
    ({"dt_s": np.array([1.0, 2.0])}, "entry 'dt_s' must be a scalar"),
    ({"record_every": None}, "entry 'record_every' is missing"),
])
def test_from_npz_validates_on_load(saved, tmp_path, change, text):
    _, path = saved
    bad = tmp_path / "bad.npz"
    _rewrite(path, bad, **change)
    with pytest.raises(st.ConfigurationError) as info:
        st.SimulationResult.from_npz(bad)
    msg = str(info.value)
    assert info.value.param == "path" and str(bad) in msg and text in msg, msg


def test_from_npz_truncated_corrupted_foreign(saved, tmp_path):
    _, path = saved
    data = path.read_bytes()
    cases = {
        "truncated.npz": data[: len(data) // 2],
        "empty.npz": b"",
        "garbage.npz": b"\x00not a zip file at all" * 10,
        "text.npz": b"t,x\n0,1\n",
    }
    for name, content in cases.items():
        p = tmp_path / name
        p.write_bytes(content)
        with pytest.raises(st.ConfigurationError) as info:
            st.SimulationResult.from_npz(p)
        assert str(p) in str(info.value) and info.value.param == "path", (name, str(info.value))
    # a zip whose member is corrupted (CRC error on read)
    p = tmp_path / "crc.npz"
    raw = bytearray(data)
    with zipfile.ZipFile(path) as z:
        info0 = z.getinfo("x.npy")
    off = info0.header_offset + 30 + len(info0.filename) + 100
    raw[off] ^= 0xFF
    p.write_bytes(bytes(raw))
    with pytest.raises(st.ConfigurationError, match="crc.npz"):
        st.SimulationResult.from_npz(p)
    # a foreign npz and a plain .npy
    foreign = tmp_path / "foreign.npz"
    np.savez(foreign, a=np.arange(3))
    with pytest.raises(st.ConfigurationError, match="array 't' is missing"):
        st.SimulationResult.from_npz(foreign)
    npy = tmp_path / "one.npy"
    np.save(npy, np.arange(3))
    with pytest.raises(st.ConfigurationError, match="single array"):
        st.SimulationResult.from_npz(npy)
    with pytest.raises(FileNotFoundError):
        st.SimulationResult.from_npz(tmp_path / "missing.npz")
    with pytest.raises(st.ConfigurationError, match="scenario"):
        st.SimulationResult.from_npz(path, scenario="A")


# --------------------------------------------------------------------------- CLI
def _cli(argv, capsys):
    rc = cli.main(argv)
    err = capsys.readouterr().err.strip()
    return rc, err


def test_cli_out_is_checked_before_simulating(tmp_path, capsys, monkeypatch):
    from stratotrack.experiments import paper

    def no_run(*a, **k):  # pragma: no cover - reached only on a faulty version
        raise AssertionError("simulated before checking --out")

    monkeypatch.setattr(paper, "reproduce", no_run)
    a_file = tmp_path / "file.txt"
    a_file.write_text("x")
    cases = [
        (str(a_file), "is a file, not a directory"),
        (str(a_file / "below"), "cannot create the directory"),
        ("", "must name a directory"),
        ("   ", "must name a directory"),
        ("/proc/stratotrack-cannot-be-here", "cannot create the directory"),
    ]
    if os.geteuid() != 0:  # root may write in a read-only directory
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        cases.append((str(ro), "cannot write"))
    for out, text in cases:
        rc, err = _cli(["paper", "--out", out, "--t-final", "1", "-q"], capsys)
        assert rc == 2, (out, err)
        assert len(err.splitlines()) == 1 and text in err and "--out" in err, (out, err)


@pytest.mark.parametrize("argv, text", [
    (["--record-dt", "1e97"], "invalid --record-dt 1e+97 (gives record_every = --record-dt / --dt = 1e+100 steps)"),
    (["--record-dt", "5"], "invalid --record-dt 5: longer than --t-final 1"),
    (["--t-final", "1.0005"], "invalid --t-final 1.0005"),
    (["--t-final", "inf"], "invalid --t-final inf"),
    (["--dt", "1e-6", "--t-final", "1e9", "--record-dt", "1"], "invalid --dt 1e-06: t_final_s / dt_s = 1.000000e+15 steps exceeds"),
])
def test_cli_derived_errors_name_the_option(tmp_path, capsys, argv, text):
    args = ["paper", "--out", str(tmp_path / "o"), "--no-figures", "-q", "--t-final", "1"] + argv
    rc, err = _cli(args, capsys)
    assert rc == 2 and len(err.splitlines()) == 1 and text in err, err
    assert not (tmp_path / "o").exists()  # nothing written before the options were checked


@pytest.mark.parametrize("jobs", ["0", "-2", "x"])
def test_cli_jobs_must_be_positive(tmp_path, capsys, jobs):
    with pytest.raises(SystemExit) as info:
        cli.main(["paper", "--out", str(tmp_path), "--jobs", jobs])
    assert info.value.code == 2
    assert "--jobs" in capsys.readouterr().err


# --------------------------------------------------------------------------- summary at t = 0 only
def test_summary_of_a_run_that_recorded_only_t0():
    # a run that stops before its first sample after t = 0 has only t = 0 (a run that goes to
    # the end records its final state whatever record_every, issue 23)
    tight = dc.replace(PAPER, limits=st.Limits(max_pitch_rad=0.01))
    with pytest.raises(st.SingularityError) as info:
        st.Simulator(tight).run(2.0, 1e-3, record_every=2000)
    res = info.value.partial
    assert res.n == 1 and res.t[-1] == 0.0
    s = res.summary()
    assert s["t_end_s"] == 0.0 and s["t_final_s"] == 2.0
    assert np.isnan(s["final_position_error_m"]) and np.isnan(s["final_attitude_error_rad"])
    assert "only the t = 0 sample" in s["note"] and "record_every = 2000" in s["note"]
    # the same run recorded normally presents its final state
    full = st.Simulator(PAPER).run(1.0, 1e-3, record_every=100).summary()
    assert "note" not in full and full["t_end_s"] == 1.0
    assert full["final_position_error_m"] > 0
    # a zero-length run's only sample is its final state
    assert "note" not in st.Simulator(PAPER).run(0.0).summary()
    # a record_every over the steps records t = 0 and the final state (issue 23)
    (res,) = st.run_batch([PAPER], 1.0, record_every=5000)
    assert res.success and list(res.t) == [0.0, 1.0] and "note" not in res.summary()


# --------------------------------------------------------------------------- pandas message
def test_missing_pandas_says_which_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # "import pandas" now raises ImportError
    res = st.Simulator(PAPER).run(0.01, record_every=1)
    with pytest.raises(ImportError) as info:
        res.to_dataframe()
    msg = str(info.value)
    assert "\n" not in msg and msg == 'to_dataframe() needs pandas, which is not installed: pip install "stratotrack[pandas]"'
