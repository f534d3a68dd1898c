"""Scenario and study files (TOML): exact round trips, strict reading, errors naming the key
and the line, and the generic codec on dataclasses it has never seen."""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional, Tuple, Union

import pytest

import stratotrack as st
from stratotrack.config import codec
from stratotrack.config import toml_writer as tomlw
from stratotrack.config.toml_files import loads_scenario, scenario_to_toml
from stratotrack.study.spec import MonteCarloSpec, RunSettings, Study, loads_study

tomllib = pytest.importorskip("tomllib")

PRESETS = [st.paper_scenario("ii"), st.paper_scenario("ii", gains="B")] + [st.paper_scenario("pid", m) for m in st.PID_MODES]


@pytest.mark.parametrize("scn", PRESETS, ids=lambda s: s.name)
def test_every_preset_round_trips_exactly(scn):
    text = scn.to_toml()
    back = loads_scenario(text)
    assert back == scn
    assert back.to_config() == scn.to_config()
    assert back.to_toml() == text


def test_round_trip_of_awkward_values():
    base = st.paper_scenario("ii")
    scn = dataclasses.replace(
        base,
        trajectory=st.Fourier(offset_m=(0.1, -0.0, -20000.0), velocity_m_s=(0.0, 0.0, -2.0),
                              terms=[("x", 500.0, 0.01, 0.0), ("y", 500.0, 0.01, math.pi / 2)]),
        model=dataclasses.replace(base.plant, mass_kg=5.6e4 * (1 + 1e-15), rho_kg_m3=0.1 + 0.2),
        theta_hat0=tuple(v * (1 + 2.0**-52) for v in base.theta_hat0),
        name='quote " backslash \\ tab \t unicode \u00e9 \x7f',
        munk=True,
    )
    back = loads_scenario(scenario_to_toml(scn))
    assert back == scn
    assert back.model.rho_kg_m3 == 0.1 + 0.2  # not 0.3: every bit kept
    assert math.copysign(1.0, back.trajectory.offset_m[1]) == -1.0


def test_writer_floats_are_shortest_exact_and_special_values_parse():
    for x in (0.1, 1e-300, 5e-324, 1.7976931348623157e308, -0.0, 1e22, 123456789.123456789):
        assert tomllib.loads(tomlw.dumps({"x": x}))["x"] == x
    d = tomllib.loads(tomlw.dumps({"a": math.inf, "b": -math.inf, "c": math.nan, "k.e y": [1, [2.5, "s"]], "t": {}}))
    assert d["a"] == math.inf and d["b"] == -math.inf and math.isnan(d["c"])
    assert d["k.e y"] == [1, [2.5, "s"]] and d["t"] == {}


def test_partial_file_takes_defaults():
    scn = loads_scenario('[controller]\nkind = "pid"\nmode = "force"\n[plant]\nmass_kg = 60000\n')
    assert scn.controller == st.PidGains(mode="force")
    assert scn.plant.mass_kg == 60000.0 and isinstance(scn.plant.mass_kg, float)
    assert scn.trajectory == st.Helix() and scn.model is None


def _err(text):
    with pytest.raises(st.ConfigurationError) as e:
        loads_scenario(text, "f.toml")
    return e.value


def test_malformed_file_names_the_line():
    e = _err('name = "x"\n[plant]\nmass_kg = = 3\n')
    assert e.line == 3 and "line 3" in str(e) and str(e).startswith("f.toml: malformed TOML")


def test_unknown_key_is_an_error_with_key_and_line():
    e = _err('name = "x"\n\n[plant]\nmass_kg = 5.0e4\nmas_kg = 1.0\n')
    assert e.param == "plant.mas_kg" and e.line == 5
    assert "unknown key" in str(e) and "mass_kg" in str(e)
    e = _err('colour = "red"\n')
    assert e.param == "colour" and e.line == 1


