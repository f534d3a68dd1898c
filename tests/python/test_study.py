"""Sweeps and studies run here: path validation, grid layout, metrics (known answers),
per-run status of bad runs, determinism across chunkings, datasets on disk, the CLI."""

from __future__ import annotations

import dataclasses
import json
import math
import types

import numpy as np
import pytest

import stratotrack as st
from stratotrack.study import metrics as mt
from stratotrack.study.io import open_dataset, write_dataset

xr = pytest.importorskip("xarray")

T = 3.0


def _bad_sweep():
    """PID in three output modes x two divergence limits: 'actuator' diverges at ~0.3 s, a
    400 m position limit is already broken at t = 0 (an invalid configuration)."""
    return st.sweep(st.paper_scenario("pid"), {"controller.mode": ["acceleration", "actuator", "force"],
                                                "limits.max_position_error_m": [1e6, 400.0]})


def test_sweep_paths_and_types_are_validated():
    base = st.paper_scenario("ii")
    cases = [
        ({"controller.k_q": [1.0]}, "controller.k_q", "no field 'k_q'"),
        ({"plant.mass": [1.0]}, "plant.mass", "mass_kg"),
        ({"plant.mass_kg.x": [1.0]}, "plant.mass_kg.x", "not a configuration table"),
        ({"plant.k[3]": [1.0]}, "plant.k[3]", "3 entries"),
        ({"model.mass_kg": [1.0]}, "model.mass_kg", "None in the base"),
        ({"plant.k": [(1.0, 2.0, 3.0)]}, "sweep['plant.k'][0]", "only scalar"),
        ({"controller.k_p": [1.0, "2"]}, "sweep['controller.k_p'][1]", "real number"),
        ({"munk": [1]}, "sweep['munk'][0]", "true or false"),
        ({"controller.k_p": []}, "sweep['controller.k_p']", "empty"),
        ({"controller.k_p": [1.0, 1]}, "sweep['controller.k_p']", "repeated"),
        ({"controller..k_p": [1.0]}, "controller..k_p", "not a field name"),
        ({"controller.k_p\n": [1.0]}, "controller.k_p\n", "not a field name"),
    ]
    for axes, param, text in cases:
        with pytest.raises(st.ConfigurationError) as e:
            st.sweep(base, axes)
        assert e.value.param == param, axes
        assert text in str(e.value), (axes, str(e.value))


def test_sweep_grid_is_c_ordered_and_sets_every_path():
    plan = st.sweep(st.paper_scenario("ii"), {"controller.k_p": [1, 2.0], "plant.k[2]": [0.5, 0.6, 0.7],
                                             "attitude_mode": ["frenet"]})
    assert plan.shape == (2, 3, 1) and len(plan) == 6
    got = [(s.controller.k_p, s.plant.k, s.attitude_mode) for s in plan.scenarios]
    assert got == [(kp, (0.17, 0.83, k2), "frenet") for kp in (1.0, 2.0) for k2 in (0.5, 0.6, 0.7)]
    assert all(isinstance(s.controller.k_p, float) for s in plan.scenarios)
    assert plan.scenarios[0].plant.mass_kg == st.paper_scenario("ii").plant.mass_kg


class _Fake:
    """A result with chosen arrays (known-answer metric tests)."""

    def __init__(self, t, z1, u, status="ok", error=None, **extra):
        self.t, self.z1, self.u, self.status, self.error = t, z1, u, status, error
        self.wall_time_s = 0.5
        self.__dict__.update(extra)

    @property
    def actuators(self):
        from stratotrack import _core

        return _core.actuators(np.ascontiguousarray(self.u))

    energy = st.SimulationResult.energy


def test_metrics_known_answers():
    t = np.linspace(0.0, 10.0, 101)
    z1 = np.zeros((101, 6))
    z1[:, 3] = 3.0 * np.exp(-t)          # position error 5 exp(-t)
    z1[:, 4] = 4.0 * np.exp(-t)
    z1[:, 1] = np.where(t < 2.0, 0.5, 0.001)  # attitude error: inside 0.01 rad from t = 2
    u = np.zeros((101, 6))
    u[:, 0] = 2.0                        # |u|^2 = 4
    u[50, 1] = -7.0
    row = mt.extract(_Fake(t, z1, u), mt.MetricSettings(position_band_m=1.0, energy_t_s=10.0))
    assert row["status"] == "ok" and row["message"] == "" and math.isnan(row["failure_time_s"])
    assert row["final_position_error_m"] == pytest.approx(5 * math.exp(-10), rel=1e-12)
    # first sample with 5 exp(-t) <= 1 is t = 1.7 (ln 5 = 1.609)
    assert row["band_entry_position_s"] == pytest.approx(1.7, abs=1e-12)
    assert row["band_entry_attitude_s"] == pytest.approx(2.0, abs=1e-12)
    assert row["band_entry_time_s"] == pytest.approx(2.0, abs=1e-12)
    e2 = 25 * np.exp(-2 * t)
    rms = math.sqrt(np.sum(0.5 * (e2[1:] + e2[:-1]) * np.diff(t)) / 10.0)
    assert row["rms_position_error_m"] == pytest.approx(rms, rel=1e-14)
    # the integral 12.5 (1 - e^-20) / 10, to the trapezoid error h^2 f"/12 (relative 3.3e-3 / 2 on the root)
    assert rms == pytest.approx(math.sqrt(12.5 * (1 - math.exp(-20)) / 10), rel=2e-3)
    assert row["energy_u"] == pytest.approx(4.0 * 10.0 + 49.0 * 0.1, rel=1e-12)  # trapezoid of the spike
    assert row["peak_u"] == pytest.approx(math.hypot(2.0, 7.0), rel=1e-15)
    assert "position_limited_fraction" not in row  # no such result field here


