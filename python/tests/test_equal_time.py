"""The equal-time analysis (mrcs.equal_time, scripts/equal_time.py) end to end on a tiny study:
rendered by mrcs.batch, analysed, its errors mrcs.compare's against the mean of the two halves."""
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

import mrcs
from mrcs.analysis import equal_time
from mrcs.analysis import read_exr, report
from mrcs.analysis.results import Registry
from conftest import ROOT

STUDY = {
    "output": "../out/equal_time/cornell_box",
    "defaults": {"scene": os.path.join(ROOT, "scenes", "cornell_box.gltf"), "width": 24, "height": 16},
    "runs": [
        {"id": "ref", "method": "path", "max-bounces": 1, "spp": 256, "seed": 11},
        {"id": "ref-twin", "method": "path", "max-bounces": 1, "spp": 256, "seed": 12, "reference": "ref"},
        {"id": "path-{spp}spp", "method": "path", "max-bounces": 1, "seed": 3, "reference": "ref",
         "sweep": {"spp": [4, 16, 64]}},
        {"id": "full-as4-spp{spp}", "method": "full", "reference": "ref", "area-samples": 4, "sweep": {"spp": [1, 4]}},
        {"id": "mrcs-point-as4-spp{spp}-c{columns}", "method": "mrcs", "reference": "ref", "row-estimator": "point",
         "area-samples": 4, "sweep": {"spp": [1, 4], "columns": [10, 40]}},
        {"id": "random-as4-spp1-c{columns}", "method": "random", "reference": "ref", "area-samples": 4,
         "sweep": {"columns": [10, 40]}},
    ],
}
DOC = "# Equal time\n\n<!-- generated:verdicts -->\nold\n<!-- end:verdicts -->\n"


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    root = tmp_path_factory.mktemp("equal_time")
    for folder in ("studies", "docs"):
        (root / folder).mkdir()
    (root / "studies" / "equal_time_cornell_box.json").write_text(json.dumps(STUDY))
    (root / "docs" / "EQUAL_TIME.md").write_text(DOC)
    layout = equal_time.Layout(str(root))
    mrcs.batch(layout.study("cornell_box"), progress=False)
    return layout


def points(layout):
    with open(os.path.join(layout.docs, "cornell_box_points.csv"), newline="") as f:
        return {row["id"]: row for row in csv.DictReader(f)}


def test_the_analysis_writes_its_tables_from_the_librarys_errors(study):
    results = equal_time.analyse(study, ["cornell_box"])
    assert len(results) == 1 and results[0]["reference"]["compares_run"] > 0
    written = sorted(os.listdir(study.docs))
    assert written == ["cornell_box_crops.png", "cornell_box_error_vs_time.png", "cornell_box_points.csv",
                       "crossings.csv", "spp.csv", "summary.csv", "summary.json", "summary.md"]
    rows = points(study)
    assert len(rows) == 3 + 2 + 4 + 2 and "hdr_flip" not in rows["path-4spp"]
    # A run's error is mrcs.compare's against the mean of the reference's halves.
    folder = study.output("cornell_box")
    halves = [read_exr(os.path.join(folder, name + ".exr")) for name in ("ref", "ref-twin")]
    reference = {k: (halves[0][k] + halves[1][k]) * np.float32(0.5) for k in halves[0]}
    test = read_exr(os.path.join(folder, "full-as4-spp4.exr"))["RGB"]
    expected = mrcs.compare(test, reference["RGB"], reference["emission"])["relative_rmse"]
    assert float(rows["full-as4-spp4"]["relative_rmse"]) == pytest.approx(expected, abs=1e-6)
    assert rows["mrcs-point-as4-spp4-c40"]["full_render"] == "full-as4-spp4"
    # The edge analysis: the library's error over every compared pixel, split at the edges.
    edges = results[0]["edges"]
    full = edges["runs"]["full-as4-spp4"]
    assert full["relative_rmse"] == pytest.approx(expected, rel=1e-12)
    assert 0 < full["edge_share"] < 1 and 0 < edges["edge_pixels"] < edges["pixels_compared"]
    assert "path-64spp" in edges["runs"]
    summary = open(os.path.join(study.docs, "summary.md")).read()
    assert "| method | runs | best error" in summary and "Verdict from the numbers: " in summary
    doc = open(study.doc).read()
    assert "\nold\n" not in doc and "| Cornell box | 24x16 | %.3f%%" % (100 * results[0]["reference"]["noise"]) in doc
    # Run again: every compare comes from the caches, and the same tables.
    assert equal_time.analyse(study, ["cornell_box"])[0]["reference"]["compares_run"] == 0
    assert open(os.path.join(study.docs, "summary.md")).read() == summary


