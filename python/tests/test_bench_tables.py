"""scripts/bench_tables.py (over mrcs.analysis) makes docs/BENCHMARKS.md's per-ISA tables from the
committed bench JSONs, and demo.sh's summary line adds up what it says."""
import glob
import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from mrcs import analysis


def test_the_per_isa_tables_come_from_the_committed_jsons_and_agree_with_the_doc():
    bench = os.path.join(ROOT, "docs", "bench")
    run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "bench_tables.py"), bench],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    with open(os.path.join(ROOT, "docs", "BENCHMARKS.md")) as f:
        doc = f.read()
    full = sorted(glob.glob(os.path.join(bench, "full-*.json")))
    assert len(full) == 6
    for path in full:
        r = json.load(open(path))
        cells = "%.2f | %.2f | %.1f%%" % (r["full_render"]["mrays_per_s"], r["raw_embree"]["mrays_per_s"],
                                          100 * r["fraction_of_raw"])
        assert sum(cells in line for line in lines) == 1, path
        # The doc's row for this ISA and width has the same three numbers (it may set them in bold).
        assert cells in doc.replace("**", ""), path
    assert sum(line.startswith("| AMD EPYC") for line in lines) == 6 + 2  # and the two MRCS rows


def test_demo_summary_is_the_renders_own_seconds_and_their_ratio():
    full = {"timings": {"rows": 0.0, "clustering": 0.0, "columns": 12.0, "load": 5.0}}
    mrcs = {"timings": {"rows": 0.5, "clustering": 0.25, "columns": 1.25, "vpls": 3.0}}
    assert analysis.render_seconds(mrcs) == pytest.approx(2.0)
    assert analysis.demo_summary(full, mrcs) == (
        "render seconds: full 12.00, MRCS 2.00 (rows 0.50, clustering 0.25, columns 1.25): 6.0x faster")
