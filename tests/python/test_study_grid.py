"""Study grids: named controllers x a sweep x Monte-Carlo variants (stratotrack.study.grid),
the turbulence seed per variant, and the windowed RMS metric; each checked against the runs
done by hand."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import stratotrack as st
from stratotrack.study.grid import GridPoints
from stratotrack.study.metrics import MetricSettings
from stratotrack.study.spec import MonteCarloSpec, RunSettings, Study, loads_study

xr = pytest.importorskip("xarray")

T_S, DT_S, EVERY = 6.0, 0.02, 10
THRUST, SIGMA = "actuators.thrust_max_n", "wind.turbulence.sigma_m_s"


def _study(**kw) -> Study:
    base = st.stratosphere_scenario("ii")
    args = dict(name="g", scenario=base, run=RunSettings(t_final_s=T_S, dt_s=DT_S, record_every=EVERY, chunk_size=3),
                controllers={"ii": st.STRATOSPHERE_GAINS["ii"], "pid": st.STRATOSPHERE_GAINS["pid"]},
                sweep={THRUST: (5e3, 2e4), SIGMA: (0.0, 2.4)},
                monte_carlo=MonteCarloSpec(n=3, seed=11, spread={"mass_kg": 0.05, "rho_kg_m3": 0.05},
                                           turbulence_seed_start=7),
                metrics=MetricSettings(rms_window_start_s=2.0))
    args.update(kw)
    return Study(**args)


def _by_hand(study: Study, ctrl: str, thrust: float, sigma: float, variant: int) -> st.Scenario:
    """The scenario a grid point must be, built without the grid."""
    mc = study.monte_carlo
    plant = st.monte_carlo(study.scenario, mc.n, seed=mc.seed, spread=dict(mc.spread))[variant].plant
    s = dataclasses.replace(study.scenario, controller=study.controllers[ctrl], plant=plant,
                            actuators=dataclasses.replace(study.scenario.actuators, thrust_max_n=thrust))
    turb = dataclasses.replace(s.wind.turbulence, sigma_m_s=sigma, seed=mc.turbulence_seed_start + variant)
    return dataclasses.replace(s, wind=dataclasses.replace(s.wind, turbulence=turb))


def test_grid_points_are_the_scenarios_built_by_hand_in_c_order():
    study = _study()
    plan = study.plan()
    assert isinstance(plan.scenarios, GridPoints) and plan.coord_dim == "variant"
    assert plan.dim_names == ("controller", THRUST, SIGMA, "variant") and plan.shape == (2, 2, 2, 3)
    assert len(plan) == 24
    pts = list(plan.scenarios)
    assert pts == [plan.scenarios[i] for i in range(24)] and plan.scenarios[-1] == pts[23]
    i = 0
    for c in ("ii", "pid"):
        for F in (5e3, 2e4):
            for sg in (0.0, 2.4):
                for v in range(3):
                    want = _by_hand(study, c, F, sg, v)
                    assert dataclasses.replace(pts[i], name=want.name) == want, (c, F, sg, v)
                    i += 1
    # common random numbers: every point flies the same variants
    assert pts[0].plant == pts[3].plant == pts[12].plant and pts[0].plant != pts[1].plant
    assert [p.wind.turbulence.seed for p in pts[:3]] == [7, 8, 9]
    assert plan.coords["wind.turbulence.seed"] == [7, 8, 9]
    assert plan.coords["plant.mass_kg"] == [p.plant.mass_kg for p in pts[:3]]
    with pytest.raises(IndexError):
        plan.scenarios[24]


def test_grid_study_dataset_equals_the_runs_by_hand():
    study = _study(controllers={"ii": st.STRATOSPHERE_GAINS["ii"]}, sweep={THRUST: (5e3, 2e4)},
                   monte_carlo=MonteCarloSpec(n=2, seed=3, spread={"mass_kg": 0.05}, turbulence_seed_start=1))
    ds = study.execute()
    assert dict(ds["status"].sizes) == {"controller": 1, THRUST: 2, "variant": 2}
    assert ds["wind.turbulence.seed"].dims == ("variant",) and list(ds["wind.turbulence.seed"].values) == [1, 2]
    mc = study.monte_carlo
    draws = st.monte_carlo(study.scenario, 2, seed=3, spread={"mass_kg": 0.05})
    for F in (5e3, 2e4):
        for v in range(2):
            s = dataclasses.replace(study.scenario, plant=draws[v].plant,
                                    actuators=dataclasses.replace(study.scenario.actuators, thrust_max_n=F))
            s = dataclasses.replace(s, wind=dataclasses.replace(
                s.wind, turbulence=dataclasses.replace(s.wind.turbulence, seed=mc.turbulence_seed_start + v)))
            r = st.run_batch([s], T_S, DT_S, EVERY, threads=1)[0]
            sel = {"controller": "ii", THRUST: F, "variant": v}
            e = np.linalg.norm(r.z1[:, 3:], axis=1)
            assert float(ds["final_position_error_m"].sel(sel)) == e[-1]
            w = r.t >= 2.0
            rms = math.sqrt(np.trapezoid(e[w] ** 2, r.t[w]) / (r.t[w][-1] - r.t[w][0]))
            assert float(ds["rms_position_error_window_m"].sel(sel)) == pytest.approx(rms, rel=1e-12)
    # the window excludes the start: it differs from the whole run's RMS
    assert not np.allclose(ds["rms_position_error_window_m"], ds["rms_position_error_m"])


def test_grid_study_round_trips_and_reads_from_toml():
    study = _study(controllers={"ii": st.STRATOSPHERE_GAINS["ii"], "lqr": st.lqr_design(st.stratosphere_scenario("ii"))})
    text = study.to_toml()
    assert "[controllers.lqr]" in text and "turbulence_seed_start = 7" in text and "rms_window_start_s = 2.0" in text
    back = loads_study(text)
    assert back == study and list(back.controllers) == ["ii", "lqr"]
    assert list(back.plan().scenarios) == list(study.plan().scenarios)


def test_controllers_alone_and_monte_carlo_with_seeds_alone():
    only = _study(sweep=None, monte_carlo=None)
    assert only.plan().dim_names == ("controller",) and [s.controller for s in only.plan().scenarios] == [
        st.STRATOSPHERE_GAINS["ii"], st.STRATOSPHERE_GAINS["pid"]]
    mc = _study(sweep=None, controllers=None)
    plan = mc.plan()
    assert plan.dim_names == ("run",) and plan.coords["wind.turbulence.seed"] == [7, 8, 9]
    assert [s.wind.turbulence.seed for s in plan.scenarios] == [7, 8, 9]
    # without the seeds the Monte-Carlo study is the former one: the base's seed
    plain = _study(sweep=None, controllers=None, monte_carlo=MonteCarloSpec(n=3, seed=11))
    assert [s.wind.turbulence.seed for s in plain.plan().scenarios] == [0, 0, 0]
    assert "wind.turbulence.seed" not in plain.plan().coords


def test_invalid_point_is_a_status_and_bad_specs_name_their_key():
    # a 50 m position limit is broken at t = 0 (the start is 100 m off): an invalid point, not an error
    study = _study(sweep={"limits.max_position_error_m": (1e6, 50.0)}, monte_carlo=MonteCarloSpec(n=1, seed=1))
    pts = list(study.plan().scenarios)
    assert isinstance(pts[0], st.Scenario) and isinstance(pts[1], st.ConfigurationError)
    with pytest.raises(st.ConfigurationError) as e:
        _study(sweep=None, monte_carlo=None, controllers=None)
    assert "at least one of [controllers], [sweep] and [monte_carlo]" in str(e.value)
    with pytest.raises(st.ConfigurationError) as e:
        _study(controllers={})
    assert e.value.param == "controllers"
    still = dataclasses.replace(st.stratosphere_scenario("ii"), wind=None)
    with pytest.raises(st.ConfigurationError) as e:
        _study(scenario=still)
    assert e.value.param == "monte_carlo.turbulence_seed_start" and "seeded turbulence" in str(e.value)
    for bad in (-1, 1.5, True):
        with pytest.raises(st.ConfigurationError) as e:
            MonteCarloSpec(n=2, turbulence_seed_start=bad)
        assert e.value.param == "monte_carlo.turbulence_seed_start"
    with pytest.raises(st.ConfigurationError) as e:
        MetricSettings(rms_window_start_s=-1.0)
    assert e.value.param == "rms_window_start_s"
    with pytest.raises(st.ConfigurationError) as e:
        loads_study('[controllers.a]\nkind = "ii"\nk_q = 1.0\n', "s.toml")
    assert e.value.param == "controllers.a.k_q" and e.value.line == 3


def test_window_metric_only_when_asked_and_nan_for_a_failed_run():
    base = st.stratosphere_scenario("ii")
    ds = st.run_study([base], t_final_s=2.0, dt_s=DT_S, record_every=EVERY)
    assert "rms_position_error_window_m" not in ds and "rms_window_start_s" not in ds.attrs
    # an ideal PID in actuator mode diverges within a second on the paper scenario
    bad = st.sweep(st.paper_scenario("pid"), {"controller.mode": ["actuator", "acceleration"]})
    ds = bad.run(t_final_s=3.0, record_every=100, settings=MetricSettings(rms_window_start_s=1.0))
    assert list(ds["success"].values) == [False, True]
    v = ds["rms_position_error_window_m"].values
    assert math.isnan(v[0]) and math.isfinite(v[1]) and ds.attrs["rms_window_start_s"] == 1.0


def test_shipped_authority_study_is_the_generators_and_reports_its_criterion(tmp_path):
    """examples/authority.toml is what benches/authority.py writes (the LQR design included), and
    the report's criterion (>= 90 % of the variants within the threshold, a failed run never) on a
    hand-made dataset."""
    import os

    import authority  # benches/, on sys.path from conftest.py

    path = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "authority.toml")
    shipped = st.load_study(path)
    assert shipped == authority.study()
    assert shipped.plan().shape == (4, len(authority.THRUSTS_N), len(authority.SIGMAS_M_S), 20)
    # the criterion on a dataset made by hand: 10 variants, thresholds 5 m
    rms = np.full((1, 3, 1, 10), 1.0)
    rms[0, 0, 0, :2] = 9.0        # 5 kN: 8 of 10 hold 5 m -> fails
    rms[0, 1, 0, 0] = 9.0         # 10 kN: 9 of 10 -> holds
    success = np.ones_like(rms, dtype=bool)
    success[0, 2, 0, 0] = False   # 20 kN: one failed run (its RMS NaN) -> 9 of 10 hold
    rms[0, 2, 0, 0] = np.nan
    dims = ("controller", authority.THRUST, authority.SIGMA, "variant")
    ds = xr.Dataset({"rms_position_error_window_m": (dims, rms), "success": (dims, success)},
                    coords={"controller": ["ii"], authority.THRUST: [5e3, 1e4, 2e4], authority.SIGMA: [0.9],
                            "variant": np.arange(10)})
    assert list(authority.holds(ds, 5.0).values.ravel()) == [0.8, 0.9, 0.9]
    assert authority.smallest(ds, 5.0) == {("ii", 0.9): 1e4}
    assert authority.smallest(ds, 0.5) == {("ii", 0.9): None}
    q = authority.quantile_rms(ds).values.ravel()
    assert list(q) == [9.0, 1.0, 1.0]  # the 9th smallest of 10: 9 of 10 within it
    rms[0, 1, 0, 1] = 7.0  # 10 kN: now 8 of 10 within 5 m; the 9th smallest is 7 m
    assert float(authority.quantile_rms(ds)[0, 1, 0]) == 7.0 and authority.holds(ds, 5.0).values.ravel()[1] == 0.8