def test_a_scene_whose_outputs_are_gone_keeps_its_committed_results(study, capsys):
    # A study run scene by scene, each on a fresh machine: the scenes analysed before keep their rows.
    equal_time.analyse(study, ["cornell_box"])
    files = {name: open(os.path.join(study.docs, name)).read() for name in ("summary.md", "summary.csv")}
    doc = open(study.doc).read()
    made = json.load(open(os.path.join(study.docs, "summary.json")))["scenes"][0]["made"]
    assert made["cpu"] and made["embree"] and re.fullmatch(r"\d{4}-\d\d-\d\d", made["date"])
    assert "Its batch ran on %s on %s" % (made["date"], made["cpu"]) in files["summary.md"]
    moved = study.output("cornell_box") + ".away"
    os.rename(study.output("cornell_box"), moved)
    try:
        assert equal_time.analyse(study, ["cornell_box"]) == []
        assert "cornell_box: kept from summary.json" in capsys.readouterr().out
        for name, text in files.items():
            assert open(os.path.join(study.docs, name)).read() == text
        assert open(study.doc).read() == doc
        # A summary written before made_on() holds runs of another study: it is not kept.
        summary = json.load(open(os.path.join(study.docs, "summary.json")))
        del summary["scenes"][0]["made"]
        open(os.path.join(study.docs, "summary.json"), "w").write(json.dumps(summary))
        equal_time.analyse(study, ["cornell_box"])
        assert json.load(open(os.path.join(study.docs, "summary.json")))["scenes"] == []
    finally:
        os.rename(moved, study.output("cornell_box"))
    equal_time.analyse(study, ["cornell_box"])


def test_every_target_has_its_time_down_to_1pct(study):
    assert equal_time.TARGETS == (0.10, 0.05, 0.02, 0.01)
    # A frontier that falls to 0.5%: 1% is reached between its last two points, log-log.
    front = [SimpleNamespace(seconds=s, error=e, settings=lambda s=s: "%g s" % s)
             for s, e in ((1.0, 0.2), (2.0, 0.04), (4.0, 0.015), (8.0, 0.005))]
    times = equal_time.target_times(front, extrapolate=False)
    f = math.log(0.015 / 0.01) / math.log(0.015 / 0.005)
    assert times["t_1pct"] == pytest.approx(math.exp(math.log(4.0) + f * math.log(2.0)), rel=1e-12)
    assert times["t_1pct_settings"] == "8 s" and times["t_1pct_how"] == ""
    assert times["t_2pct"] < times["t_1pct"] and times["t_2pct_settings"] == "4 s"
    # One that stops at 1.5%: the path tracer's 1% extrapolated at 1/sqrt(t).
    times = equal_time.target_times(front[:3], extrapolate=True)
    assert times["t_1pct"] is None and times["t_1pct_how"] == "not reached"
    assert times["t_1pct_extrapolated"] == pytest.approx(4.0 * 1.5 ** 2, rel=1e-12)
    assert "t_2pct_extrapolated" not in times
    # The doc's verdict table has a column pair per target but 10%, 1% among them.
    result = {"scene": "cornell_box", "reference": {"width": 4, "height": 4, "noise": 1e-4, "floor": 1e-3},
              "methods": [dict(method="MRCS, point rows", **equal_time.target_times(front, extrapolate=False)),
                          dict(method="path tracer", **times)]}
    header, _, row = equal_time.verdict_table([result]).split("\n")
    assert header.endswith("| 1%: first there | 1%: path tracer |") and "10%" not in header
    assert row.endswith("| **MRCS, point rows**, %s s | ≈ 9 s (1/√t) |" % equal_time.tables.fmt_s(
        equal_time.target_times(front, extrapolate=False)["t_1pct"]))
    # The fixture's tables: summary.csv's and spp.csv's columns and summary.md's.
    equal_time.analyse(study, ["cornell_box"])
    with open(os.path.join(study.docs, "summary.csv"), newline="") as f:
        summary = list(csv.DictReader(f))
    assert {"t_1pct", "t_1pct_how", "t_1pct_settings", "t_1pct_extrapolated"} <= set(summary[0])
    with open(os.path.join(study.docs, "spp.csv"), newline="") as f:
        assert next(csv.reader(f))[-4:] == ["t_10pct", "t_5pct", "t_2pct", "t_1pct"]
    assert ("| time to 10% | time to 5% | time to 2% | time to 1% | best error vs full render |"
            in open(os.path.join(study.docs, "summary.md")).read())


