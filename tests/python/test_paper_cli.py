"""The reproduction pipeline (stratotrack.paper) and the ``stratotrack paper`` command:
files written, summary numbers recomputed from the arrays, energy against closed forms, the
PID output modes' behaviour, and adaptive against PID in the summary."""

import json
import math
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import stratotrack as st  # noqa: E402
from stratotrack import cli  # noqa: E402
from stratotrack.experiments import paper  # noqa: E402
from stratotrack.results.result import ACTUATOR_LABELS  # noqa: E402

EXPECTED_STEMS = [
    "fig02_path_3d_A", "fig03_attitude_errors_A", "fig04_position_errors_A", "fig05_estimates_1-3_A",
    "fig06_estimates_4-6_A", "fig07_estimates_7-8_A", "fig08_attitude_errors_B", "fig09_position_errors_B",
    "fig10_attitude_errors_pid", "fig11_position_errors_pid", "actuators_A", "actuators_pid",
    "comparison", "overview_A",
]


# ---------------------------------------------------------------------------- CLI
def test_cli_writes_every_file(tmp_path, capsys):
    out = tmp_path / "repro"
    rc = cli.main(["paper", "--out", str(out), "--t-final", "2", "--no-progress"])
    assert rc == 0
    expected = {f"{s}.{ext}" for s in EXPECTED_STEMS for ext in ("png", "pdf")} | {"summary.json", "summary.md"}
    assert set(os.listdir(out)) == expected
    for name in expected:
        assert (out / name).stat().st_size > 1000, name
    with open(out / "summary.json") as f:
        summary = json.load(f)
    assert set(summary["cases"]) == set(paper.CASES)
    assert sorted(summary["files"]) == sorted(expected)
    assert summary["settings"]["t_final_s"] == 2.0 and summary["settings"]["record_dt_s"] == pytest.approx(0.01)
    md = (out / "summary.md").read_text()
    for name in paper.CASES:
        assert f"`{name}`" in md
    assert "4.334e+09" in md and "4.385e+09" in md
    printed = capsys.readouterr().out
    # the literal PID diverges within 2 s: reported, and the other cases carry on
    assert "pid-actuator: diverged at t = " in printed
    assert "pid-acceleration: completed" in printed  # the verdict is the summary's, in the table
    assert summary["cases"]["pid-actuator"]["status"] == "diverged"
    assert summary["cases"]["pid-actuator"]["status_text"].startswith("diverged at t = ")
    # a 2 s horizon cannot give E over 0-10 s: flagged, not extrapolated
    assert summary["cases"]["ii-A"]["energy"]["t_end_s"] == 2.0
    assert summary["cases"]["ii-A"]["energy"]["complete"] is False


