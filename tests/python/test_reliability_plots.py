"""What a new user hit in the figures and outputs (issue 23): a constant metric's histogram,
the 3-D view of a level path, a true parameter of 0, wrapped vectoring angles, the deflection
axis's units, the paper summary's rows and verdicts, progress bars in logs."""

from __future__ import annotations

import io
import warnings

import numpy as np
import pytest

import stratotrack as st

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from stratotrack.plot.figures import plot_actuators, plot_path_3d  # noqa: E402
from stratotrack.plot.angles import (unwrapped_actuators, wrap_angle, wrapped_actuators,  # noqa: E402
                                        wrapped_degrees_for_plot)


@pytest.fixture(scope="module")
def strato():
    return st.Simulator(st.stratosphere_scenario("ii")).run(60.0, 0.02, 5)


def _dataset(values):
    xr = pytest.importorskip("xarray")
    n = len(values)
    return xr.Dataset({"status": ("run", np.array(["ok"] * n, dtype=object)), "success": ("run", np.ones(n, bool)),
                       "peak_thrust_1_N": ("run", np.asarray(values, dtype=float), {"units": "N"})})


@pytest.mark.parametrize("values", [[5e4] * 10, list(5e4 + np.arange(10) * 1e-11), [0.0] * 4])
@pytest.mark.parametrize("log", [False, True])
def test_a_constant_metric_gets_one_bin_and_a_note(values, log):
    from stratotrack.plot.study_figures import plot_histogram, plot_study

    fig = plot_histogram(_dataset(values), "peak_thrust_1_N", log=log)
    ax = fig.axes[0]
    assert len(ax.patches) == 1 and any("every run" in t.get_text() for t in ax.texts)
    plt.close(fig)
    for f in plot_study(_dataset(values), metrics=("peak_thrust_1_N",)).values():
        plt.close(f)


def test_the_3d_view_of_a_level_path_has_a_sane_altitude_span(strato):
    fig = plot_path_3d(strato)
    ax = fig.axes[0]
    lo, hi = ax.get_zlim()
    horiz = np.ptp(strato.x_ref[:, 3])
    assert hi - lo >= 0.1 * horiz * 0.999
    fig.canvas.draw()
    assert ax.zaxis.get_offset_text().get_text() == ""
    plt.close(fig)


def test_res_plot_with_a_true_parameter_of_0_warns_nothing_and_says_so(strato):
    assert (strato.theta_true == 0.0).any()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fig = strato.plot()
    texts = [t.get_text() for a in fig.axes for t in a.texts]
    assert any("true value 0" in t for t in texts)
    plt.close(fig)


def test_vectoring_angles_are_drawn_without_wrap_spikes():
    t = np.linspace(0.0, 10.0, 101)
    a = np.linspace(0.0, 6 * np.pi, 101)  # three turns, unwrapped as res.actuators holds them
    tt, d = wrapped_degrees_for_plot(t, a)
    finite = np.isfinite(d)
    assert np.all(np.abs(d[finite]) <= 180.0)
    segs = np.split(d, np.nonzero(~finite)[0])
    assert all(np.all(np.abs(np.diff(s[np.isfinite(s)])) < 180.0) for s in segs)
    assert np.isnan(d).sum() == 3  # three turns from 0: wraps at 180, 540 and 900 degrees


def test_actuator_figure_breaks_wrapped_lines_and_labels_deflections_in_rad(strato):
    fig = plot_actuators(strato)
    ang = fig.axes[1]
    for line in ang.get_lines():
        y = np.asarray(line.get_ydata(), dtype=float)
        y = y[np.isfinite(y)]
        assert np.all(np.abs(y) <= 180.0) and np.all(np.abs(np.diff(y)) < 180.0)
    assert "(-)" not in fig.axes[2].get_ylabel() and "rad" in fig.axes[2].get_ylabel()
    plt.close(fig)


