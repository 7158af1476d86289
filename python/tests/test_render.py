"""The module against the command line: same images, reports, errors and methods."""
import json
import os
import threading

import numpy as np
import pytest

import mrcs
from mrcs.analysis import read_exr
from conftest import CORNELL, SMALL, cli_flags, run_cli

# Report keys that differ between two runs of the same render.
TIMED = {"timings", "mrays_per_s", "outputs"}


@pytest.mark.parametrize("method,flags", [("full", {}), ("mrcs", {"rows": 40, "columns": 120}),
                                          ("random", {"columns": 200})])
def test_module_writes_what_the_cli_writes(tmp_path, method, flags):
    flags = {**SMALL, **flags, "aovs": True}
    cli = run_cli("render", CORNELL, "--method", method, *cli_flags(flags), "-o", tmp_path / "cli.exr")
    assert cli.returncode == 0, cli.stderr
    r = mrcs.render(CORNELL, method=method, **flags)
    saved = r.save(str(tmp_path / "py.exr"))
    for ext in (".exr", ".png"):
        assert (tmp_path / ("cli" + ext)).read_bytes() == (tmp_path / ("py" + ext)).read_bytes(), ext
    cli_report = json.loads((tmp_path / "cli.json").read_text())
    assert saved == json.loads((tmp_path / "py.json").read_text())
    assert saved.keys() == cli_report.keys()
    assert {k: v for k, v in saved.items() if k not in TIMED} == {k: v for k, v in cli_report.items() if k not in TIMED}
    assert saved["outputs"]["png"] == str(tmp_path / "py.png")

    layers = read_exr(str(tmp_path / "cli.exr"))
    assert r.image.shape == (48, 48, 3) and r.image.dtype == np.float32
    assert np.array_equal(r.image, layers["RGB"])
    assert np.array_equal(r.emission, layers["emission"])
    assert np.array_equal(r.aovs["normal"], layers["normal"])
    assert r.aovs["depth"].shape == (48, 48)
    assert r.image.mean() > 0 and r.emission.max() > 0


def test_output_flag_writes_at_once(tmp_path):
    r = mrcs.render(CORNELL, output=str(tmp_path / "a.exr"), width=16, area_samples=4, hemicube=[4])
    assert sorted(os.listdir(tmp_path)) == ["a.exr", "a.json", "a.png"]
    assert r.report["outputs"]["exr"] == str(tmp_path / "a.exr")


def test_outputs_are_checked_before_anything_is_written(tmp_path):
    r = mrcs.render(CORNELL, width=16, area_samples=4, hemicube=[4])
    with pytest.raises(mrcs.Error, match=r"x\.png: the EXR .* must be a \.exr file"):
        r.save(str(tmp_path / "x.png"))
    with pytest.raises(mrcs.Error, match=r"--report .*r\.txt: a JSON report must be a \.json file"):
        r.save(str(tmp_path / "x.exr"), report=str(tmp_path / "r.txt"))
    with pytest.raises(mrcs.Error, match=r"-o .*w\.png: the EXR"):  # before the render
        mrcs.render(CORNELL, output=str(tmp_path / "w.png"), width=16)
    assert os.listdir(tmp_path) == []