def test_wrong_types_are_errors_with_key_and_line():
    e = _err('[plant]\nmass_kg = "heavy"\n')
    assert (e.param, e.line) == ("plant.mass_kg", 2) and "real number" in str(e)
    e = _err('[controller]\nkind = "ii"\nk_p = true\n')
    assert (e.param, e.line) == ("controller.k_p", 3)
    e = _err('[initial]\nzeta_m = [1.0, 2.0]\n')
    assert e.param == "initial.zeta_m" and "exactly 3" in str(e)
    e = _err('[initial]\nzeta_m = [1.0, "a", 2.0]\n')
    assert e.param == "initial.zeta_m[1]" and e.line == 2
    e = _err('munk = 1\n')
    assert e.param == "munk" and "true or false" in str(e)
    e = _err('plant = 3\n')
    assert e.param == "plant"


def test_union_tables_need_a_known_kind():
    e = _err('[trajectory]\nradius_m = 3.0\n')
    assert e.param == "trajectory.kind" and "helix" in str(e)
    e = _err('[trajectory]\nkind = "spiral"\n')
    assert e.param == "trajectory.kind" and e.line == 2 and "fourier" in str(e)
    e = _err('[trajectory]\nkind = "line"\nradius_m = 3.0\n')  # a Helix key in a Line table
    assert e.param == "trajectory.radius_m" and e.line == 3


def test_range_errors_from_the_dataclasses_and_the_core_pass_through():
    e = _err('[controller]\nkind = "pid"\nmode = "magic"\n')
    assert "controller" in str(e) and "magic" in str(e)
    e = _err('[controller]\nkind = "ii"\nk_p = -1.0\n')
    assert "k_p" in str(e)