def test_res_actuators_convention_unwrapped_and_the_wrapped_view():
    a = np.zeros((3, 6))
    a[:, 2] = [0.0, 19.0, 52.0]
    a[:, 0] = [1.0, 2.0, 3.0]
    w = wrapped_actuators(a)
    assert np.all(np.abs(w[:, 2]) <= np.pi) and np.allclose(np.cos(w[:, 2]), np.cos(a[:, 2]))
    assert np.array_equal(w[:, 0], a[:, 0]) and wrap_angle(np.pi) == np.pi and wrap_angle(-np.pi) == np.pi
    turns = np.zeros((50, 6))
    turns[:, 3] = np.linspace(0.0, 5 * np.pi, 50)
    assert np.allclose(unwrapped_actuators(wrapped_actuators(turns)), turns)


def test_paper_summary_has_no_all_empty_rows_past_the_horizon():
    from stratotrack.experiments.paper import run_cases, summarize
    from stratotrack.experiments.report import outcome, summary_markdown

    runs = run_cases(t_final_s=2.0, cases=["ii-A", "pid-force"])
    summary = summarize(runs)
    md = summary_markdown(summary)
    assert "at t = 50 s" not in md and "at t = 100 s" not in md
    for c in summary["cases"].values():
        assert outcome(c) in ("converges", "does not converge", "diverged")


def test_paper_console_verdict_is_the_summary_verdict(tmp_path, capsys):
    from stratotrack.cli import main

    assert main(["paper", "--out", str(tmp_path), "--t-final", "2", "--cases", "pid-force", "--no-figures",
                 "--no-progress"]) == 0
    out = capsys.readouterr().out
    md = (tmp_path / "summary.md").read_text()
    assert "pid-force: ok" not in out
    row = next(line for line in out.splitlines() if line.startswith("pid-force "))
    assert "does not converge" in row and "does not converge" in md


def test_progress_bars_print_plain_lines_when_not_a_tty():
    from stratotrack.run.progress import ProgressBar

    buf = io.StringIO()
    bar = ProgressBar("x", stream=buf)
    for i in range(101):
        bar._last = -1.0  # no rate limiting
        bar(i, 100)
    text = buf.getvalue()
    assert "\r" not in text and text.endswith("\n")
    assert 2 <= len(text.splitlines()) <= 12  # a line every 10 %, not one per update


def test_statuses_are_shortened_at_a_word_boundary():
    from stratotrack.cli_checks import short_status

    text = "pitch theta = 1.5000212 rad reached the Euler singularity (limit |theta| < 1.5 rad) at t = 12.3 s"
    short = short_status(text, 40)
    assert len(short) <= 40 and short.endswith("…")
    assert text.startswith(short[:-1]) and text[len(short) - 1] in " ,;:("  # cut between words
    assert short_status("ok", 40) == "ok"


def test_the_stratosphere_summary_gives_no_rms_for_a_run_that_stopped():
    from stratotrack.experiments.stratosphere_study import markdown, run_metrics

    def stop(done, total):
        if done > total // 2:
            raise RuntimeError("stopped")

    with pytest.raises(RuntimeError) as e:
        st.Simulator(st.stratosphere_scenario("pid")).run(60.0, 0.02, 5, progress=stop)
    m = run_metrics(e.value.partial)
    assert m["status"] != "ok" and m["rms_position_error_second_half_m"] is None
    ok = run_metrics(st.Simulator(st.stratosphere_scenario("pid")).run(20.0, 0.02, 5))
    assert ok["rms_position_error_second_half_m"] is not None
    summary = {"t_final_s": 60.0, "dt_s": 0.02, "seed": 0, "configurations": ["ideal"],
               "cases": {"pid": {"controller": {"label": "pid"}, "ideal": m}}}
    row = [line for line in markdown(summary).splitlines() if line.startswith("| pid ")][0]
    status_cell = row.split(" | ")[2]
    assert len(status_cell) <= 40 and (status_cell == m["status"] or status_cell.endswith("…"))
