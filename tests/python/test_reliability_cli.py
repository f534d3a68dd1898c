"""Reliability of the command line (issue 23): every output destination is checked before
anything is simulated (``run``, ``study``, ``study stratosphere``), options are checked before
values derived from them, an error names the option the user gave, ``--workers`` has an upper
bound, a scenario file may carry a ``[run]`` table, Ctrl-C in ``study`` keeps the finished runs."""

from __future__ import annotations

import json

import pytest

import stratotrack as st
from stratotrack import cli_study
from stratotrack.cli import main

_SCENARIO = """name = "pidrun"

[controller]
kind = "pid"
"""
_RUN = """
[run]
t_final_s = 2.0
dt_s = 0.002
record_every = 10
"""
_STUDY = """name = "mc"

[scenario.controller]
kind = "pid"

[run]
t_final_s = 1.0
record_every = 100

[monte_carlo]
n = 4
seed = 1

[outputs]
traces_every = 2
plots = false
"""


@pytest.fixture
def no_simulation(monkeypatch):
    """Fail the test if anything is simulated."""
    def boom(*a, **k):
        raise AssertionError("simulated before the outputs were checked")

    monkeypatch.setattr(st.Simulator, "run", boom)
    monkeypatch.setattr("stratotrack.run.batch.run_batch", boom)
    monkeypatch.setattr("stratotrack.experiments.stratosphere_study.run_batch", boom)


