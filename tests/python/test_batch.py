"""Batch runs (issue 4): identical to single runs, per-run status, Monte-Carlo sampling,
argument checks, Ctrl-C."""

import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import stratotrack as st


def test_batch_equals_single_runs_bit_for_bit():
    scns = st.monte_carlo(st.paper_scenario("ii"), n=6, seed=3) + [st.paper_scenario("pid")]
    for threads in (1, 2, None):
        batch = st.run_batch(scns, t_final_s=3.0, record_every=100, threads=threads)
        assert len(batch) == len(scns)
        for scn, r in zip(scns, batch):
            single = st.Simulator(scn).run(t_final_s=3.0, record_every=100)
            assert r.success and r.scenario is scn
            for name in ("t", "x", "y", "z1", "z2", "theta_est", "u", "tau"):
                assert getattr(r, name).tobytes() == getattr(single, name).tobytes(), name


def test_failures_are_reported_per_run_not_dropped():
    good = st.paper_scenario("ii")
    bad = st.paper_scenario("pid", pid_mode="actuator")  # diverges at t ~ 0.3 s
    res = st.run_batch([good, bad, good], t_final_s=2.0, record_every=10)
    assert [r.success for r in res] == [True, False, True]
    failed = res[1]
    assert isinstance(failed.error, st.DivergenceError)
    assert failed.error.partial is failed and 0.1 < failed.error.t_s < 1.0
    assert "diverged" in failed.status
    assert failed.t[-1] < failed.error.t_s and np.isfinite(failed.x).all()
    assert res[0] == res[2]


def test_run_batch_memory_follows_the_record():
    res = st.run_batch([st.paper_scenario("ii")] * 2, t_final_s=10.0, record_every=5000)
    assert all(r.t.shape == (3,) for r in res)


def test_monte_carlo_sampling():
    base = st.paper_scenario("ii")
    a = st.monte_carlo(base, n=50, seed=7)
    b = st.monte_carlo(base, n=50, seed=7)
    assert a == b and len(a) == 50
    masses = np.array([s.plant.mass_kg for s in a])
    assert abs(masses.mean() / base.plant.mass_kg - 1) < 0.03
    assert 0.02 < masses.std() / base.plant.mass_kg < 0.08
    # The controller's model and the initial estimate stay nominal.
    assert all(s.model == base.plant and s.theta_hat0 == base.theta_hat0 for s in a)
    assert len({s.name for s in a}) == 50
    one = st.monte_carlo(base, n=20, seed=1, spread={"rho_kg_m3": 0.2})
    assert {s.plant.mass_kg for s in one} == {base.plant.mass_kg}
    assert len({s.plant.rho_kg_m3 for s in one}) == 20


@pytest.mark.parametrize(
    "kwargs, param",
    [
        ({"threads": 0}, "threads"),
        ({"threads": 2.5}, "threads"),
        ({"record_every": 0}, "record_every"),
        ({"dt_s": -1.0}, "dt_s"),
    ],
)
def test_bad_batch_arguments(kwargs, param):
    with pytest.raises(st.ConfigurationError, match=param):
        st.run_batch([st.paper_scenario("ii")], t_final_s=1.0, **kwargs)


def test_bad_monte_carlo_arguments():
    with pytest.raises(st.ConfigurationError, match="spread"):
        st.monte_carlo(st.paper_scenario("ii"), n=2, spread={"nonsense": 0.1})
    with pytest.raises(st.ConfigurationError, match="n ="):
        st.monte_carlo(st.paper_scenario("ii"), n=-1)
    with pytest.raises(st.ConfigurationError, match="scenarios"):
        st.run_batch(["not a scenario"], t_final_s=1.0)


def test_batch_progress_callback():
    seen = []
    st.run_batch([st.paper_scenario("ii")] * 4, t_final_s=1.0, record_every=100,
                 progress=lambda done, total: seen.append((done, total)))
    assert seen and seen[-1] == (4, 4) and all(t == 4 for _, t in seen)
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)


def test_ctrl_c_stops_a_long_batch_promptly(tmp_path):
    code = textwrap.dedent(
        """
        import sys, time, stratotrack as st
        print("ready", flush=True)
        try:
            st.run_batch([st.paper_scenario("ii")] * 4, t_final_s=1e5, record_every=10**6)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(3)
        """
    )
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "ready"
    time.sleep(1.0)
    t0 = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=30)
    assert p.returncode == 3 and "interrupted" in out
    assert time.monotonic() - t0 < 5.0