def test_a_result_field_that_exists_adds_its_metric():
    t = np.linspace(0.0, 1.0, 5)
    fake = _Fake(t, np.zeros((5, 6)), np.ones((5, 6)), steps=1000,
                 position_limited_steps=np.array([400, 0, 0, 0, 0, 1000]), rate_limited_steps=[1, 2, 3, 4, 5, 6])
    row = mt.extract(fake, mt.MetricSettings())
    np.testing.assert_array_equal(row["position_limited_fraction"], [0.4, 0, 0, 0, 0, 1.0])
    np.testing.assert_array_equal(row["rate_limited_fraction"], np.arange(1, 7) / 1000)
    # ... and lands in the dataset with its channel dimension, NaN for runs without the field
    plan = st.study.runs([st.paper_scenario("ii")] * 2)
    ds = st.study.runner._dataset(plan, [row, mt.extract(_Fake(t, np.zeros((5, 6)), np.ones((5, 6))),
                                                        mt.MetricSettings())], mt.MetricSettings(), None)
    assert ds["position_limited_fraction"].dims == ("run", "actuator")
    assert ds["position_limited_fraction"].values[0, 0] == 0.4 and np.isnan(ds["rate_limited_fraction"][1]).all()
    assert list(ds["actuator"].values) == ["F_1", "F_2", "mu_1", "mu_2", "delta_R", "delta_E"]
    failed = mt.extract(_Fake(t, np.zeros((5, 6)), np.ones((5, 6)), status="boom",
                              error=types.SimpleNamespace(t_s=0.75)), mt.MetricSettings())
    assert failed["failure_time_s"] == 0.75 and math.isnan(failed["band_entry_time_s"])
    assert failed["status"] == "SimpleNamespace" and failed["message"] == "boom"


def test_bad_runs_are_statuses_and_good_runs_are_unaffected():
    plan = _bad_sweep()
    ds = plan.run(t_final_s=T, record_every=100)
    assert ds["status"].dims == ("controller.mode", "limits.max_position_error_m")
    assert ds["status"].values.tolist() == [["ok", "ConfigurationError"], ["DivergenceError", "ConfigurationError"],
                                            ["ok", "ConfigurationError"]]
    div = ds.sel({"controller.mode": "actuator", "limits.max_position_error_m": 1e6})
    assert 0.1 < float(div.failure_time_s) < 1.0 and "diverged" in str(div.message.values)
    assert float(div.t_end_s) <= float(div.failure_time_s) and np.isfinite(float(div.peak_u))
    bad = ds.sel({"limits.max_position_error_m": 400.0})
    assert np.isnan(bad.final_position_error_m).all() and all("t = 0" in str(m) for m in bad.message.values)
    # the good runs alone give the same numbers
    alone = st.run_study([plan.scenarios[0], plan.scenarios[4]], t_final_s=T, record_every=100)
    for name in ("final_position_error_m", "rms_attitude_error_rad", "energy_u", "peak_thrust_1_n"):
        assert ds[name].values[0, 0] == alone[name].values[0] and ds[name].values[2, 0] == alone[name].values[1]
    assert alone["status"].values.tolist() == ["ok", "ok"]


def _strip(ds):
    return ds.drop_vars("wall_time_s")


def test_results_do_not_depend_on_chunking_or_threads():
    scns = st.monte_carlo(st.paper_scenario("ii"), 5, seed=4)
    a = st.run_study(scns, t_final_s=T, record_every=50, traces_every=3)
    b = st.run_study(scns, t_final_s=T, record_every=50, traces_every=3, chunk_size=2, threads=1)
    xr.testing.assert_identical(_strip(a), _strip(b))
    assert a["trace_z1"].dims == ("run", "time", "state") and a.sizes["time"] == len(range(0, 61, 3))
    np.testing.assert_array_equal(a["time"].values, np.arange(0, 3001, 150) * 1e-3)  # t = step * dt
    # coordinates are the sampled parameters, exactly
    assert set(a.coords) >= {f"plant.{k}" for k in st.DEFAULT_SPREAD}
    assert a["plant.mass_kg"].values.tolist() == [s.plant.mass_kg for s in scns]
    # one run through run_batch gives the same final error
    r = st.run_batch([scns[3]], t_final_s=T, record_every=50)[0]
    assert a["final_position_error_m"].values[3] == np.linalg.norm(r.z1[-1, 3:])