def test_load_scenario_reads_files_and_reports_unreadable_ones(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(st.paper_scenario("ii", gains="B").to_toml())
    assert st.load_scenario(p) == st.paper_scenario("ii", gains="B")
    with pytest.raises(st.ConfigurationError, match="cannot read"):
        st.load_scenario(tmp_path / "missing.toml")
    (tmp_path / "bin.toml").write_bytes(b"name = \"\xff\"\n")
    with pytest.raises(st.ConfigurationError, match="UTF-8"):
        st.load_scenario(tmp_path / "bin.toml")


# ----------------------------------------------------------------------------- generic codec
@dataclass(frozen=True)
class _Gust:
    amplitude_m_s: float = 1.0
    axes: Tuple[float, ...] = (1.0, 0.0)


@dataclass(frozen=True)
class _Calm:
    note: str = "still"


@dataclass(frozen=True)
class _Breeze:
    speed_m_s: float = 2.0

    def to_config(self):
        return {"kind": "breeze", "speed_m_s": self.speed_m_s}


@dataclass(frozen=True)
class _Config:
    wind: Union[_Gust, _Calm, _Breeze] = field(default_factory=_Calm)
    extra: Optional[_Gust] = None
    count: int = 3


def test_codec_is_generic_over_new_dataclasses_and_registered_kinds():
    codec.register_kind(_Gust, "gust-test")
    cfg = _Config(wind=_Gust(2.5, (0.0, 1.0, 2.0)), extra=_Gust(), count=7)
    data = codec.to_data(cfg, _Config)
    assert data["wind"]["kind"] == "gust-test" and "kind" not in data["extra"]
    text = tomlw.dumps(data)
    assert codec.from_data(_Config, tomllib.loads(text)) == cfg
    assert codec.kind_of(_Calm) == "_Calm"  # unregistered: the class name
    assert codec.from_data(_Config, {"wind": {"kind": "_Calm"}}) == _Config()
    with pytest.raises(st.ConfigurationError) as e:
        codec.from_data(_Config, {"count": 2.5})
    assert e.value.param == "count"
    # a class following the to_config() convention is tagged with its "kind", unregistered
    assert codec.to_data(_Config(wind=_Breeze(3.0)), _Config)["wind"] == {"kind": "breeze", "speed_m_s": 3.0}
    assert codec.from_data(_Config, {"wind": {"kind": "breeze", "speed_m_s": 3}}).wind == _Breeze(3.0)
    with pytest.raises(ValueError, match="already registered"):
        codec.register_kind(_Calm, "gust-test")


# ----------------------------------------------------------------------------- study files
def _study_text(**parts):
    text = 'name = "s"\n[run]\nt_final_s = 2.0\nrecord_every = 100\n'
    return text + "".join(parts.values())


def test_study_files_round_trip_exactly():
    sw = Study(name="sw", scenario=st.paper_scenario("pid"), run=RunSettings(t_final_s=3.0, chunk_size=3),
               sweep={"controller.k_p[0]": [1.0, 2.0], "controller.mode": ["force", "acceleration"]})
    assert loads_study(sw.to_toml()) == sw
    mc = Study(monte_carlo=MonteCarloSpec(n=5, seed=3, spread={"mass_kg": 0.1}))
    back = loads_study(mc.to_toml())
    assert back == mc and back.plan().coords.keys() == {"plant.mass_kg"}


def test_study_file_errors_name_the_key_and_line():
    with pytest.raises(st.ConfigurationError) as e:
        loads_study(_study_text(s='[sweep]\n"controller.k_q" = [1.0]\n'), "s.toml")
    assert e.value.param == "controller.k_q" and "AdaptiveGains" in str(e.value) and "k_p" in str(e.value)
    assert e.value.line == 6 and str(e.value).startswith("s.toml: ")
    with pytest.raises(st.ConfigurationError) as e:
        loads_study(_study_text(s='[sweep]\n"plant.mass_kg" = ["heavy"]\n'))
    assert e.value.param == "sweep['plant.mass_kg'][0]" and "real number" in str(e.value) and e.value.line == 6
    with pytest.raises(st.ConfigurationError) as e:
        loads_study(_study_text())
    assert "at least one of" in str(e.value)
    with pytest.raises(st.ConfigurationError) as e:
        loads_study(_study_text(s='[monte_carlo]\nn = 3\nsed = 1\n'))
    assert (e.value.param, e.value.line) == ("monte_carlo.sed", 7)
    with pytest.raises(st.ConfigurationError) as e:
        loads_study(_study_text(s='[monte_carlo]\nn = 3\n[monte_carlo.spread]\nmass_kg = 0.1\nmas = 0.1\n'))
    assert (e.value.param, e.value.line) == ("monte_carlo.spread.mas", 9) and "AirshipParams" in str(e.value)
    with pytest.raises(st.ConfigurationError) as e:
        loads_study(_study_text(s='[monte_carlo]\nn = 3\n[outputs]\ndataset = "x.csv"\n'))
    assert e.value.param == "outputs.dataset"


def test_study_with_scenario_file_relative_to_the_study(tmp_path):
    (tmp_path / "base.toml").write_text(st.paper_scenario("ii", gains="B").to_toml())
    (tmp_path / "study.toml").write_text('scenario_file = "base.toml"\n[sweep]\n"controller.k_p" = [1.0, 2.0]\n')
    study = st.load_study(tmp_path / "study.toml")
    assert study.scenario == st.paper_scenario("ii", gains="B") and study.scenario_file == "base.toml"
    assert [s.controller.k_p for s in study.plan().scenarios] == [1.0, 2.0]


def test_writer_round_trips_any_float_and_string():
    from hypothesis import given, settings
    from hypothesis import strategies as hs

    keys = hs.text(hs.characters(blacklist_categories=("Cs",)), min_size=1, max_size=8)
    scalars = hs.one_of(hs.floats(allow_nan=False), hs.integers(-2**63, 2**63 - 1), hs.booleans(),
                        hs.text(hs.characters(blacklist_categories=("Cs",)), max_size=12))
    values = hs.recursive(scalars, lambda inner: hs.lists(inner, max_size=4), max_leaves=8)
    tables = hs.dictionaries(keys, hs.one_of(values, hs.dictionaries(keys, values, max_size=3)), max_size=5)

    @settings(max_examples=300, deadline=None)
    @given(tables)
    def check(d):
        assert tomllib.loads(tomlw.dumps(d)) == d

    check()
