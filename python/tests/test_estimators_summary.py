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


def test_hdr_flip_is_a_last_column_and_larger_for_a_worse_image(tmp_path):
    import json

    import numpy as np

    import mrcs
    from mrcs import analysis
    from conftest import CORNELL

    study = {"output": str(tmp_path / "out"), "defaults": {"scene": CORNELL, "width": 24, "area-samples": 8, "hemicube": 4},
             "runs": [{"id": "cornell-full", "method": "full"},
                      {"id": "cornell-c{columns}-s{mrcs-seed}", "method": "mrcs", "reference": "cornell-full", "rows": 30,
                       "row-estimator": "point", "sweep": {"columns": [5, 200], "mrcs-seed": [1, 2]}}]}
    (tmp_path / "study.json").write_text(json.dumps(study))
    mrcs.batch(tmp_path / "study.json", progress=False)
    rows = analysis.read_results(tmp_path / "out" / "results.csv")[1]
    flips = analysis.run_flips(rows, tmp_path / "out")
    assert sorted(flips) == ["cornell-c200-s1", "cornell-c200-s2", "cornell-c5-s1", "cornell-c5-s2"]
    assert max(flips["cornell-c200-s1"], flips["cornell-c200-s2"]) < min(flips["cornell-c5-s1"], flips["cornell-c5-s2"])
    plain, _ = analysis.estimators_summary(rows)
    flipped, _ = analysis.estimators_summary(rows, flips=flips)
    assert flipped[0] == plain[0] + " HDR-FLIP (mean ± std) |" and flipped[1] == plain[1] + " ---: |"
    assert [line.rsplit(" |", 2)[0] + " |" for line in flipped[2:4]] == plain[2:4]  # the other columns as they were
    assert flipped[4:] == plain[4:]
    image = np.full((8, 8, 3), 0.5, dtype=np.float32)
    assert analysis.hdr_flip(image, image) == 0
    assert 0 < analysis.hdr_flip(image * 1.1, image) < analysis.hdr_flip(image * 2.0, image)
