"""The roughness study (issue 26: studies/glossy.json, mrcs.analysis.glossy, scripts/glossy_study.py)
end to end on a tiny copy of the study: two of its roughnesses, the same run ids and scenes, 24x24;
its numbers mrcs.compare's on the batch's EXRs."""
import csv
import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

import mrcs
from mrcs.analysis import glossy, pyplot, read_exr, study_output
from conftest import ROOT

STUDY = os.path.join(ROOT, "studies", "glossy.json")
TESTED = (0.05, 1.0)  # the first and last roughness: both rows of pictures.png that the copy has
REFERENCE_RUNS = ("path", "full", "full-diffuse", "full-bc", "full-diffuse-bc")
# Each method's run -> the full render it is measured against (that of its VPLs).
METHOD_RUNS = dict([(k, "full") for k in ("mrcs-point", "mrcs-block", "random", "lightcuts", "lightslice-point",
                                          "lightslice-block")] +
                   [(k + "-diffuse", "full-diffuse") for k in ("mrcs-point", "mrcs-block", "lightcuts", "lightslice-block")])


def tiny(study):
    """The study at 24x24 with tiny sample counts, its scenes as absolute paths, only TESTED's runs."""
    runs = []
    for run in study["runs"]:
        if glossy.kind_and_roughness(run["id"])[1] not in TESTED:
            continue
        run = dict(run, scene=os.path.normpath(os.path.join(ROOT, "studies", run["scene"])))
        if "pixels" in run:  # the sparse reference's halves
            run.update(pixels=96, spp=256)
        elif run["method"] == "path":
            run["spp"] = 8
        if "columns" in run:
            run["columns"] = 10
        if run["method"] == "lightslice":
            run["slices"] = 8
        runs.append(run)
    return dict(study, runs=runs, defaults=dict(study["defaults"], width=24, height=24, **{"area-samples": 4}))


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    root = tmp_path_factory.mktemp("glossy")
    (root / "studies").mkdir()
    with open(STUDY) as f:
        (root / "studies" / "glossy.json").write_text(json.dumps(tiny(json.load(f))))
    layout = glossy.Layout(str(root))
    mrcs.batch(layout.study, progress=False)
    return layout


def summary(layout):
    with open(os.path.join(layout.docs, "summary.csv"), newline="") as f:
        return {row["id"]: row for row in csv.DictReader(f)}


def exr(layout, run_id):
    return read_exr(os.path.join(study_output(layout.study), run_id + ".exr"))


def test_the_study_file_has_every_run_at_every_roughness():
    with open(STUDY) as f:
        study = json.load(f)
    assert study["defaults"]["materials"] == "gltf"  # every other study pins lambert
    runs = {r["id"]: r for r in study["runs"]}
    assert len(runs) == len(study["runs"]) == 17 * 5
    for roughness in (0.05, 0.1, 0.25, 0.5, 1.0):
        def run(kind):
            return runs["%s-r%g" % (kind, roughness)]

        ref, twin = run("ref"), run("ref-twin")
        assert ref["pixels"] == twin["pixels"] == 1024 and ref["spp"] == twin["spp"] == 50000
        assert (ref["seed"], twin["seed"], twin["reference"]) == (11, 12, ref["id"]) and "reference" not in ref
        for kind in REFERENCE_RUNS:
            assert run(kind)["reference"] == ref["id"]
        assert run("full-diffuse")["vpl-emission"] == run("full-diffuse-bc")["vpl-emission"] == "diffuse"
        assert run("full-bc")["bias-compensation"] and run("full-diffuse-bc")["bias-compensation"]
        for kind, full in METHOD_RUNS.items():
            assert run(kind)["reference"] == run(full)["id"]
            assert run(kind).get("vpl-emission", "brdf") == run(full).get("vpl-emission", "brdf")  # its VPLs
        # Every VPL run samples edges as the box-filtered reference does: no edge aliasing in its error.
        assert all(run(kind)["edge-spp"] == 8 for kind in REFERENCE_RUNS + tuple(METHOD_RUNS) if kind != "path")
        scenes = {run(kind)["scene"] for kind in ("ref", "ref-twin") + REFERENCE_RUNS + tuple(METHOD_RUNS)}
        assert scenes == {"../scenes/roughness/glossy_cornell_r%g.gltf" % roughness}
        assert os.path.exists(os.path.join(ROOT, "studies", scenes.pop()))
    # The analysis reads every kind of run the study has, and no other.
    assert {glossy.kind_and_roughness(i)[0] for i in runs} == set(glossy.KINDS)


