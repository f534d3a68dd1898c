"""Structure of the Python layer (issue 10): a Scenario is validated by the core once, the
modules import without cycles, the controller kind is a type (registry in controllers.py),
one name per signal."""

from __future__ import annotations

import ast
import dataclasses as dc
import pickle
from pathlib import Path

import numpy as np
import pytest

import stratotrack as st
from stratotrack import _core, controllers
from stratotrack.config import scenario

PKG = Path(st.__file__).resolve().parent


class _CountingCore:
    """Stands in for the ``_core`` module seen by ``scenario.py``, counting simulator builds."""

    def __init__(self):
        self.builds = 0

    def Simulator(self, config):  # noqa: N802 (the name of the class it stands in for)
        self.builds += 1
        return _core.Simulator(config)

    def __getattr__(self, name):
        return getattr(_core, name)


def test_scenario_is_validated_by_the_core_once(monkeypatch):
    counter = _CountingCore()
    monkeypatch.setattr(scenario, "_core", counter)
    scn = st.Scenario(name="once")
    assert counter.builds == 1
    sim = st.Simulator(scn)
    res = sim.run(0.1, record_every=10)
    batch = st.run_batch([scn, scn, scn], t_final_s=0.1, record_every=10)
    assert counter.builds == 1
    assert all(r == res for r in batch)
    # a pickled scenario carries no core object; it is built again on first use, once
    back = pickle.loads(pickle.dumps(scn))
    assert back == scn and hash(back) == hash(scn) and counter.builds == 1
    assert st.Simulator(back).run(0.1, record_every=10) == res
    st.run_batch([back], t_final_s=0.1, record_every=10)
    assert counter.builds == 2


def _imports(path: Path, lazy: bool) -> set:
    """Modules of the package that ``path`` imports at module level (``lazy``: also inside
    functions)."""
    out = set()
    tree = ast.parse(path.read_text())
    for node in (ast.walk(tree) if lazy else tree.body):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                out.add(node.module.split(".")[0])
            else:
                out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and (node.module or "").startswith("stratotrack."):
            out.add(node.module.split(".")[1])
    return out


def test_no_import_cycles_between_modules():
    mods = {p.stem: p for p in PKG.glob("*.py") if p.stem not in ("__init__", "__main__")}
    graph = {m: {d for d in _imports(p, lazy=False) if d in mods and d != m} for m, p in mods.items()}
    # not even a lazy import between these two (Simulator.run_batch calls batch.run_batch)
    assert "simulator" not in _imports(mods["batch"], lazy=True)

    def visit(m, stack):
        if m in stack:
            raise AssertionError(f"import cycle: {' -> '.join(stack[stack.index(m):] + [m])}")
        for d in graph[m]:
            visit(d, stack + [m])

    for m in graph:
        visit(m, [])


def test_controller_kind_is_the_type():
    assert controllers.CONTROLLERS == {"adaptive": st.AdaptiveGains, "pid": st.PidGains, "ce": st.CEGains,
                                       "open_loop": st.OpenLoop}
    for cls in controllers.CONTROLLER_TYPES:
        assert issubclass(cls, controllers.ControllerGains)
        c = cls()
        assert c.to_config()["kind"] == cls.kind
        d = c.describe()
        assert d["kind"] == cls.kind and d["adaptive"] is cls.estimates_theta and d["label"] == c.label()
    assert st.AdaptiveGains.estimates_theta and not st.PidGains.estimates_theta
    assert st.paper_scenario("pid").controller_kind == "pid"
    with pytest.raises(st.ConfigurationError) as info:
        dc.replace(st.paper_scenario("A"), controller=controllers.ControllerGains())
    assert info.value.param == "controller"


def test_no_module_compares_controller_kind_strings():
    for p in PKG.glob("*.py"):
        text = p.read_text()
        for needle in ('== "adaptive"', '== "pid"', '!= "adaptive"', '!= "pid"', "controller_kind =="):
            assert needle not in text, (p.name, needle)


def test_one_name_per_signal():
    arrays, err, _ = _core.run(st.paper_scenario("A")._core_simulator(), st.RK4(1e-3).to_config(1), 0.01)
    assert err is None and "tau" in arrays and "raw" not in arrays
    res = st.Simulator().run(0.01, record_every=1)
    assert np.array_equal(res.tau, arrays["tau"])
