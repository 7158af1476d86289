"""scripts/estimators_summary.py (over mrcs.analysis) remakes docs/studies/estimators/summary.md."""
import os
import subprocess
import sys

from conftest import ROOT


def test_estimators_summary_remakes_the_docs(tmp_path):
    docs = os.path.join(ROOT, "docs", "studies", "estimators")
    run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "estimators_summary.py"),
                          os.path.join(docs, "results.csv"), "--out", str(tmp_path)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with open(os.path.join(docs, "summary.md")) as f:
        assert (tmp_path / "summary.md").read_text() == f.read()
    plots = sorted(p.name for p in tmp_path.iterdir() if p.suffix == ".png")
    assert plots == ["error_vs_time_cornell.png", "error_vs_time_holes.png"]
