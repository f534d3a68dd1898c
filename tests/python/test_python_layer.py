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
    """Stands in for the core's ``Simulator`` class seen by ``config/scenario.py``, counting builds."""

    def __init__(self):
        self.builds = 0

    def __call__(self, config):
        self.builds += 1
        return _core.Simulator(config)


def test_scenario_is_validated_by_the_core_once(monkeypatch):
    counter = _CountingCore()
    monkeypatch.setattr(scenario, "CoreSimulator", counter)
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


def _module_name(path: Path) -> str:
    rel = path.relative_to(PKG.parent).with_suffix("")
    parts = list(rel.parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set:
    """Modules of the package that ``path`` imports, at module level or inside functions, but
    not under ``if TYPE_CHECKING:`` (type hints only)."""
    name = _module_name(path)
    package = name if path.stem == "__init__" else name.rpartition(".")[0]
    out = set()
    todo = list(ast.parse(path.read_text()).body)
    while todo:
        node = todo.pop()
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            todo.extend(node.orelse)
            continue
        todo.extend(ast.iter_child_nodes(node))
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.startswith("stratotrack"):
                out.add(mod)
                out.update(f"{mod}.{a.name}" for a in node.names)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("stratotrack"))
    return out


def test_no_import_cycles_between_modules():
    """No cycle between any two modules of the package, not even through lazy imports (the
    layers of pyproject.toml's [tool.importlinter] are checked by lint-imports in .ci/run)."""
    paths = {_module_name(p): p for p in PKG.rglob("*.py")}
    assert "stratotrack.config.scenario" in paths and "stratotrack.run.batch" in paths
    # a package's __init__ re-exports its modules: an import of a module is not one of its package
    graph = {m: {d for d in _imports(p) if d in paths and d != m and not m.startswith(d + ".")}
             for m, p in paths.items()}

    def visit(m, stack, done):
        if m in stack:
            raise AssertionError(f"import cycle: {' -> '.join(stack[stack.index(m):] + [m])}")
        if m in done:
            return
        for d in sorted(graph[m]):
            visit(d, stack + [m], done)
        done.add(m)

    done: set = set()
    for m in sorted(graph):
        if m != "stratotrack":  # the package itself imports every layer
            visit(m, [], done)


def test_controller_kind_is_the_type():
    assert controllers.CONTROLLERS == {"ii": st.AdaptiveGains, "pid": st.PidGains, "ce": st.CEGains,
                                       "open_loop": st.OpenLoop, "external": st.External, "lqr": st.LQR}
    for cls in controllers.CONTROLLER_TYPES:
        assert issubclass(cls, controllers.ControllerGains)
        c = cls()
        # the core's key; "adaptive" for ii until the binding reads "ii" (rust/python/config.rs)
        assert c.to_config()["kind"] == ("adaptive" if cls is st.AdaptiveGains else cls.kind)
        d = c.describe()
        assert d["kind"] == cls.kind and d["adaptive"] is cls.estimates_theta and d["label"] == c.label()
    assert st.AdaptiveGains.estimates_theta and not st.PidGains.estimates_theta
    assert st.paper_scenario("pid").controller_kind == "pid"
    with pytest.raises(st.ConfigurationError) as info:
        dc.replace(st.paper_scenario("ii"), controller=controllers.ControllerGains())
    assert info.value.param == "controller"


def test_no_module_compares_controller_kind_strings():
    for p in PKG.rglob("*.py"):
        text = p.read_text()
        for needle in ('== "adaptive"', '== "pid"', '!= "adaptive"', '!= "pid"', "controller_kind =="):
            assert needle not in text, (p.name, needle)


def test_one_name_per_signal():
    arrays, err, _ = _core.run(st.paper_scenario("ii")._core_simulator(), st.RK4(1e-3).to_config(1), 0.01)
    assert err is None and "tau" in arrays and "raw" not in arrays
    res = st.Simulator().run(0.01, record_every=1)
    assert np.array_equal(res.tau, arrays["tau"])