def test_every_error_is_mrcs_compare_on_the_batchs_images(study):
    result = glossy.analyse(study)
    assert [r["roughness"] for r in result["roughness"]] == list(TESTED) and result["compares_run"] == 2 * 5
    rows = summary(study)
    for res in result["roughness"]:
        r = res["roughness"]
        ref, twin = exr(study, "ref-r%g" % r), exr(study, "ref-twin-r%g" % r)
        # The reference's noise: half the relative RMSE of one half against the other, on its sampled pixels.
        halves = mrcs.compare(twin["RGB"], ref["RGB"], ref["emission"], sampled=ref["sampled"])
        assert halves["pixels_compared"] <= 96
        assert res["noise"] == pytest.approx(halves["relative_rmse"] / 2, rel=1e-12)
        # The full renders and the path tracer against the mean of the halves, on the sampled pixels.
        merged = {k: (ref[k] + twin[k]) * np.float32(0.5) for k in ref}
        for kind in REFERENCE_RUNS:
            run_id = "%s-r%g" % (kind, r)
            expected = mrcs.compare(exr(study, run_id)["RGB"], merged["RGB"], merged["emission"],
                                    sampled=merged["sampled"])
            assert float(rows[run_id]["relative_rmse"]) == pytest.approx(expected["relative_rmse"], rel=1e-5)
            assert float(rows[run_id]["relative_rmse_se"]) == pytest.approx(expected["relative_rmse_se"], rel=1e-5)
            assert rows[run_id]["against"] == "mean of ref-r%g and ref-twin-r%g" % (r, r)
        # Each method against the full render of its VPLs, over the whole image.
        for kind, full_kind in METHOD_RUNS.items():
            run_id, full_id = "%s-r%g" % (kind, r), "%s-r%g" % (full_kind, r)
            full = exr(study, full_id)
            expected = mrcs.compare(exr(study, run_id)["RGB"], full["RGB"], full["emission"])["relative_rmse"]
            assert float(rows[run_id]["relative_rmse"]) == pytest.approx(expected, rel=1e-5)
            assert rows[run_id]["against"] == full_id and rows[run_id]["relative_rmse_se"] == ""
    assert rows["full-diffuse-bc-r1"]["method"] == "full VPL render, diffuse VPLs + bias comp., --edge-spp"
    assert rows["full-diffuse-bc-r1"]["vpl-emission"] == "diffuse" and rows["full-bc-r1"]["vpl-emission"] == "brdf"
    text = open(os.path.join(study.docs, "summary.md")).read()
    for res in result["roughness"]:
        noise = "| %g | %.3f%% |" % (res["roughness"], 100 * res["noise"])
        assert noise in text  # table (a)'s row starts with the reference's noise
    # Run again: every compare from the cache, the same tables.
    assert glossy.analyse(study)["compares_run"] == 0
    assert open(os.path.join(study.docs, "summary.md")).read() == text


def test_the_summary_has_every_run_of_every_roughness(study):
    glossy.analyse(study)
    rows = summary(study)
    expected = {run["id"] for run in json.load(open(study.study))["runs"]}
    assert set(rows) == expected and len(expected) == 2 * 17
    assert all(float(row["roughness"]) == glossy.kind_and_roughness(i)[1] for i, row in rows.items())
    reports = {i: json.load(open(os.path.join(study_output(study.study), i + ".json"))) for i in rows}
    assert all(int(rows[i]["shadow_rays"]) == reports[i]["shadow_rays"]["total"] for i in rows)
    # A method is charged the VPLs and gather points it reused: more seconds than its own columns.
    method = reports["mrcs-point-r1"]
    assert method["reused"] == ["scene", "vpls", "gather_points"]
    assert float(rows["mrcs-point-r1"]["seconds"]) > method["timings"]["columns"] + method["timings"]["rows"]


def test_the_figures_are_written_and_not_blank(study):
    for figure in study.figures:
        if os.path.exists(figure):
            os.remove(figure)
    glossy.analyse(study)
    for figure in study.figures:
        assert pyplot().imread(figure).std() > 0


def test_the_script_analyses_and_reports_from_the_command_line(study):
    for command in ("analyse", "report"):
        run = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "glossy_study.py"), command,
                              "--root", study.root], capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
    assert os.path.exists(os.path.join(study.docs, "summary.md"))
    index = os.path.join(study.docs, "report", "index.html")
    assert run.stdout.strip() == index
    page = json.loads(open(index).read().split('id="report-data">')[1].split("</script>")[0])
    assert page["plots"] == ["plots/extra-0-error_vs_roughness.png", "plots/extra-1-pictures.png"]


def test_a_method_measured_against_another_run_than_its_full_render_is_an_error(study, tmp_path):
    root = tmp_path / "root"
    shutil.copytree(study.root, root)
    layout = glossy.Layout(str(root))
    results = os.path.join(study_output(layout.study), "results.json")
    rows = json.load(open(results))
    next(r for r in rows if r["id"] == "lightcuts-r1")["reference"] = "ref-r1"
    open(results, "w").write(json.dumps(rows))
    message = "%s: run lightcuts-r1 is measured against ref-r1, not full-r1" % layout.study
    with pytest.raises(mrcs.analysis.ReportError, match="^%s$" % re.escape(message)):
        glossy.analyse(layout)
