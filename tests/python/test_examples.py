"""The scripts of examples/ run as a user runs them (a subprocess, a short horizon from
STRATOTRACK_EXAMPLE_T_FINAL, outputs to STRATOTRACK_EXAMPLE_OUT) and write sane outputs."""

from __future__ import annotations

import csv
import os
import pathlib
import subprocess
import sys

import pytest

import stratotrack as st

EXAMPLES = pathlib.Path(__file__).resolve().parents[2] / "examples"
T_FINAL_S = 2.0


def _run(name: str, out: pathlib.Path, **env: str) -> str:
    full = {**os.environ, "MPLBACKEND": "Agg", "STRATOTRACK_EXAMPLE_T_FINAL": str(T_FINAL_S),
            "STRATOTRACK_EXAMPLE_OUT": str(out), **env}
    p = subprocess.run([sys.executable, str(EXAMPLES / name)], env=full, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"{name} failed ({p.returncode}):\n{p.stdout}\n{p.stderr}"
    return p.stdout


def _rows(path: pathlib.Path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _image(path: pathlib.Path) -> None:
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", path
    assert path.stat().st_size > 10_000, path  # a figure, not an empty canvas


def test_every_example_is_tested():
    scripts = sorted(p.name for p in EXAMPLES.glob("*.py"))
    tested = sorted(n[len("test_"):] + ".py" for n in globals() if n.startswith("test_") and n != "test_every_example_is_tested")
    assert scripts == tested


def test_paper_replay(tmp_path):
    out = _run("paper_replay.py", tmp_path)
    assert "ii-A: ok" in out
    _image(tmp_path / "paper_A.png")
    rows = _rows(tmp_path / "paper_A.csv")
    assert len(rows) == round(T_FINAL_S / 0.1) + 1  # dt 1e-3 s, every 100 steps, and t = 0
    assert float(rows[-1]["t"]) == T_FINAL_S


def test_own_trajectory(tmp_path):
    _run("own_trajectory.py", tmp_path)
    rows = _rows(tmp_path / "own_trajectory.csv")
    assert [r["trajectory"] for r in rows] == ["figure_eight", "line"]
    for r in rows:
        assert r["status"] == "ok" and float(r["t_end_s"]) == T_FINAL_S, r
        assert 0.0 <= float(r["final_position_error_m"]) < 1e3, r  # the paper's start is 360 m off
        _image(tmp_path / f"{r['trajectory']}.png")


def test_realism(tmp_path):
    _run("realism.py", tmp_path)
    ideal, real = _rows(tmp_path / "realism.csv")
    assert (ideal["configuration"], real["configuration"]) == ("ideal", "real")
    assert ideal["status"] == real["status"] == "ok"
    at_limit = {k: (float(ideal[k]), float(real[k])) for k in ideal if k.startswith("at_limit_")}
    assert sorted(at_limit) == sorted(f"at_limit_{n}" for n in st.ACTUATOR_LABELS)
    assert all(i == 0.0 and 0.0 <= r <= 1.0 for i, r in at_limit.values()), at_limit
    assert at_limit["at_limit_F_1"][1] > 0.5  # the start asks for far more than 10 kN
    _image(tmp_path / "actuators.png")
    _image(tmp_path / "overview.png")


def test_monte_carlo(tmp_path):
    pytest.importorskip("pandas")
    _run("monte_carlo.py", tmp_path, STRATOTRACK_EXAMPLE_RUNS="6")
    rows = _rows(tmp_path / "monte_carlo.csv")
    assert [int(r["run"]) for r in rows] == list(range(6))
    assert all(r["status"] == "ok" and float(r["t_end_s"]) == T_FINAL_S for r in rows), rows
    assert len({r["mass_kg"] for r in rows}) == 6  # every run has its own plant


def test_dask_sweep(tmp_path):
    pytest.importorskip("dask.distributed")
    pytest.importorskip("pandas")
    xr = pytest.importorskip("xarray")
    _run("dask_sweep.py", tmp_path)
    with xr.open_dataset(tmp_path / "sweep.nc", engine="h5netcdf") as ds:
        assert (ds.sizes["controller.k_p"], ds.sizes["plant.mass_kg"]) == (3, 3)
        assert bool(ds.success.all())
        assert list(ds["controller.k_p"].values) == [1.0, 2.0, 3.0]
    assert len(_rows(tmp_path / "sweep.csv")) == 9


def test_toml_study(tmp_path):
    pytest.importorskip("pandas")
    xr = pytest.importorskip("xarray")
    _run("toml_study.py", tmp_path)
    with xr.open_dataset(tmp_path / "study.nc", engine="h5netcdf") as ds:
        assert ds.sizes["run"] == 16
        assert bool(ds.success.all()) and float(ds.t_end_s.max()) == T_FINAL_S
    ran = st.load_study(tmp_path / "study.toml")  # the study as it ran reads back
    shipped = st.load_study(EXAMPLES / "study.toml")
    assert ran.run.t_final_s == T_FINAL_S and ran.monte_carlo == shipped.monte_carlo
    assert len(_rows(tmp_path / "study.csv")) == 16


def test_gym_policies(tmp_path):
    pytest.importorskip("gymnasium")
    out = _run("gym_policies.py", tmp_path)
    rows = {r["policy"]: r for r in _rows(tmp_path / "gym_policies.csv")}
    assert sorted(rows) == ["pd", "random"]
    for r in rows.values():
        assert int(r["steps"]) == round(T_FINAL_S / 0.1) and r["end"] == "truncated at t_final", r
        assert float(r["return"]) < 0.0
    assert "random" in out and "pd" in out


def test_design_lqr(tmp_path):
    pytest.importorskip("scipy")
    out = _run("design_lqr.py", tmp_path)
    assert "slowest closed-loop eigenvalues" in out
    rows = {r["quantity"]: r["value"] for r in _rows(tmp_path / "design_lqr.csv")}
    assert rows["status"] == "ok" and float(rows["t_end_s"]) == T_FINAL_S
    assert all(float(rows[f"eigenvalue_{i}_real_per_s"]) < 0.0 for i in range(4))
    assert 25.0 < float(rows["initial_position_error_m"]) < 40.0
    _image(tmp_path / "design_lqr.png")
