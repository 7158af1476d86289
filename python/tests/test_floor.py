"""The floor taken apart (mrcs.analysis.floor, scripts/floor_table.py): the fit e² = b² + c/k on
numbers known in closed form, and the decomposition of a tiny study rendered by mrcs.batch."""
import importlib.util
import json
import math
import os

import numpy as np
import pytest

import mrcs
from mrcs.analysis import floor
from conftest import ROOT, run_cli

SEEDS = {"from": 1, "to": 3}
STUDY = {
    "output": "floor",
    "defaults": {"scene": os.path.join(ROOT, "scenes", "cornell_box.gltf"), "width": 20, "height": 20,
                 "max-bounces": 1},
    "runs": [
        {"id": "ref", "method": "path", "pixels": 120, "pixel-seed": 5, "spp": 1024, "seed": 11},
        {"id": "ref-twin", "method": "path", "pixels": 120, "pixel-seed": 5, "spp": 1024, "seed": 12, "reference": "ref"},
        {"id": "full-s{seed}", "method": "full", "area-samples": 2, "hemicube": [2], "reference": "ref",
         "sweep": {"seed": SEEDS}},
        {"id": "edge{edge-spp}-s{seed}", "method": "full", "area-samples": 2, "hemicube": [2], "reference": "ref",
         "sweep": {"edge-spp": [4, 8], "seed": SEEDS}},
        {"id": "spp{spp}-s{seed}", "method": "full", "area-samples": 2, "hemicube": [2], "reference": "ref",
         "sweep": {"spp": [4], "seed": SEEDS}},
        {"id": "bc-s{seed}", "method": "full", "area-samples": 2, "hemicube": [2], "bias-compensation": True,
         "reference": "ref", "sweep": {"seed": SEEDS}},
    ],
}


def test_the_fit_recovers_bias_and_variance_given_exactly():
    sizes = [1, 1, 1, 2, 2, 3, 4]
    assert floor.fit_bias_variance(sizes, [0.02 + 0.08 / k for k in sizes]) == pytest.approx((0.02, 0.08), rel=1e-9)


def test_subset_means_of_k_seeds_have_c_over_k_of_variance():
    # A bias on one pixel and each seed's noise on a pixel of its own: the mean of k seeds has the
    # bias' squared error plus 1/k of one seed's, exactly, so the fit finds b² and c in closed form.
    k, ref = 4, np.ones((1, 8, 3), np.float32)
    images = []
    for s in range(k):
        image = ref.copy()
        image[0, 0] += 0.3  # the bias
        image[0, 1 + s] += 0.5  # this seed's noise
        images.append(image)
    total = ref.sum()
    e2 = lambda image: mrcs.compare(image, ref)["relative_rmse"] ** 2  # noqa: E731
    fit = floor.subset_fit(images, e2)
    assert fit["b2"] == pytest.approx(3 * 0.3 ** 2 / total, rel=1e-5)
    assert fit["c"] == pytest.approx(3 * 0.5 ** 2 / total, rel=1e-5)
    assert fit["single"] == pytest.approx(fit["b2"] + fit["c"], rel=1e-5)


def test_jackknife_of_a_mean_is_its_standard_error():
    x = np.array([1.0, 2.0, 4.0, 7.0])
    leave_one_out = [np.delete(x, i).mean() for i in range(x.size)]
    assert floor.jackknife_se(leave_one_out) == pytest.approx(x.std(ddof=1) / math.sqrt(x.size))


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    folder = tmp_path_factory.mktemp("floor")
    path = folder / "floor.json"
    path.write_text(json.dumps(STUDY))
    rows = mrcs.batch(str(path))
    return rows, str(folder / "floor")


