"""Reproducibility (issue 5): the same inputs give bit-identical arrays across repeated runs,
simulator instances, threads and processes; scenarios, results and exceptions pickle; results
round-trip exactly through ``to_dataframe()``, CSV and NPZ."""

from __future__ import annotations

import dataclasses as dc
import pickle
import subprocess
import sys
import textwrap
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pandas as pd
import pytest

import stratotrack as st
from stratotrack.results.result import ARRAY_NAMES

T_FINAL, DT, EVERY = 5.0, 1e-3, 50


def scenarios():
    a = st.paper_scenario("ii")
    return {
        "A": a,
        "B": st.paper_scenario("ii", gains="B"),
        "pid-acceleration": st.paper_scenario("pid"),
        "pid-force": st.paper_scenario("pid", "force"),
        "munk-mismatched": dc.replace(a, munk=True, model=dc.replace(a.plant, rho_kg_m3=0.08, c_x=(600.0, 700.0))),
        "line": dc.replace(a, trajectory=st.Line(velocity_m_s=(4.0, 3.0, -0.5)), attitude_mode="level",
                           initial=st.InitialState(zeta_m=(-20.0, 10.0, -19990.0))),
    }


def run(scn, t_final=T_FINAL):
    return st.Simulator(scn).run(t_final_s=t_final, dt_s=DT, record_every=EVERY)


def same_bits(a: st.SimulationResult, b: st.SimulationResult) -> None:
    for name in ARRAY_NAMES:
        x, y = getattr(a, name), getattr(b, name)
        assert x.shape == y.shape and x.dtype == y.dtype, name
        assert x.tobytes() == y.tobytes(), f"{name} differs"


@pytest.fixture(scope="module")
def serial():
    return {k: run(s) for k, s in scenarios().items()}


def test_repeated_runs_are_bit_identical(serial):
    for key, scn in scenarios().items():
        sim = st.Simulator(scn)
        first = sim.run(T_FINAL, DT, EVERY)
        same_bits(first, sim.run(T_FINAL, DT, EVERY))  # same simulator twice
        same_bits(first, serial[key])  # a fresh simulator
        assert first == serial[key]


def test_instruction_set_builds_are_bit_identical(serial):
    """The AVX2 and the baseline build of the step loop (chosen at run time) agree bit for bit,
    through the Python API, on every scenario (munk, mismatched model, PID modes, a line)."""
    from stratotrack import _core

    assert _core.simd_build() in ("avx2", "baseline")
    _core.set_baseline_only(True)
    try:
        assert _core.simd_build() == "baseline"
        baseline = {k: run(s) for k, s in scenarios().items()}
        batch = st.run_batch(list(scenarios().values()), t_final_s=T_FINAL, dt_s=DT, record_every=EVERY)
    finally:
        _core.set_baseline_only(False)
    for (key, res), b in zip(baseline.items(), batch):
        same_bits(res, serial[key])
        same_bits(b, serial[key])


def test_recording_cadence_does_not_change_the_trajectory(serial):
    dense = st.Simulator(scenarios()["A"]).run(T_FINAL, DT, 1)
    sparse = serial["A"]
    for name in ARRAY_NAMES:
        assert getattr(dense, name)[::EVERY].tobytes() == getattr(sparse, name).tobytes(), name


def test_threads_match_serial_bit_for_bit(serial):
    items = list(scenarios().items()) * 2  # 12 runs on 4 threads, two of each at once
    with ThreadPoolExecutor(max_workers=4) as pool:
        results = list(pool.map(lambda kv: (kv[0], run(kv[1])), items))
    for key, res in results:
        same_bits(res, serial[key])


def test_one_simulator_shared_by_threads():
    sim = st.Simulator(st.paper_scenario("ii"))
    ref = sim.run(T_FINAL, DT, EVERY)
    with ThreadPoolExecutor(max_workers=4) as pool:
        for res in pool.map(lambda _: sim.run(T_FINAL, DT, EVERY), range(8)):
            same_bits(res, ref)