def test_runs_sharing_a_set_are_charged_the_seconds_of_the_run_that_made_it(study):
    runs, _ = equal_time.load_study(study, "cornell_box", Registry())
    vpl_runs = [r for r in runs if r.vpl_method]
    for what, timing, charged in (("vpls", "vpls", "charged_vpls"), ("gather_points", "gather", "charged_gather")):
        makers = {r.cache_key(what): r.timings[timing] for r in vpl_runs if what not in r.reused}
        assert all(makers.values())
        assert all(getattr(r, charged) == makers[r.cache_key(what)] for r in vpl_runs)
    # One VPL set (every VPL run has --area-samples 4 and the same seed); gather points per spp.
    assert len({r.cache_key("vpls") for r in vpl_runs}) == 1
    assert len({r.cache_key("gather_points") for r in vpl_runs}) == 2
    shared = next(r for r in vpl_runs if r.id == "mrcs-point-as4-spp4-c40")
    assert shared.reused == ["scene", "vpls", "gather_points"] and shared.timings["vpls"] == 0
    assert shared.seconds == pytest.approx(shared.charged_vpls + shared.charged_gather + shared.timings["rows"] +
                                           shared.timings["clustering"] + shared.timings["columns"])


def test_a_report_without_cache_keys_is_an_error_naming_it(study, tmp_path):
    root = tmp_path / "root"
    shutil.copytree(study.root, root)
    layout = equal_time.Layout(str(root))
    report = os.path.join(layout.output("cornell_box"), "mrcs-point-as4-spp1-c10.json")
    old = json.load(open(report))
    del old["cache_keys"]
    open(report, "w").write(json.dumps(old))
    with pytest.raises(mrcs.analysis.ReportError, match="^%s: made before cache_keys; rerun with this build$" % re.escape(report)):
        equal_time.analyse(layout, ["cornell_box"])
    run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "equal_time.py"), "analyse", "cornell_box",
                          "--root", str(root), "--study", "thumbnails"], capture_output=True, text=True)
    assert run.returncode == 1
    assert run.stderr == "equal_time.py: error: %s: made before cache_keys; rerun with this build\n" % report


def test_hdr_flip_is_an_extra_column(study):
    before = points(study) if os.path.exists(os.path.join(study.docs, "cornell_box_points.csv")) else None
    run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "equal_time.py"), "analyse", "cornell_box",
                          "--root", study.root, "--study", "thumbnails", "--hdr-flip"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    rows = points(study)
    flips = {i: float(r["hdr_flip"]) for i, r in rows.items()}
    assert all(0 < f < 1 for f in flips.values())
    assert flips["path-64spp"] < flips["path-4spp"]  # more samples, closer to the reference
    if before:  # the other columns as they were
        assert all({k: v for k, v in rows[i].items() if k != "hdr_flip"} == before[i] for i in rows)
    with open(os.path.join(study.docs, "summary.csv"), newline="") as f:
        summary = list(csv.DictReader(f))
    assert all(math.isfinite(float(r["best_hdr_flip"])) for r in summary)
    assert "HDR-FLIP of the best error's run |" in open(os.path.join(study.docs, "summary.md")).read()