def test_shares_and_residual_add_up_to_the_total(tiny):
    rows, output = tiny
    r = floor.floor_table(rows, output)["references"]["ref"]
    assert r["seeds"] == 3 and r["baseline"] == "full"
    # The limits: the largest --edge-spp, --spp, and --bias-compensation.
    assert [(c["component"], c["setting"]) for c in r["components"]] == [
        ("edges (--edge-spp)", "edge8"), ("the gather point's place in its pixel (--spp)", "spp4"),
        ("clamping (--bias-compensation)", "bc")]
    parts = r["variance"] + r["noise"] + sum(c["share"] for c in r["components"]) + r["residual"]
    assert parts == pytest.approx(r["total"], rel=1e-9)
    # The reference's noise is a quarter of the twin's e² against ref, as the batch measured it.
    twin = next(row for row in rows if row["id"] == "ref-twin")
    assert r["noise"] == pytest.approx(twin["relative_rmse"] ** 2 / 4, rel=1e-5)
    # The baseline's single-seed e² against the mean reference, as mrcs.compare measures it.
    reference = floor.Reference("ref", output)
    singles = [reference.e2(mrcs.read_exr(os.path.join(output, "full-s%d.exr" % s))["RGB"]) for s in (1, 2, 3)]
    assert r["total"] == pytest.approx(np.mean(singles), rel=1e-6)
    assert all(r[key + "_se"] > 0 for key in ("total", "variance", "noise", "bias", "residual"))
    lines = floor.floor_markdown("cornell_box", {"references": {"ref": r}})
    assert any(line.startswith("| edges (--edge-spp) | edge8 |") for line in lines)
    assert {row["part"] for row in floor.floor_rows("cornell_box", {"references": {"ref": r}})} >= {
        "total", "variance", "noise", "bias", "residual", "edges (--edge-spp)"}


def test_a_setting_with_other_seeds_than_the_baseline_is_refused(tiny):
    rows, output = tiny
    fewer = [row for row in rows if row["id"] != "bc-s3"]
    with pytest.raises(ValueError, match="setting bc has seeds"):
        floor.floor_table(fewer, output)


def floor_script():
    spec = importlib.util.spec_from_file_location("floor_table", os.path.join(ROOT, "scripts", "floor_table.py"))
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    return script


def test_a_scene_whose_outputs_are_gone_keeps_its_committed_table(tiny, capsys):
    # The table is made scene by scene, each scene's batch on a fresh machine of its own.
    rows, output = tiny
    script = floor_script()
    study = os.path.join(os.path.dirname(output), "floor.json")
    kept = {"sunroom": {"references": {"kept": True}}, "cornell_box": {"references": {"stale": True}}}
    tables = script.scene_tables(["cornell_box"], {"cornell_box": study}, kept)
    assert list(tables) == ["cornell_box", "sunroom"] and tables["sunroom"] is kept["sunroom"]
    assert tables["cornell_box"] == floor.floor_table(rows, output)  # rendered here: measured, not kept
    assert "sunroom: kept from the committed floor.json" in capsys.readouterr().out
    unrendered = os.path.join(os.path.dirname(output), "unrendered.json")
    with open(unrendered, "w") as f:
        json.dump(dict(STUDY, output="unrendered"), f)
    tables = script.scene_tables(["atrium"], {"atrium": unrendered}, kept)
    assert list(tables) == ["cornell_box", "sunroom"] and tables["cornell_box"] is kept["cornell_box"]
    assert "atrium: no results yet" in capsys.readouterr().out


def test_the_small_copy_of_a_study_keeps_its_variants_and_is_valid():
    script = floor_script()
    path = script.small_study("atrium", 16, 64, 32, 16)
    study = json.loads(open(path).read())
    assert study["defaults"]["width"] == 16 and study["defaults"]["height"] == 9
    runs = {r["id"]: r for r in study["runs"]}
    assert runs["ref"]["spp"] == 64 and runs["ref"]["pixels"] == 32
    # 1/16 of the VPLs: counts by 16, resolutions per axis by 4; the baseline gets the defaults' share.
    assert runs["full-s{seed}"]["env-lights"] == 64 and runs["full-s{seed}"]["sun-grid"] == 16
    assert runs["full-s{seed}"]["hemicube"] == [2] and runs["full-s{seed}"]["env-grid"] == 1
    assert runs["eg{env-grid}-s{seed}"]["sweep"]["env-grid"] == [2]
    listed = run_cli("batch", "--list", path)
    assert listed.returncode == 0, listed.stderr
    runs = {r["id"]: r for r in json.loads(open(script.small_study("holed_wall", 16, 64, 32, 16)).read())["runs"]}
    assert runs["full-s{seed}"]["hemicube"] == [8] and runs["hc{hemicube}-s{seed}"]["sweep"]["hemicube"] == [[16]]