def test_failures_are_reproducible_across_threads():
    scn = dc.replace(st.paper_scenario("ii"), limits=st.Limits(min_airspeed_m_s=4.99))

    def fail(_):
        with pytest.raises(st.SingularityError) as info:
            st.Simulator(scn).run(10.0, DT, 10)
        return info.value

    with ThreadPoolExecutor(max_workers=4) as pool:
        errs = list(pool.map(fail, range(4)))
    for e in errs[1:]:
        assert (e.t_s, e.value, str(e)) == (errs[0].t_s, errs[0].value, str(errs[0]))
        same_bits(e.partial, errs[0].partial)


_CHILD = textwrap.dedent(
    """
    import sys, numpy as np, stratotrack as st
    key, path = sys.argv[1], sys.argv[2]
    scn = st.paper_scenario("pid") if key == "pid" else st.paper_scenario(key)
    res = st.Simulator(scn).run(t_final_s={t}, dt_s={dt}, record_every={every})
    np.save(path, np.concatenate([getattr(res, n).ravel() for n in {names!r}]))
    """
).format(t=T_FINAL, dt=DT, every=EVERY, names=ARRAY_NAMES)


@pytest.mark.parametrize("key", ["A", "pid"])
def test_processes_give_identical_bytes(tmp_path, serial, key):
    paths = [tmp_path / f"{key}-{i}.npy" for i in range(2)]
    procs = [subprocess.Popen([sys.executable, "-c", _CHILD, key, str(p)]) for p in paths]
    for p in procs:
        assert p.wait(timeout=120) == 0
    a, b = (p.read_bytes() for p in paths)
    assert a == b
    here = serial["A" if key == "A" else "pid-acceleration"]
    mine = np.concatenate([getattr(here, n).ravel() for n in ARRAY_NAMES])
    assert np.load(paths[0]).tobytes() == mine.tobytes()


def test_scenarios_pickle():
    for scn in scenarios().values():
        back = pickle.loads(pickle.dumps(scn))
        assert back == scn and back.to_config() == scn.to_config()
        same_bits(run(back, 1.0), run(scn, 1.0))


def test_results_pickle(serial):
    for res in serial.values():
        back = pickle.loads(pickle.dumps(res))
        same_bits(back, res)
        assert back == res and back.scenario == res.scenario and back.status == res.status
        assert back.dt_s == res.dt_s and back.record_every == res.record_every


def test_dataframe_round_trip(serial):
    for res in serial.values():
        cols = res.columns()
        df = res.to_dataframe()
        assert df.index.name == "t" and df.index.to_numpy().tobytes() == res.t.tobytes()
        assert list(df.columns) == [c for c in cols if c != "t"]
        for c in df.columns:
            assert df[c].to_numpy().tobytes() == np.ascontiguousarray(cols[c]).tobytes(), c
        # Column groups give back the arrays.
        for name in ("x", "z1", "theta_est", "u", "tau"):
            block = df[[c for c in df.columns if c.startswith(name + ".")]].to_numpy()
            assert block.tobytes() == np.ascontiguousarray(getattr(res, name)).tobytes()


def test_csv_round_trip_is_exact(tmp_path, serial):
    for key, res in serial.items():
        path = tmp_path / f"{key}.csv"
        res.to_csv(path)
        cols = res.columns()
        header = path.read_text().splitlines()[0].split(",")
        assert header == list(cols)
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        want = np.column_stack(list(cols.values()))
        assert data.tobytes() == want.tobytes()
        # pandas >= 3 parses floats round-trip by default (and deprecates the option).
        kw = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
        df = pd.read_csv(path, **kw)
        assert df.to_numpy().tobytes() == want.tobytes()


def test_npz_round_trip_is_exact(tmp_path, serial):
    for key, res in serial.items():
        path = tmp_path / f"{key}.npz"
        res.to_npz(path)
        back = st.SimulationResult.from_npz(path, scenario=res.scenario)
        same_bits(back, res)
        assert back == res and back.status == res.status


def test_partial_result_round_trips(tmp_path):
    scn = dc.replace(st.paper_scenario("ii"), limits=st.Limits(min_airspeed_m_s=4.99))
    with pytest.raises(st.SingularityError) as info:
        st.Simulator(scn).run(10.0, DT, 10)
    p = info.value.partial
    p.to_npz(tmp_path / "p.npz")
    back = st.SimulationResult.from_npz(tmp_path / "p.npz", scenario=scn)
    assert back == p and back.status == p.status and not back.success
    e2 = pickle.loads(pickle.dumps(info.value))
    same_bits(e2.partial, p)
