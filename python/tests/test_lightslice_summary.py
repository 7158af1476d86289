"""scripts/lightslice_summary.py (over mrcs.analysis) remakes docs/studies/lightslice/summary.md."""
import os
import subprocess
import sys

from conftest import ROOT


def test_lightslice_summary_remakes_the_docs():
    docs = os.path.join(ROOT, "docs", "studies", "lightslice")
    run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "lightslice_summary.py"),
                          os.path.join(docs, "results.csv")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with open(os.path.join(docs, "summary.md")) as f:
        assert run.stdout == f.read()