# The large study's analysis (issue 17): whole images against a sparse reference, with --edge-spp
# variants, and the scaling study beside the Cornell box's.
SPARSE = {
    "output": "../out/equal_time_large/cornell_box",
    "defaults": {"scene": os.path.join(ROOT, "scenes", "cornell_box.gltf"), "width": 32, "height": 24, "max-bounces": 1},
    "runs": [
        {"id": "ref", "method": "path", "pixels": 96, "pixel-seed": 5, "spp": 1024, "seed": 11},
        {"id": "ref-twin", "method": "path", "pixels": 96, "pixel-seed": 5, "spp": 1024, "seed": 12, "reference": "ref"},
        {"id": "path-{spp}spp", "method": "path", "seed": 3, "reference": "ref", "sweep": {"spp": [4, 16]}},
        {"id": "full-as4-spp1", "method": "full", "reference": "ref", "area-samples": 4},
        {"id": "full-as4-spp1-edge4", "method": "full", "reference": "ref", "area-samples": 4, "edge-spp": 4},
        {"id": "mrcs-point-as4-spp1-edge4-c10", "method": "mrcs", "reference": "ref", "row-estimator": "point",
         "area-samples": 4, "edge-spp": 4, "columns": 10},
        {"id": "lightslice-point-as4-spp1-c10", "method": "lightslice", "reference": "ref", "row-estimator": "point",
         "area-samples": 4, "columns": 10, "slices": 8},
        # A progressive run (docs/DESIGN.md section 17), a single render whose VPL set has the key of the
        # progressive run's first pass (and is made anew: a pass's set is not kept), and the full render of
        # the same passes.
        {"id": "mrcs-point-as4-jitter-p3", "method": "mrcs", "reference": "ref", "row-estimator": "point",
         "area-samples": 4, "columns": 10, "jitter": True, "passes": 3, "seed": 101},
        {"id": "mrcs-point-as4-jitter-c10", "method": "mrcs", "reference": "ref", "row-estimator": "point",
         "area-samples": 4, "columns": 10, "jitter": True, "seed": 101},
        {"id": "full-as4-jitter-p3", "method": "full", "reference": "ref", "area-samples": 4, "jitter": True,
         "passes": 3, "seed": 101},
    ],
}
SCALES = {
    "output": "../out/equal_time_large/scaling",
    "defaults": {"scene": os.path.join(ROOT, "scenes", "cornell_box.gltf"), "max-bounces": 1},
    "runs": [{"id": "full-as4-spp1-w%d" % w, "method": "full", "area-samples": 4, "width": w, "height": w * 3 // 4}
             for w in (16, 64)],
}
LARGE_DOC = DOC + "\n<!-- generated:large:scaling -->\nold\n<!-- end:large:scaling -->\n" \
                  "<!-- generated:large:verdicts -->\nold\n<!-- end:large:verdicts -->\n"


@pytest.fixture(scope="module")
def large(tmp_path_factory):
    root = tmp_path_factory.mktemp("equal_time_large")
    for folder in ("studies", "docs"):
        (root / folder).mkdir()
    (root / "studies" / "equal_time_large_cornell_box.json").write_text(json.dumps(SPARSE))
    (root / "studies" / "equal_time_large_scaling.json").write_text(json.dumps(SCALES))
    (root / "docs" / "EQUAL_TIME.md").write_text(LARGE_DOC)
    layout = equal_time.Layout(str(root), "large")
    for study in ("cornell_box", "scaling"):
        mrcs.batch(layout.study(study), progress=False)
    return layout


def test_the_large_study_measures_whole_images_on_the_sparse_references_pixels(large):
    result = equal_time.analyse(large, ["cornell_box"])[0]
    assert result["reference"]["sparse"] and result["reference"]["pixels_sampled"] == 96
    assert result["edges"] is None and result["spp"] == []  # edges need a whole reference; every run at spp 1
    rows = points(large)
    folder = large.output("cornell_box")
    halves = [read_exr(os.path.join(folder, name + ".exr")) for name in ("ref", "ref-twin")]
    reference = {k: (halves[0][k] + halves[1][k]) * np.float32(0.5) for k in halves[0]}
    for run in ("full-as4-spp1-edge4", "mrcs-point-as4-spp1-edge4-c10", "path-16spp"):
        test = read_exr(os.path.join(folder, run + ".exr"))["RGB"]
        expected = mrcs.compare(test, reference["RGB"], reference["emission"], sampled=reference["sampled"])
        assert expected["pixels_compared"] <= 96
        assert float(rows[run]["relative_rmse"]) == pytest.approx(expected["relative_rmse"], abs=1e-6)
        assert float(rows[run]["relative_rmse_se"]) == pytest.approx(expected["relative_rmse_se"], abs=1e-6)
    assert rows["full-as4-spp1-edge4"]["method"] == "full VPL render, --edge-spp"
    assert rows["full-as4-spp1-edge4"]["edge-spp"] == "4" and rows["full-as4-spp1"]["edge-spp"] == "0"
    assert rows["mrcs-point-as4-spp1-edge4-c10"]["full_render"] == "full-as4-spp1-edge4"
    assert rows["lightslice-point-as4-spp1-c10"]["method"] == "LightSlice, point rows"
    summary = open(os.path.join(large.docs, "summary.md")).read()
    assert "the reference is sparse" in summary and "--pixels 96 --pixel-seed 5" in summary and " ± " in summary
    doc = open(large.doc).read()
    assert "\nold\n<!-- end:verdicts -->" in doc  # the thumbnails' block is the other study's
    verdicts = doc.split("<!-- generated:large:verdicts -->")[1].split("<!-- end:large:verdicts -->")[0]
    assert "| Cornell box | 32x24 | %.3f%%" % (100 * result["reference"]["noise"]) in verdicts


def test_a_progressive_run_is_a_curve_of_its_own_a_point_after_each_pass(large):
    result = equal_time.analyse(large, ["cornell_box"])[0]
    rows = points(large)
    folder = large.output("cornell_box")
    run = "mrcs-point-as4-jitter-p3"
    report = json.load(open(os.path.join(folder, run + ".json")))
    per_pass = report["passes"]["per_pass"]
    batch = {r["id"]: r for r in json.load(open(os.path.join(folder, "results.json")))}
    # The data it builds on: the report's last pass is the batch's error, against ref.
    assert per_pass[-1]["error"]["relative_rmse"] == batch[run]["relative_rmse"]
    with open(os.path.join(large.docs, "cornell_box_passes.csv"), newline="") as f:
        passes = [r for r in csv.DictReader(f) if r["id"] == run]
    assert [r["pass"] for r in passes] == ["1", "2", "3"]
    # Seconds: its charged seconds (its own timings: no other run's VPL set, although the single render
    # has its first pass's key, nor is it charged to that render) in proportion to its passes' own.
    t = report["timings"]
    single = json.load(open(os.path.join(folder, "mrcs-point-as4-jitter-c10.json")))
    assert single["cache_keys"]["vpls"] == report["cache_keys"]["vpls"] and "vpls" not in single["reused"]
    charged = {r.id: r for r in equal_time.load_study(large, "cornell_box", Registry())[0]}
    assert t["vpls"] != single["timings"]["vpls"]  # three passes' sets against one
    assert charged[run].charged_vpls == t["vpls"] and charged[run].charged_gather == t["gather"]
    assert charged["mrcs-point-as4-jitter-c10"].charged_vpls == single["timings"]["vpls"]
    seconds = t["vpls"] + t["gather"] + t["rows"] + t["clustering"] + t["columns"]
    assert float(rows[run]["seconds"]) == pytest.approx(seconds, abs=1e-4)
    so_far = np.cumsum([p["seconds"] for p in per_pass])
    assert [float(r["seconds"]) for r in passes] == pytest.approx(list(seconds * so_far / so_far[-1]), abs=1e-4)
    assert passes[-1]["seconds"] == rows[run]["seconds"]
    # Errors: the last pass's is its compare against the merged reference; the others the report's
    # against ref less that half's noise.
    assert passes[-1]["relative_rmse"] == rows[run]["relative_rmse"]
    twin = batch["ref-twin"]["relative_rmse"]
    for r, stats in zip(passes, per_pass):
        e_half = stats["error"]["relative_rmse"]
        assert float(r["relative_rmse_vs_ref_half"]) == pytest.approx(e_half, abs=1e-6)
        se = stats["relative_standard_error"]
        assert r["relative_standard_error"] == ("" if se is None else "%.6f" % se)
    for r, stats in zip(passes[:2], per_pass):
        expected = math.sqrt(max(stats["error"]["relative_rmse"] ** 2 - twin ** 2 / 4, 0.0))
        assert float(r["relative_rmse"]) == pytest.approx(expected, abs=1e-6)
    assert per_pass[0]["relative_standard_error"] is None and per_pass[1]["relative_standard_error"] > 0
    raw = [float(r["relative_rmse"]) for r in passes]
    assert [float(r["relative_rmse_settled"]) for r in passes] == pytest.approx([max(raw[k:]) for k in range(3)],
                                                                               abs=1e-6)
    # Its own label, a method of the tables whose frontier starts at its first pass; a single render's
    # label as before.
    label = "MRCS, point rows, --passes"
    assert rows[run]["method"] == label and rows["mrcs-point-as4-jitter-c10"]["method"] == "MRCS, point rows"
    assert rows["full-as4-jitter-p3"]["method"] == "full VPL render, --passes"
    with open(os.path.join(large.docs, "summary.csv"), newline="") as f:
        summary = {r["method"]: r for r in csv.DictReader(f)}
    assert summary[label]["runs"] == "1" and "t_1pct" in summary[label]
    assert float(summary[label]["fastest_seconds"]) == pytest.approx(float(passes[0]["seconds"]), abs=1e-4)
    assert summary[label]["best_settings"].endswith(" of 3 passes")
    # Against the full render of the very same passes only.
    assert rows[run]["full_render"] == "full-as4-jitter-p3" and rows["mrcs-point-as4-jitter-c10"]["full_render"] == ""
    (progressive,) = [p for p in result["progressive"] if p["run"] == run]
    assert progressive["passes"] == 3
    assert progressive["relative_standard_error"] == per_pass[-1]["relative_standard_error"]
    assert "%s `%s`, 3 passes of " % (label, run) in open(os.path.join(large.docs, "summary.md")).read()


def test_a_progressive_curve_reaches_a_target_once_it_stays_under_it():
    # A lucky pass dips under 1%, and the curve climbs back: it is read at the worst of what follows.
    class Progressive:
        reference, report_path, seconds = "ref", "run.json", 5.0

        def __init__(self, errors):
            self.per_pass = [{"seconds": 1.0, "error": {"relative_rmse": e}} for e in errors]
            self.error = errors[-1]

        def after_pass(self, k, seconds, error):
            return SimpleNamespace(pass_number=k, seconds=seconds, error=error)

    curve = equal_time.pass_points(Progressive([0.05, 0.03, 0.008, 0.02, 0.015]), twin_error=0.0)
    assert [p.pass_error for p in curve] == pytest.approx([0.05, 0.03, 0.008, 0.02, 0.015])
    assert [p.error for p in curve] == pytest.approx([0.05, 0.03, 0.02, 0.02, 0.015])
    assert [p.seconds for p in curve[:-1]] == pytest.approx([1.0, 2.0, 3.0, 4.0])


def test_a_progressive_run_the_analysis_cannot_measure_is_an_error_naming_it(large, tmp_path):
    def broken(name, path, edit):
        root = tmp_path / name
        shutil.copytree(large.root, root)
        layout = equal_time.Layout(str(root), "large")
        path = os.path.join(layout.output("cornell_box"), path)
        data = json.load(open(path))
        edit(data)
        open(path, "w").write(json.dumps(data))
        return layout, os.path.join(layout.output("cornell_box"), "mrcs-point-as4-jitter-p3.json")

    def against_a_path_run(rows):
        next(r for r in rows if r["id"] == "mrcs-point-as4-jitter-p3")["reference"] = "path-16spp"

    layout, report = broken("reference", "results.json", against_a_path_run)
    with pytest.raises(mrcs.analysis.ReportError, match="^%s: a progressive run's passes are measured against one "
                       "half of the reference; its reference is 'path-16spp', not ref$" % re.escape(report)):
        equal_time.analyse(layout, ["cornell_box"])
    # Without a reference, its passes have no errors.
    layout, report = broken("no_errors", "mrcs-point-as4-jitter-p3.json",
                            lambda r: r["passes"]["per_pass"][1].pop("error"))
    with pytest.raises(mrcs.analysis.ReportError, match="^%s: a progressive run without its passes' errors; give it "
                       "a reference$" % re.escape(report)):
        equal_time.analyse(layout, ["cornell_box"])
    # Resumed (docs/DESIGN.md section 17): its timings are those of its last passes alone.
    layout, report = broken("resumed", "mrcs-point-as4-jitter-p3.json",
                            lambda r: r["passes"].update(resumed_from="old.exr"))
    with pytest.raises(mrcs.analysis.ReportError, match="^%s: resumed from old.exr, whose passes' seconds it has "
                       "not; render it anew$" % re.escape(report)):
        equal_time.analyse(layout, ["cornell_box"])


def test_the_scaling_table_fits_seconds_against_pixels(large):
    equal_time.analyse(large, ["cornell_box"])
    with open(os.path.join(large.docs, "scaling.csv"), newline="") as f:
        (row,) = list(csv.DictReader(f))
    assert row["run"] == "full-as4-spp1" and row["pixels"] == "192 768 3072"
    seconds = [float(s) for s in row["seconds"].split()]
    assert float(row["exponent"]) == pytest.approx(np.polyfit(np.log([192, 768, 3072]), np.log(seconds), 1)[0],
                                                   abs=1e-3)
    doc = open(large.doc).read()
    assert "| full VPL render | " in doc.split("<!-- generated:large:scaling -->")[1]


def test_the_doc_has_the_blocks_the_analysis_writes_and_no_other():
    doc = open(os.path.join(ROOT, "docs", "EQUAL_TIME.md")).read()
    written = {equal_time.Layout(ROOT, study).block(name) for study in equal_time.STUDIES for name in equal_time.DOC_BLOCKS}
    blocks = re.findall(r"^<!-- generated:(\S+) -->$", doc, re.M)
    assert blocks and set(blocks) <= written
    # Each marker once: the analysis replaces what follows a block's first marker, a mention in the prose too.
    assert all(doc.count("<!-- generated:%s -->" % b) == 1 and doc.count("<!-- end:%s -->" % b) == 1 for b in blocks)
    large = equal_time.Layout(ROOT, "large")  # the study scripts/equal_time.py runs by default
    assert {large.block(name) for name in equal_time.DOC_BLOCKS} <= set(blocks)


def test_the_report_command_writes_each_scenes_page_with_its_plots(study):
    equal_time.analyse(study, ["cornell_box"])  # the plots the page shows
    run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "equal_time.py"), "report", "cornell_box",
                          "--root", study.root, "--study", "thumbnails"], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    index = os.path.join(study.docs, "report", "cornell_box", "index.html")
    assert run.stdout.strip() == index
    page = json.loads(open(index).read().split('id="report-data">')[1].split("</script>")[0])
    assert page["plots"] == ["plots/extra-0-cornell_box_error_vs_time.png", "plots/extra-1-cornell_box_crops.png"]
    (scene,) = page["scenes"]
    assert scene["base"]["id"] == "ref" and len(scene["runs"]) == len(mrcs.batch(study.study("cornell_box"))) - 1
    # The images: each method's crop run, the path tracer's slowest; not the reference's twin.
    chosen = json.load(open(os.path.join(study.docs, "summary.json")))["scenes"][0]["page"]
    crops = [c["run"] for c in json.load(open(os.path.join(study.docs, "summary.json")))["scenes"][0]["crops"]]
    assert chosen["runs"] == list(dict.fromkeys(crops + ["path-64spp"]))
    assert {r["id"] for r in scene["runs"] if r["image"]} == set(chosen["runs"])
    assert chosen["why"] in scene["cap_note"]
    with pytest.raises(ValueError, match="no run nope to show"):
        report(study.study("cornell_box"), os.path.join(study.docs, "nope"), shown=(["nope"], "why"))


def test_a_progressive_curve_has_its_methods_colour_bias_compensated_or_not():
    from mrcs.analysis.plots import colour
    for method in equal_time.METHODS[1:]:
        assert colour(method + " + bias comp., --passes") == colour(method) == colour(method + ", --edge-spp")
    # Beside a sweep of its own, a bias-compensated run keeps its variant's colour.
    assert colour("MRCS, block rows + bias comp.") != colour("MRCS, block rows")
