"""The layered package (issue 19): the public names of ``stratotrack`` and the old module paths.

The old flat module paths (``stratotrack.scenario``, ``stratotrack.result``, ...) stay importable
for one release: each warns with a DeprecationWarning naming its new path and gives the same
objects as the new module.
"""

import importlib
import subprocess
import sys

import pytest

import stratotrack as st

#: old path -> new path
MOVED = {
    "stratotrack.scenario": "stratotrack.config.scenario",
    "stratotrack.realism": "stratotrack.config.realism",
    "stratotrack.stratosphere": "stratotrack.config.presets",
    "stratotrack.study.codec": "stratotrack.config.codec",
    "stratotrack.study.files": "stratotrack.config.toml_files",
    "stratotrack.study.tomlw": "stratotrack.config.toml_writer",
    "stratotrack.study.paths": "stratotrack.config.paths",
    "stratotrack.simulator": "stratotrack.run.simulator",
    "stratotrack.batch": "stratotrack.run.batch",
    "stratotrack.integrators": "stratotrack.run.integrators",
    "stratotrack.result": "stratotrack.results.result",
    "stratotrack.plotting": "stratotrack.plot.figures",
    "stratotrack.realism_plots": "stratotrack.plot.realism_figures",
    "stratotrack.study.plots": "stratotrack.plot.study_figures",
    "stratotrack.paper": "stratotrack.experiments.paper",
    "stratotrack.report": "stratotrack.experiments.report",
    "stratotrack.stratosphere_study": "stratotrack.experiments.stratosphere_study",
    "stratotrack.study.cli": "stratotrack.cli_study",
}


@pytest.mark.parametrize("old", sorted(MOVED))
def test_old_module_path_warns_and_gives_the_new_objects(old):
    sys.modules.pop(old, None)
    with pytest.warns(DeprecationWarning, match=MOVED[old].replace(".", r"\.")):
        shim = importlib.import_module(old)
    new = importlib.import_module(MOVED[old])
    names = getattr(new, "__all__", None) or [n for n in vars(new) if not n.startswith("__")]
    assert names
    for name in names:
        assert getattr(shim, name) is getattr(new, name), name


def test_from_import_of_an_old_path_still_works():
    sys.modules.pop("stratotrack.scenario", None)
    with pytest.warns(DeprecationWarning):
        from stratotrack.scenario import Scenario, paper_scenario
    assert Scenario is st.Scenario and paper_scenario is st.paper_scenario


def test_old_submodule_attribute_of_the_package_warns():
    sys.modules.pop("stratotrack.batch", None)
    vars(st).pop("batch", None)  # set by an earlier import of the shim
    with pytest.warns(DeprecationWarning, match="stratotrack.run.batch"):
        assert st.batch.run_batch is st.run_batch
    with pytest.raises(AttributeError):
        st.no_such_module  # noqa: B018


def test_every_public_name_is_there():
    for name in st.__all__:
        assert getattr(st, name) is not None, name


def test_the_public_submodules_import_without_a_warning():
    mods = ("stratotrack.controllers", "stratotrack.errors", "stratotrack.study", "stratotrack.study.spec",
            "stratotrack.study.runner", "stratotrack.study.metrics", "stratotrack.study.io", "stratotrack.cli")
    code = "import " + ", ".join(mods)
    r = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
