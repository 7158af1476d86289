"""examples/error_analysis.py runs, prints its table and draws its plot."""
import os
import subprocess
import sys

from conftest import ROOT


def test_error_analysis_example(tmp_path):
    plot = tmp_path / "plot.png"
    run = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "error_analysis.py"), str(plot)],
                         capture_output=True, text=True, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert "VPLs: relative RMSE" in lines[0]
    rows = {line[:18].strip(): [float(v) for v in line[18:].replace("±", " ").split()[::2]] for line in lines[2:]}
    assert sorted(rows) == ["MRCS, block rows", "MRCS, point rows", "random"]
    for name, means in rows.items():
        assert len(means) == 3 and all(m > 0 for m in means), name
        assert means[2] < means[0], f"{name}: more columns, no less error"
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
