"""The module as a Python user expects it: its public names are __all__, its version the build's."""
import importlib.metadata
import re
import types

import mrcs
from conftest import ROOT, run_cli


def test_the_public_names_are_all_and_only_those_of_all():
    public = {name for name in dir(mrcs) if not name.startswith("_")}
    submodules = {name for name in public if isinstance(getattr(mrcs, name), types.ModuleType)}
    assert submodules <= {"analysis"}, "modules leaked into the namespace: %s" % (submodules - {"analysis"})
    assert public - submodules == set(mrcs.__all__)
    assert len(mrcs.__all__) == len(set(mrcs.__all__))


def test_the_version_is_the_projects_as_the_build_and_the_command_line_have_it():
    with open(ROOT + "/CMakeLists.txt") as f:
        project = re.search(r"project\(mrcs VERSION ([0-9.]+)", f.read()).group(1)
    assert mrcs.__version__ == project == importlib.metadata.version("mrcs")
    assert run_cli("--version").stdout.splitlines()[0] == "mrcs " + project
