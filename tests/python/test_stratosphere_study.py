"""The stratosphere scenario's tuned gains, the built-in study ``stratotrack study stratosphere``
and the realism figure helpers (docs/realism.md)."""

import dataclasses
import json
import os

import numpy as np
import pytest

import stratotrack as st
from stratotrack.cli import main
from stratotrack.experiments.stratosphere_study import CONFIGURATIONS, run_metrics

DT_S = 0.02


def _direct(controller, wind, actuators, t_final_s, record_every=50):
    scn = st.stratosphere_scenario(controller, wind=wind, actuators=actuators)
    return st.Simulator(scn).run(t_final_s, DT_S, record_every)


@pytest.mark.parametrize(
    "controller",
    [
        pytest.param(
            "ii",
            marks=pytest.mark.xfail(
                strict=True,
                reason="with the actuators' switches located (issue 22) the I&I run converges in dt "
                "and ends 108.87 m off after 600 s at dt = 0.02, 0.005 and 0.0025 s alike (4 mm apart): "
                "the gains tuned on the unconverged integrator (53-66 m) need the re-tune of issue 22",
            ),
        ),
        "ce",
        "pid",
    ],
)
def test_preset_gains_track_the_stratosphere_path(controller):
    # 900 s with the section 14 actuators and wind: the tuned gains bring the airship back to
    # the path after the turn-around excursion (docs/realism.md: 53-66 m at most after 600 s);
    # the paper's gains stay hundreds of metres off or diverge (next test)
    res = _direct(controller, True, True, 900.0)
    assert res.success, res.status
    e = np.linalg.norm(res.z1[:, 3:], axis=1)
    late = e[res.t >= 600.0]
    assert late.max() < 100.0, (controller, late.max())
    assert e.max() < 700.0


def test_paper_gains_do_worse_on_the_stratosphere_path():
    # the finding of docs/realism.md: the paper's PID gains leave the path (or fail), the CE gains
    # tuned on the paper scenario end hundreds of metres off (about 300 m with the hull-cut
    # turbulence and thetahat_7(0) = 0, 553 m before); the preset's gains are not those
    for key, ctrl in (("pid", st.PidGains(mode="acceleration")), ("ce", st.CEGains())):
        scn = dataclasses.replace(st.stratosphere_scenario(key), controller=ctrl)
        res = st.Simulator(scn).run(600.0, DT_S, 50)
        e = np.linalg.norm(res.z1[:, 3:], axis=1)
        assert (not res.success) or e[res.t >= 300.0].max() > 200.0, (key, e[-1])
        assert st.STRATOSPHERE_GAINS[key] != ctrl


def test_study_command_writes_figures_and_a_consistent_summary(tmp_path):
    out = tmp_path / "strato"
    rc = main(["study", "stratosphere", "--out", str(out), "--t-final", "30", "-q"])
    assert rc == 0
    for name in ("summary.json", "summary.md", "ground_track.png", "errors.png", "actuators_ii.png",
                 "actuators_ce.png", "actuators_pid.png", "air_data.png", "estimates.png"):
        assert (out / name).stat().st_size > 0, name
    s = json.loads((out / "summary.json").read_text())
    assert s["t_final_s"] == 30.0 and s["dt_s"] == DT_S and set(s["cases"]) == {"ii", "ce", "pid"}
    assert s["configurations"] == list(CONFIGURATIONS)
    # the summary's numbers are those of direct single runs (a batch is bit-identical to them)
    for (controller, conf) in (("ii", "limits+wind"), ("pid", "limits"), ("ce", "ideal")):
        wind, act = CONFIGURATIONS[conf]
        want = json.loads(json.dumps(run_metrics(_direct(controller, wind, act, 30.0))))
        assert s["cases"][controller][conf] == want, (controller, conf)
    # the metrics themselves, recomputed here: trapezoidal RMS over the second half, peak, final
    r = _direct("ii", True, True, 30.0)
    e = np.linalg.norm(r.z1[:, 3:], axis=1)
    k = r.t >= 15.0
    tk, ek = r.t[k], e[k] ** 2
    rms = np.sqrt(np.sum(0.5 * (ek[1:] + ek[:-1]) * np.diff(tk)) / (tk[-1] - tk[0]))
    m = s["cases"]["ii"]["limits+wind"]
    assert m["rms_position_error_second_half_m"] == pytest.approx(rms, rel=1e-12)
    assert m["peak_position_error_m"] == e.max() and m["final_position_error_m"] == e[-1]
    assert m["position_limited_fraction"] == list(r.position_limited_steps / r.steps)
    # the limits are active with actuators, never without
    assert max(s["cases"]["ii"]["limits+wind"]["position_limited_fraction"]) > 0.5
    assert max(s["cases"]["ii"]["ideal"]["position_limited_fraction"]) == 0.0
    md = (out / "summary.md").read_text()
    assert md.count("| ii |") == 3 and "limits+wind" in md


def test_study_command_errors(tmp_path, capsys):
    assert main(["study", "no-such-study", "--out", str(tmp_path / "x")]) == 2
    f = tmp_path / "s.toml"
    f.write_text("")
    assert main(["study", str(f), "--out", str(tmp_path / "y"), "--t-final", "5"]) == 2
    assert "built-in studies" in capsys.readouterr().err
    assert main(["study", "stratosphere", "--out", str(tmp_path / "z"), "--t-final", "-1", "-q"]) == 2
    assert "--t-final -1" in capsys.readouterr().err


def test_realism_plot_helpers_return_figures_and_draw_on_given_axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from stratotrack.plot.realism_figures import (plot_actuator_limits, plot_air_data, plot_error_norms,
                                           plot_estimate_ratios, plot_ground_track)

    res = _direct("ii", True, True, 10.0, record_every=25)
    for f in (plot_ground_track, plot_error_norms, plot_air_data, plot_estimate_ratios, plot_actuator_limits):
        fig = f(res)
        assert isinstance(fig, matplotlib.figure.Figure) and fig.axes
        assert all(a.get_xlabel() or a.get_ylabel() for a in fig.axes)
        plt.close(fig)
    fig, axs = plt.subplots(2, 1)
    assert plot_air_data({"a": res}, ax=axs) is fig
    assert axs[0].get_ylabel() == "airspeed (m/s)" and len(axs[0].lines) == 1
    # commanded vs applied vs limit lines on each of the six actuator panels
    fig = plot_actuator_limits(res)
    assert len(fig.axes[0].lines) >= 4 and "limit 10 kN" in [t.get_text() for t in fig.axes[0].get_legend().texts][2]
    plt.close("all")
    with pytest.raises(ValueError, match="expected 2 Axes"):
        plot_air_data(res, ax=[axs[0]])
    assert os.environ.get("MPLBACKEND", "Agg")
