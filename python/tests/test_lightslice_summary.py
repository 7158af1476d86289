"""scripts/lightslice_summary.py (over mrcs.analysis) remakes docs/studies/lightslice/summary.md, and
its comparison at equal cost interpolates as it says."""
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from mrcs import analysis


def test_lightslice_summary_remakes_the_docs(tmp_path):
    docs = os.path.join(ROOT, "docs", "studies", "lightslice")
    run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "lightslice_summary.py"),
                          os.path.join(docs, "results.csv"), "--timings", os.path.join(docs, "timings.csv"),
                          "--flips", os.path.join(docs, "flips.csv"),
                          "--out", str(tmp_path)], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with open(os.path.join(docs, "summary.md")) as f:
        assert (tmp_path / "summary.md").read_text() == f.read()
    scenes = ["atrium", "cornell", "holes", "office", "sunroom"]
    assert sorted(p.name for p in tmp_path.iterdir() if p.suffix == ".png") == sorted(
        ["error_vs_rays_%s.png" % s for s in scenes] + ["error_vs_time_%s.png" % s for s in scenes])


def test_error_at_is_exact_on_a_power_law_and_none_outside():
    # error = 3 cost^-1/2, std = cost^-1: log-log interpolation between any two points is exact.
    points = [(c, 3 * c ** -0.5, 1 / c) for c in (100.0, 400.0, 1600.0)]
    mean, std = analysis.error_at(points, 800.0)
    assert mean == pytest.approx(3 * 800 ** -0.5, rel=1e-12)
    assert std == pytest.approx(1 / 800, rel=1e-12)
    assert analysis.error_at(points, 100.0)[0] == pytest.approx(0.3)
    assert analysis.error_at(points, 99.0) is None
    assert analysis.error_at(points, 1601.0) is None


def test_at_equal_cost_pairs_each_measured_point_with_the_other_curve_at_its_cost():
    # curves as estimators_summary makes them: (order, seconds, rays, mean, std, runs, setting)
    curves = {("s", "a"): [(1, 1.0, 200.0, 0.10, 0.01, 16, "1"), (2, 2.0, 5000.0, 0.05, 0.01, 16, "2")],
              ("s", "b"): [(1, 1.0, 100.0, 0.20, 0.02, 16, "1"), (2, 4.0, 1000.0, 0.02, 0.002, 16, "2")]}
    rows = analysis.at_equal_cost(curves, "s", "a", "b", 2)
    assert rows[0][:4] == (1, 200.0, 0.10, 0.01)
    assert rows[0][4][0] == pytest.approx(0.2 * (200 / 100) ** -1)  # b: error = 20 / rays
    assert rows[1][4] is None  # 5000 rays is past b's last point
