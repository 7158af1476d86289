import os
import subprocess

import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CLI = os.path.join(ROOT, "build", "mrcs")
CORNELL = os.path.join(ROOT, "scenes", "cornell_box.gltf")
# Small enough for a test, big enough that MRCS samples rows and clusters (about 1k VPLs).
SMALL = dict(width=48, area_samples=16, hemicube=[8], levels=1)


def cli_flags(flags):
    """The same flags as `mrcs render` takes them."""
    out = []
    for name, value in flags.items():
        out.append("--" + name.replace("_", "-"))
        if value is not True:
            out.append(",".join(map(str, value)) if isinstance(value, list) else str(value))
    return out


def run_cli(*args):
    return subprocess.run([CLI, *map(str, args)], capture_output=True, text=True, cwd=ROOT)


@pytest.fixture(autouse=True)
def in_root(monkeypatch):
    monkeypatch.chdir(ROOT)