def test_render_writes_nothing_until_saved(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = mrcs.render(CORNELL, width=16, area_samples=4, hemicube=[4])
    assert os.listdir(tmp_path) == []
    assert "outputs" not in r.report


@pytest.mark.parametrize("flags", [dict(width=0), dict(method="nope"), dict(hemicube=[3]), dict(spp=0), dict(camera="nope"),
                                   dict(rows=5), dict(method="path", levels=3)])
def test_errors_are_the_cli_messages(flags):
    method = flags.pop("method", "full")
    cli = run_cli("render", CORNELL, "--method", method, *cli_flags(flags))
    assert cli.returncode != 0
    with pytest.raises(mrcs.Error) as raised:
        mrcs.render(CORNELL, method=method, **flags)
    message = str(raised.value)
    assert "\n" not in message
    assert cli.stderr.splitlines()[0].removeprefix("mrcs: error: ") == message


def test_error_is_a_value_error_and_names_a_missing_scene(tmp_path):
    assert issubclass(mrcs.Error, ValueError)
    with pytest.raises(ValueError, match="nowhere.gltf"):
        mrcs.load(str(tmp_path / "nowhere.gltf"))


def test_methods_come_from_the_registry():
    listed = run_cli("methods").stdout
    assert mrcs.methods()[:2] == ["full", "mrcs"]
    for name in mrcs.methods():
        assert name in listed


def test_a_loaded_scene_keeps_its_vpls_and_gather_points():
    scene = mrcs.load(CORNELL)
    first = mrcs.render(scene, method="mrcs", rows=40, columns=120, **SMALL)
    second = mrcs.render(scene, method="full", **SMALL)
    assert first.report["reused"] == ["scene"]
    assert sorted(second.report["reused"]) == ["gather_points", "scene", "vpls"]
    assert np.array_equal(second.image, mrcs.render(CORNELL, method="full", **SMALL).image)


def test_compare_is_the_reports_error(tmp_path):
    full = mrcs.render(CORNELL, method="full", **SMALL)
    full.save(str(tmp_path / "full.exr"))
    r = mrcs.render(CORNELL, method="random", columns=100, reference=str(tmp_path / "full.exr"), **SMALL)
    error = mrcs.compare(r, full)
    measured = {k: v for k, v in r.report["error"].items() if k not in ("reference", "emitters_excluded")}
    assert error == measured
    assert error["relative_rmse"] > 0 and error["pixels_excluded"] > 0
    assert mrcs.compare(full.image, full.image)["relative_rmse"] == 0
    with pytest.raises(mrcs.Error, match="differ in size"):
        mrcs.compare(full.image[:10], full.image)


def test_progress_is_reported_and_the_gil_free(tmp_path):
    calls, ticks = [], [0]
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks[0] += 1

    ticker = threading.Thread(target=tick)
    ticker.start()
    try:
        mrcs.render(CORNELL, method="full", width=64, area_samples=16, hemicube=[8], levels=1,
                    progress=lambda label, n, total: calls.append((label, n, total, ticks[0])))
    finally:
        done.set()
        ticker.join()
    assert calls, "no progress reported"
    assert all(label == "full render" and 0 <= n <= total for label, n, total, _ in calls)
    assert [n for _, n, _, _ in calls] == sorted(n for _, n, _, _ in calls)
    # Python ran beside the render: the ticker counted between two reports.
    assert len(calls) > 1 and calls[-1][3] > calls[0][3]


def test_matrix_is_the_clis_and_sums_to_the_full_render(tmp_path):
    vpls = dict(width=16, area_samples=8, hemicube=[4], levels=1)
    a = mrcs.matrix(CORNELL, **vpls)
    cli = run_cli("matrix", CORNELL, *cli_flags(vpls), "--out", tmp_path / "a.npy")
    assert cli.returncode == 0, cli.stderr
    assert np.array_equal(a, np.load(tmp_path / "a.npy"))
    full = mrcs.render(CORNELL, method="full", **vpls)
    assert a.shape == (16 * 16, full.report["vpls"], 3)
    light = (full.image - full.emission).reshape(-1, 3)
    assert np.allclose(a.sum(axis=1, dtype=np.float64), light, rtol=1e-4, atol=1e-6)
    with pytest.raises(mrcs.Error, match="max-matrix-bytes"):
        mrcs.matrix(CORNELL, max_matrix_bytes=1000, **vpls)


def test_reduced_matrix_rows_are_rows_of_a():
    vpls = dict(width=16, area_samples=8, hemicube=[4], levels=1)
    r, clusters, render = mrcs.reduced_matrix(CORNELL, rows=20, columns=30, row_estimator="point", **vpls)
    a = mrcs.matrix(CORNELL, **vpls)
    assert r.shape == (20, a.shape[1], 3)
    pixels = clusters["row_pixels"]  # a point row is one pixel of its block
    assert all(len(p) == 1 for p in pixels)
    assert np.array_equal(r, a[[p[0] for p in pixels]])
    assert len(clusters["representatives"]) == render.report["mrcs"]["columns"] <= 30
    assert len(clusters["cluster_of_vpl"]) == a.shape[1]


def test_reduced_matrix_is_what_rows_out_and_clusters_out_write(tmp_path):
    flags = dict(width=16, area_samples=8, hemicube=[4], levels=1, rows=20, columns=30)
    cli = run_cli("render", CORNELL, "--method", "mrcs", *cli_flags(flags), "-o", tmp_path / "cli.exr",
                  "--rows-out", tmp_path / "rows.npy", "--clusters-out", tmp_path / "clusters.json")
    assert cli.returncode == 0, cli.stderr
    r, clusters, render = mrcs.reduced_matrix(CORNELL, **flags)
    rows = np.load(tmp_path / "rows.npy")
    assert r.dtype == rows.dtype and np.array_equal(r, rows)
    assert clusters == json.loads((tmp_path / "clusters.json").read_text())
    assert np.array_equal(render.image, read_exr(tmp_path / "cli.exr")["RGB"])


def test_analysis_errors_of_exrs_are_the_reports(tmp_path):
    from mrcs import analysis

    full = mrcs.render(CORNELL, method="full", **SMALL)
    full.save(str(tmp_path / "full.exr"))
    r = mrcs.render(CORNELL, method="random", columns=100, reference=str(tmp_path / "full.exr"), **SMALL)
    r.save(str(tmp_path / "random.exr"))
    layers = analysis.read_exr(tmp_path / "random.exr")
    assert np.array_equal(layers["RGB"], r.image) and np.array_equal(layers["emission"], r.emission)
    e = analysis.errors(tmp_path / "random.exr", tmp_path / "full.exr")
    assert {k: e[k] for k in r.report["error"] if k in e} == {k: v for k, v in r.report["error"].items() if k in e}
    assert 0 < e["hdr_flip"] < 1
    assert analysis.hdr_flip(full.image, full.image) == 0


def test_batch_runs_a_study_as_the_cli_does(tmp_path):
    study = {"output": str(tmp_path / "py"), "defaults": {"scene": CORNELL, "width": 24, "area-samples": 8, "hemicube": 4},
             "runs": [{"id": "full", "method": "full"},
                      {"id": "random-{columns}", "method": "random", "reference": "full", "sweep": {"columns": [20, 200]}}]}
    (tmp_path / "py.json").write_text(json.dumps(study))
    (tmp_path / "cli.json").write_text(json.dumps({**study, "output": str(tmp_path / "cli")}))
    rows = mrcs.batch(tmp_path / "py.json")
    assert run_cli("batch", tmp_path / "cli.json").returncode == 0
    cli_rows = json.loads((tmp_path / "cli" / "results.json").read_text())
    assert [r["id"] for r in rows] == ["full", "random-20", "random-200"]
    untimed = lambda rs: [{k: v for k, v in r.items() if not k.startswith("time_")} for r in rs]
    assert untimed(rows) == untimed(cli_rows)
    assert rows[1]["relative_rmse"] > rows[2]["relative_rmse"] > 0
    full_exr = tmp_path / "py" / "full.exr"
    stamp = full_exr.stat().st_mtime_ns
    assert mrcs.batch(tmp_path / "py.json") == rows  # resumed: nothing rendered again
    assert full_exr.stat().st_mtime_ns == stamp
    (tmp_path / "bad.json").write_text(json.dumps({**study, "defaults": {**study["defaults"], "nope": 1}}))
    with pytest.raises(mrcs.Error, match="unknown key 'nope'"):
        mrcs.batch(tmp_path / "bad.json")