def test_cli_module_entry_and_usage_errors(tmp_path):
    r = subprocess.run([sys.executable, "-m", "stratotrack", "paper", "--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "--out" in r.stdout and "--t-final" in r.stdout and "--dt" in r.stdout
    with pytest.raises(SystemExit) as e:
        cli.main(["paper"])  # --out is required
    assert e.value.code == 2
    with pytest.raises(SystemExit):
        cli.main(["paper", "--out", str(tmp_path), "--dt", "-1"])
    # a step the core rejects is a configuration error (exit status 2), not a traceback
    assert cli.main(["paper", "--out", str(tmp_path), "--dt", "5", "--t-final", "1", "--no-figures", "-q"]) == 2


def test_cli_no_figures_and_case_selection(tmp_path):
    rc = cli.main(["paper", "--out", str(tmp_path), "--t-final", "1", "--no-figures", "-q",
                   "--cases", "ii-A", "pid-acceleration"])
    assert rc == 0
    assert sorted(os.listdir(tmp_path)) == ["summary.json", "summary.md"]
    with open(tmp_path / "summary.json") as f:
        assert list(json.load(f)["cases"]) == ["ii-A", "pid-acceleration"]


# ---------------------------------------------------------------------------- summary numbers
@pytest.fixture(scope="module")
def short_runs():
    # 12 s: long enough for E over 0-10 s and for gain set A to enter the bands
    return paper.run_cases(t_final_s=12.0, dt_s=1e-3, record_every=10)


def _band_entry_loop(t, e, band):
    last_outside = None
    for k in range(len(t)):
        if not e[k] <= band:
            last_outside = k
    if last_outside == len(t) - 1:
        return None
    return float(t[0] if last_outside is None else t[last_outside + 1])


def _trapezoid(t, s, t_end):
    """Independent trapezoid of |s|^2 on [0, t_end], t_end on a sample."""
    total = 0.0
    for k in range(len(t) - 1):
        if t[k + 1] > t_end + 1e-12:
            break
        a, b = float(np.sum(s[k] ** 2)), float(np.sum(s[k + 1] ** 2))
        total += 0.5 * (a + b) * (t[k + 1] - t[k])
    return total


def test_summary_numbers_recomputed_from_arrays(short_runs):
    summary = paper.summarize(short_runs)
    json.dumps(summary, allow_nan=False)  # plain, JSON-ready
    for name, run in short_runs.items():
        c, r = summary["cases"][name], run.result
        pos = np.sqrt(np.sum(r.z1[:, 3:6] ** 2, axis=1))
        att = np.max(np.abs(r.z1[:, 0:3]), axis=1)
        assert c["t_end_s"] == r.t[-1] and c["n_samples"] == r.n
        assert c["final"]["position_error_m"] == pytest.approx(pos[-1], rel=1e-12)
        assert c["final"]["attitude_error_rad"] == att[-1]
        assert list(c["final"]["z1"].values()) == list(r.z1[-1])
        for a in c["at_times"]:
            k = int(np.argmin(np.abs(r.t - a["t_s"])))
            assert a["sample_t_s"] == pytest.approx(a["t_s"], abs=1e-9)
            assert a["position_error_m"] == pytest.approx(pos[k], rel=1e-12)
            assert a["attitude_error_rad"] == att[k]
        if run.error is None:
            assert c["band"]["t_enter_position_s"] == _band_entry_loop(r.t, pos, 1.0)
            assert c["band"]["t_enter_attitude_s"] == _band_entry_loop(r.t, att, 0.01)
        else:
            assert c["band"]["t_enter_both_s"] is None and c["converged"] is False
        for i, lab in enumerate(st.THETA_LABELS):
            th = c["theta"][lab]
            assert th["estimate"] == r.theta_est[-1, i] and th["true"] == r.theta_true[i]
            assert th["relative_error"] == pytest.approx((r.theta_est[-1, i] - r.theta_true[i]) / r.theta_true[i])
        act = r.actuators
        for j, lab in enumerate(ACTUATOR_LABELS):
            assert c["peak"]["actuators"][lab] == np.max(np.abs(act[:, j]))
        assert c["peak"]["abs_u"] == list(np.max(np.abs(r.u), axis=0))
        assert c["peak"]["norm_u"] == pytest.approx(np.max(np.linalg.norm(r.u, axis=1)))
        t_e = min(10.0, r.t[-1])
        assert c["energy"]["t_end_s"] == t_e
        assert c["energy"]["u"] == pytest.approx(_trapezoid(r.t, r.u, t_e), rel=1e-9)
        assert c["energy"]["tau"] == pytest.approx(_trapezoid(r.t, r.tau, t_e), rel=1e-9)
        paper_e = {"ii": 4.334e9, "pid": 4.385e9}.get(c["controller"]["kind"])
        assert c["energy"]["paper"] == paper_e
        if paper_e is None:  # the paper has no certainty-equivalence figure
            assert c["energy"]["u_over_paper"] is None
        else:
            assert c["energy"]["u_over_paper"] == pytest.approx(c["energy"]["u"] / paper_e)
    a = summary["cases"]["ii-A"]
    assert a["energy"]["complete"] is True
    assert a["band"]["t_enter_both_s"] is not None and a["band"]["t_enter_both_s"] < 12.0
    # the markdown shows the same numbers
    md = paper.summary_markdown(summary)
    assert f"{a['final']['position_error_m']:.2e}" in md or f"{a['final']['position_error_m']:.3g}" in md


def test_band_entry_time():
    t = np.arange(6.0)
    assert paper.band_entry_time(t, np.array([5, 0.5, 2, 0.5, 0.4, 0.3]), 1.0) == 3.0
    assert paper.band_entry_time(t, np.array([0.5, 0.5, 0.5, 0.5, 0.4, 0.3]), 1.0) == 0.0
    assert paper.band_entry_time(t, np.array([0.5, 0.5, 0.5, 0.5, 0.4, 3.0]), 1.0) is None
    assert paper.band_entry_time(t, np.array([0.5, 0.5, 0.5, 0.5, np.nan, 0.3]), 1.0) == 5.0


# ---------------------------------------------------------------------------- energy
def _synthetic_result(t, u, tau):
    n = len(t)
    z = np.zeros((n, 6))
    arrays = dict(t=t, x=z, y=z, x_ref=z, y_ref=z, z1=z, z2=z, theta_est=np.zeros((n, 8)), u=u, tau=tau)
    return st.SimulationResult(arrays, st.paper_scenario("ii"), dt_s=1e-3, record_every=1)


def test_energy_against_closed_form():
    t = np.linspace(0.0, 12.0, 12001)
    amp = np.array([1.0, 2.0, 3e4, 0.5, 7.0, 1e-3])
    w = np.array([1.0, 0.5, 2.0, 3.0, 1.5, 0.25])
    u = amp * np.sin(np.outer(t, w))
    tau = amp * np.cos(np.outer(t, w))

    def exact_sin(T):  # int_0^T sum_j a_j^2 sin^2(w_j t) dt
        return float(np.sum(amp ** 2 * (T / 2 - np.sin(2 * w * T) / (4 * w))))

    def exact_cos(T):
        return float(np.sum(amp ** 2 * (T / 2 + np.sin(2 * w * T) / (4 * w))))

    res = _synthetic_result(t, u, tau)
    for T in (10.0, 3.3337, 12.0):  # on and between samples
        assert res.energy(T) == pytest.approx(exact_sin(T), rel=2e-6)
        assert res.energy(T, signal="tau") == pytest.approx(exact_cos(T), rel=2e-6)
    assert res.energy(0.0) == 0.0
    # the summary reports exactly these numbers
    c = paper.case_summary(paper.CaseRun("synthetic", res.scenario, res, None, 12.0))
    assert c["energy"]["u"] == pytest.approx(exact_sin(10.0), rel=2e-6)
    assert c["energy"]["tau"] == pytest.approx(exact_cos(10.0), rel=2e-6)
    assert c["energy"]["complete"] is True


def test_energy_of_a_run_matches_independent_quadrature(short_runs):
    # dense recording (0.01 s), compared with the trapezoid of a 10x finer recording:
    # the pipeline's cadence is fine enough for three significant digits
    r = short_runs["ii-A"].result
    fine = st.Simulator(st.paper_scenario("ii")).run(t_final_s=10.0, dt_s=1e-3, record_every=1)
    assert r.energy(10.0) == pytest.approx(_trapezoid(fine.t, fine.u, 10.0), rel=1e-3)
    assert r.energy(10.0, "tau") == pytest.approx(_trapezoid(fine.t, fine.tau, 10.0), rel=1e-3)


# ---------------------------------------------------------------------------- PID modes
def test_pid_actuator_mode_diverges_quickly():
    with pytest.raises(st.DivergenceError) as e:
        st.Simulator(st.paper_scenario("pid", pid_mode="actuator")).run(t_final_s=10.0, record_every=100)
    assert 0.0 < e.value.t_s < 1.0
    assert e.value.partial is not None and np.all(np.isfinite(e.value.partial.x))


def test_pid_force_mode_does_not_converge_then_diverges():
    sim = st.Simulator(st.paper_scenario("pid", pid_mode="force"))
    res = sim.run(t_final_s=100.0, record_every=1000)  # completes, but drifts away
    assert np.linalg.norm(res.z1[-1, 3:]) > 1000.0
    with pytest.raises(st.SimulationError) as e:
        sim.run(t_final_s=400.0, record_every=1000)
    assert 100.0 < e.value.t_s < 400.0


def test_pid_acceleration_mode_converges():
    res = st.Simulator(st.paper_scenario("pid", pid_mode="acceleration")).run(t_final_s=200.0, record_every=1000)
    assert np.linalg.norm(res.z1[-1, 3:]) < 0.05
    assert np.max(np.abs(res.z1[-1, :3])) < 1e-3
    assert st.paper_scenario("pid").controller.mode == "acceleration"  # the documented default


@pytest.fixture(scope="module")
def full_summary():
    """The default 100 s pipeline (no figures)."""
    return paper.summarize(paper.run_cases(t_final_s=100.0, dt_s=1e-3))


def test_summary_pid_verdicts(full_summary):
    modes = full_summary["pid_modes"]
    assert modes["actuator"]["outcome"] == "diverges"
    assert modes["actuator"]["text"].startswith("diverged at t = ")
    assert modes["force"]["outcome"] == "does not converge"
    assert modes["acceleration"]["outcome"] == "converges"


def test_summary_adaptive_beats_converging_pid(full_summary):
    cases = full_summary["cases"]
    pid = cases["pid-acceleration"]
    comp = {(c["ii"], c["pid"]): c for c in full_summary["comparison"]}
    for name in ("ii-A", "ii-B"):
        a = cases[name]
        assert a["status"] == "ok" and a["converged"]
        assert a["band"]["t_enter_both_s"] < pid["band"]["t_enter_both_s"]
        assert a["final"]["position_error_m"] < pid["final"]["position_error_m"]
        assert a["final"]["attitude_error_rad"] < pid["final"]["attitude_error_rad"]
        assert comp[(name, "pid-acceleration")]["ii_better"] is True
    # gain set A is faster than the smaller gain set B
    assert cases["ii-A"]["band"]["t_enter_both_s"] < cases["ii-B"]["band"]["t_enter_both_s"]


def test_summary_ce_comparison(full_summary):
    """The certainty-equivalence case is tuned (benches/ce_tuning.py) to enter the band within
    20 % of I&I gain set A's time; the summary sets it against each I&I case with the numbers
    of the two case summaries."""
    cases = full_summary["cases"]
    ce = cases["ce"]
    assert ce["status"] == "ok" and ce["converged"] and ce["controller"]["kind"] == "ce"
    comp = {c["ii"]: c for c in full_summary["ce_comparison"]}
    assert set(comp) == {"ii-A", "ii-B"}
    a = comp["ii-A"]
    ta, tc = cases["ii-A"]["band"]["t_enter_both_s"], ce["band"]["t_enter_both_s"]
    assert a["t_enter_band_s"] == [ta, tc] and abs(tc - ta) <= 0.2 * ta
    assert a["band_time_ratio"] == pytest.approx(tc / ta)
    assert a["energy_u"] == [cases["ii-A"]["energy"]["u"], ce["energy"]["u"]]
    assert a["peak_norm_u"] == [cases["ii-A"]["peak"]["norm_u"], ce["peak"]["norm_u"]]
    md = paper.summary_markdown(full_summary)
    assert "certainty-equivalence baseline" in md and "`ce`" in md


def test_summary_energy_is_far_from_the_paper(full_summary):
    """The paper's E = 4.334e9 is not reproducible with its gains (docs/model.md section 7): the
    actuator energy of gain set A is millions of times larger."""
    e = full_summary["cases"]["ii-A"]["energy"]
    assert e["complete"] and e["t_end_s"] == 10.0
    assert e["u"] > 1e3 * 4.334e9 and e["tau"] > e["u"]
    assert math.isfinite(full_summary["cases"]["pid-acceleration"]["energy"]["u"])


def test_progress_bars_reach_the_end_and_close(capsys):
    """The default CLI path (progress bars on): a completed case's bar reaches 100 %, and no
    bar is left unterminated when a case stops early (the literal PID diverges)."""
    from stratotrack.experiments import paper

    runs = paper.run_cases(t_final_s=1.0, cases=["ii-A", "pid-actuator"], progress=True)
    err = capsys.readouterr().err
    assert runs["ii-A"].error is None and runs["pid-actuator"].error is not None
    assert "ii-A" in err and "100.0%" in err
    assert err.endswith("\n")