def test_dataset_round_trips_through_netcdf(tmp_path):
    ds = _bad_sweep().run(t_final_s=1.0, record_every=100, traces_every=2)
    back = open_dataset(write_dataset(ds, tmp_path / "s.nc"))
    xr.testing.assert_identical(ds, back)
    assert st.study.loads_scenario(back.attrs["base_scenario_toml"]) == st.paper_scenario("pid")
    with pytest.raises(ValueError, match=r"\.nc"):
        write_dataset(ds, tmp_path / "s.csv")


def test_plots_return_figures_and_draw_into_given_axes():
    import matplotlib.pyplot as plt

    from stratotrack.plot import study_figures as plots

    ds = _bad_sweep().run(t_final_s=1.0, record_every=100)
    fig = plots.plot_heatmap(ds, "peak_u")
    assert fig.axes[0].get_xlabel() == "limits.max_position_error_m" and len(fig.axes[0].texts) == 4
    f2, ax = plt.subplots()
    assert plots.plot_histogram(ds, "peak_u", ax=ax) is f2
    assert "2/6 runs succeeded" in ax.get_title()
    assert plots.plot_status(ds).axes[0].patches[0].get_height() == 3  # ConfigurationError first
    with pytest.raises(ValueError, match="2-D"):
        plots.plot_heatmap(ds.isel({"controller.mode": 0}), "peak_u")
    plt.close("all")


def test_study_and_run_commands_write_their_files(tmp_path, capsys):
    from stratotrack.cli import main

    (tmp_path / "study.toml").write_text(
        'name = "small"\n[scenario.controller]\nkind = "pid"\n[run]\nt_final_s = 1.0\n'
        '[sweep]\n"controller.mode" = ["acceleration", "actuator"]\n"controller.k_p[0]" = [10.0, 15.0]\n'
        '[outputs]\ntraces_every = 2\n')
    out = tmp_path / "out"
    assert main(["study", str(tmp_path / "study.toml"), "--out", str(out), "--no-progress"]) == 0
    names = {p.name for p in out.iterdir()}
    assert {"study.nc", "traces.nc", "summary.json", "summary.md", "study.toml", "status.png",
            "final_position_error_m.png"} <= names
    ds = open_dataset(out / "study.nc")
    assert dict(ds.sizes) == {"controller.mode": 2, "controller.k_p[0]": 2, "actuator": 6}  # traces in their own file
    assert "trace_z1" in open_dataset(out / "traces.nc")
    s = json.loads((out / "summary.json").read_text())
    assert s["runs"] == 4 and s["status"] == {"DivergenceError": 2, "ok": 2}  # mode "actuator" diverges at 0.31 s
    assert "small: " in capsys.readouterr().out
    scn = dataclasses.replace(st.paper_scenario("ii", gains="B"), name="b")
    (tmp_path / "b.toml").write_text(scn.to_toml())
    assert main(["run", str(tmp_path / "b.toml"), "--out", str(tmp_path / "run"), "--t-final", "1", "-q"]) == 0
    assert {p.name for p in (tmp_path / "run").iterdir()} == {"overview.png", "result.csv", "result.npz",
                                                            "summary.json", "scenario.toml"}
    assert st.load_scenario(tmp_path / "run" / "scenario.toml") == scn
    (tmp_path / "bad.toml").write_text("[plant]\nmass = 1\n")
    assert main(["run", str(tmp_path / "bad.toml"), "--out", str(tmp_path / "x")]) == 2
    assert "plant.mass" in capsys.readouterr().err


def test_a_grid_point_is_built_in_one_step():
    """delta >= 1/k_d: from (k_d, delta) = (3, 0.5), k_d = 1 alone is invalid, and so is a
    half-applied grid point; (k_d, delta) = (1, 1) together is valid and must be built."""
    base = dataclasses.replace(st.paper_scenario("ii"), controller=st.AdaptiveGains(3.0, 3.0, 10.0, 0.5))
    with pytest.raises(st.ConfigurationError, match="delta"):
        dataclasses.replace(base, controller=dataclasses.replace(base.controller, k_d=1.0))
    plan = st.sweep(base, {"controller.k_d": [1.0, 4.0], "controller.delta": [0.5, 1.0]})
    status = ["invalid" if isinstance(s, st.ConfigurationError) else "ok" for s in plan.scenarios]
    assert status == ["invalid", "ok", "ok", "ok"]
    assert plan.scenarios[1].controller == st.AdaptiveGains(3.0, 1.0, 10.0, 1.0)
    assert plan.scenarios[1].name == "ii-A[controller.k_d=1.0, controller.delta=1.0]"
