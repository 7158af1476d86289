"""Tests scripts/plot_study.py (over mrcs.analysis) on a synthetic results.csv."""
import csv
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts", "plot_study.py")
COLUMNS = ["id", "method", "rows", "mrcs-seed", "scene", "vpls", "relative_rmse", "time_total"]
METHODS = ["mrcs", "lightcuts"]
ROWS = [400, 25, 100]  # not in numeric (nor text) order
SEEDS = [1, 2, 3]


def rmse(method, rows, seed):
    """Known, distinct values with a non-zero spread over the seeds."""
    return (1.0 if method == "mrcs" else 2.0) / rows ** 0.5 * (1 + 0.1 * seed ** 2)


class PlotStudyTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = self.tmp.name
        self.results = os.path.join(self.dir, "results.csv")
        with open(self.results, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(COLUMNS)
            for method in METHODS:
                for rows in ROWS:
                    for seed in SEEDS:
                        w.writerow(["%s_%d_%d" % (method, rows, seed), method, rows, seed,
                                    "cornell box.gltf", 1000, repr(rmse(method, rows, seed)),
                                    0.5])
            w.writerow(["full", "full", "", "", "cornell box.gltf", 1000, "", 2.0])  # skipped

    def tearDown(self):
        self.tmp.cleanup()

    def run_script(self, *args):
        return subprocess.run([sys.executable, SCRIPT, self.results] + list(args),
                              capture_output=True, text=True)

    def plot(self, *args):
        """Runs the script, checks the PNG, returns the --csv-out rows."""
        png, points = os.path.join(self.dir, "plot.png"), os.path.join(self.dir, "points.csv")
        r = self.run_script("-o", png, "--csv-out", points, *args)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(png, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        self.assertEqual([n for n in os.listdir(self.dir) if n.startswith(".tmp")], [])
        with open(points, newline="") as f:
            return list(csv.DictReader(f))

    def test_means_and_stds(self):
        points = self.plot("--x", "rows", "--y", "relative_rmse", "--group", "method", "--log")
        self.assertEqual(len(points), len(METHODS) * len(ROWS))
        for method in METHODS:
            mine = [p for p in points if p["method"] == method]
            self.assertEqual([float(p["rows"]) for p in mine], sorted(ROWS))
            for p in mine:
                ys = np.array([rmse(method, int(float(p["rows"])), s) for s in SEEDS])
                self.assertEqual(float(p["mean"]), ys.mean())
                self.assertEqual(float(p["std"]), ys.std(ddof=1))
                self.assertEqual(p["n"], str(len(SEEDS)))

    def test_skips_empty_cells(self):
        r = self.run_script("--x", "rows", "--y", "relative_rmse",
                            "-o", os.path.join(self.dir, "plot.png"))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("skipped 1 of 19 rows", r.stderr)

    def test_group_by_several_keys(self):
        points = self.plot("--x", "rows", "--y", "relative_rmse", "--group", "method,mrcs-seed")
        self.assertEqual(len(points), len(METHODS) * len(ROWS) * len(SEEDS))
        self.assertTrue(all(p["n"] == "1" and p["std"] == "" for p in points))
        again = self.plot("--x", "rows", "--y", "relative_rmse",
                          "--group", "method", "--group", "mrcs-seed")
        self.assertEqual(again, points)

    def test_filter(self):
        points = self.plot("--x", "rows", "--y", "relative_rmse", "--group", "method",
                           "--filter", "method=lightcuts", "--filter", "mrcs-seed=2")
        self.assertEqual([p["method"] for p in points], ["lightcuts"] * len(ROWS))
        for p in points:
            self.assertEqual(float(p["mean"]), rmse("lightcuts", int(float(p["rows"])), 2))
            self.assertEqual(p["n"], "1")
        points = self.plot("--x", "rows", "--y", "relative_rmse", "--filter", "rows=100.0")
        self.assertEqual([(p["rows"], p["n"]) for p in points], [("100.0", "6")])

    def test_unknown_key(self):
        r = self.run_script("--x", "rows", "--y", "nope", "-o", os.path.join(self.dir, "p.png"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("nope", r.stderr)
        for column in COLUMNS:
            self.assertIn(column, r.stderr)

    def test_non_numeric(self):
        r = self.run_script("--x", "rows", "--y", "scene", "-o", os.path.join(self.dir, "p.png"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("'scene' is not numeric", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.dir, "p.png")))

    def test_nothing_left(self):
        r = self.run_script("--x", "rows", "--y", "relative_rmse", "--filter", "method=none",
                            "-o", os.path.join(self.dir, "p.png"))
        self.assertEqual(r.returncode, 2)
        self.assertIn("nothing to plot", r.stderr)
