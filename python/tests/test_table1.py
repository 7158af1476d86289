"""scripts/table1.py (over mrcs.analysis) makes docs/studies/table1/table1.md from its results.csv."""
import os
import subprocess
import sys

from conftest import ROOT


def test_table1_remakes_the_docs_table():
    docs = os.path.join(ROOT, "docs", "studies", "table1")
    run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "table1.py"), os.path.join(docs, "results.csv")],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with open(os.path.join(docs, "table1.md")) as f:
        assert run.stdout == f.read()
    assert len(run.stdout.splitlines()) == 2 + 17 + 6