def _file(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


@pytest.mark.parametrize("make", ["out_is_file", "result_is_folder", "figure_is_folder"])
def test_run_checks_its_destinations_before_simulating(tmp_path, capsys, no_simulation, make):
    scn = _file(tmp_path, "s.toml", _SCENARIO)
    out = tmp_path / "out"
    if make == "out_is_file":
        out.write_text("")
    else:
        (out / ("result.npz" if make == "result_is_folder" else "overview.png")).mkdir(parents=True)
    assert main(["run", scn, "--out", str(out), "--t-final", "1"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("stratotrack run: error: ") and str(out) in err and "Traceback" not in err


@pytest.mark.parametrize("make", ["out_is_file", "dataset_is_folder", "traces_is_folder", "summary_is_folder"])
def test_study_checks_its_destinations_before_simulating(tmp_path, capsys, no_simulation, make):
    study = _file(tmp_path, "st.toml", _STUDY)
    out = tmp_path / "out"
    if make == "out_is_file":
        out.write_text("")
    else:
        name = {"dataset_is_folder": "study.nc", "traces_is_folder": "traces.nc", "summary_is_folder": "summary.md"}
        (out / name[make]).mkdir(parents=True)
    assert main(["study", study, "--out", str(out), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("stratotrack study: error: ") and str(out) in err


@pytest.mark.parametrize("make", ["out_is_file", "summary_is_folder", "figure_is_folder"])
def test_study_stratosphere_checks_its_destinations_before_simulating(tmp_path, capsys, no_simulation, make):
    out = tmp_path / "out"
    if make == "out_is_file":
        out.write_text("")
    else:
        (out / ("summary.json" if make == "summary_is_folder" else "errors.png")).mkdir(parents=True)
    assert main(["study", "stratosphere", "--out", str(out), "--t-final", "10", "-q"]) == 2
    assert str(out) in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["--dt", "0"], "invalid --dt 0: must be > 0"),
    (["--dt", "-1"], "invalid --dt -1: must be > 0"),
    (["--dt", "1e-9"], "invalid --dt 1e-09: t_final_s / dt_s"),
    (["--t-final", "1e9"], "invalid --t-final 1e+09: a run would record"),
])
def test_study_stratosphere_checks_options_before_derived_values(tmp_path, capsys, no_simulation, argv, message):
    assert main(["study", "stratosphere", "--out", str(tmp_path / "o"), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err and "ZeroDivision" not in err


@pytest.mark.parametrize("argv, message", [
    (["--dt", "0"], "invalid --dt 0: must be > 0"),
    (["--dt", "1e-7", "--t-final", "100"], "invalid --record-every 100 (the default): a run would record"),
    (["--record-every", "0"], "invalid --record-every 0"),
])
def test_run_checks_options_and_names_the_one_given(tmp_path, capsys, no_simulation, argv, message):
    scn = _file(tmp_path, "s.toml", _SCENARIO)
    assert main(["run", scn, "--out", str(tmp_path / "o"), *argv]) == 2
    assert message in capsys.readouterr().err


def test_a_scenario_file_may_carry_a_run_table(tmp_path, capsys):
    scn = _file(tmp_path, "s.toml", _SCENARIO + _RUN)
    out = tmp_path / "o"
    assert main(["run", scn, "--out", str(out), "--no-figures", "-q"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["t_final_s"] == 2.0
    assert main(["run", scn, "--out", str(out), "--no-figures", "--dt", "0.003"]) == 2
    assert "t_final_s = 2 ([run] of" in capsys.readouterr().err  # the file's value, not an option


def test_run_prints_the_error_with_sensible_precision(tmp_path, capsys):
    scn = _file(tmp_path, "s.toml", _SCENARIO + _RUN)
    assert main(["run", scn, "--out", str(tmp_path / "o"), "--no-figures"]) == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    value = line.split("final position error ")[1].split(" m")[0]
    assert len(value.replace(".", "")) == 4, line


def test_workers_has_an_upper_bound(tmp_path, capsys, no_simulation):
    study = _file(tmp_path, "st.toml", _STUDY)
    assert main(["study", study, "--out", str(tmp_path / "o"), "--workers", "100000"]) == 2
    assert "invalid --workers 100000" in capsys.readouterr().err


def test_ctrl_c_in_study_writes_the_finished_runs(tmp_path, capsys, monkeypatch):
    study = _file(tmp_path, "st.toml", _STUDY.replace("n = 4", "n = 6"))
    from stratotrack.study import runner

    real = runner._run_local

    def stop_after_first_chunk(chunks, rows, *a):
        def cb(done, total):
            raise KeyboardInterrupt
        return real(chunks, rows, a[0], a[1], a[2], a[3], cb, a[5])

    monkeypatch.setattr(runner, "_run_local", stop_after_first_chunk)
    monkeypatch.setattr(runner.os, "cpu_count", lambda: 1)  # chunks of 4 runs
    out = tmp_path / "o"
    assert main(["study", study, "--out", str(out), "--no-progress"]) == 130
    from stratotrack.study.io import open_dataset

    ds = open_dataset(out / "study.nc")
    assert list(ds["status"].values) == ["ok"] * 4 + ["KeyboardInterrupt"] * 2
    assert "interrupted" in capsys.readouterr().err
    assert cli_study is not None


def test_a_study_stopped_by_another_error_writes_the_finished_runs(tmp_path, capsys, monkeypatch):
    # (a lost cluster, say: before, a traceback and nothing written)
    study = _file(tmp_path, "st.toml", _STUDY.replace("n = 4", "n = 6"))
    from stratotrack.study import runner

    real = runner._run_local

    def fail_after_first_chunk(chunks, rows, *a):
        def cb(done, total):
            raise RuntimeError("lost the cluster")
        return real(chunks, rows, a[0], a[1], a[2], a[3], cb, a[5])

    monkeypatch.setattr(runner, "_run_local", fail_after_first_chunk)
    monkeypatch.setattr(runner.os, "cpu_count", lambda: 1)  # chunks of 4 runs
    out = tmp_path / "o"
    assert main(["study", study, "--out", str(out), "--no-progress"]) == 1
    from stratotrack.study.io import open_dataset

    ds = open_dataset(out / "study.nc")
    assert list(ds["status"].values) == ["ok"] * 4 + ["RuntimeError"] * 2
    err = capsys.readouterr().err
    assert "the study stopped (RuntimeError: lost the cluster)" in err and "wrote the finished runs" in err
    assert "Traceback" not in err
