"""The library's messages reach Python's logging (logger "mrcs"), from the render's own thread, and
nothing of theirs is printed past it."""
import json
import logging
import shutil
import threading

import mrcs
from conftest import CORNELL, ROOT, SMALL


def mrcs_records(caplog):
    return [(r.levelno, r.getMessage()) for r in caplog.records if r.name == "mrcs"]


def test_a_seed_study_logs_its_line_from_the_render_thread_and_prints_nothing(caplog, capfd):
    caplog.set_level(logging.INFO, logger="mrcs")
    r = mrcs.render(CORNELL, method="mrcs", rows=20, columns=50, seeds=3, progress=False, **SMALL)
    seeds = r.report["seeds"]
    line = "relative RMSE over 3 mrcs seeds: %.4f +- %.4f" % (seeds["mean"], seeds["std"])
    assert (logging.INFO, line) in mrcs_records(caplog)
    (record,) = [rec for rec in caplog.records if rec.getMessage() == line]
    assert record.thread != threading.get_ident(), "logged from the render's thread, not Python's"
    printed = capfd.readouterr()
    assert "relative RMSE" not in printed.out + printed.err


def test_a_batch_logs_its_runs_and_its_last_line(caplog, capfd, tmp_path):
    caplog.set_level(logging.INFO, logger="mrcs")
    study = {"output": str(tmp_path / "out"), "defaults": {"scene": CORNELL, "width": 16, "area-samples": 4,
                                                          "hemicube": 4, "levels": 1},
             "runs": [{"id": "full", "method": "full"}, {"id": "random", "method": "random", "columns": 20,
                                                          "reference": "full"}]}
    path = tmp_path / "study.json"
    path.write_text(json.dumps(study))
    mrcs.batch(path, progress=False)
    messages = [m for level, m in mrcs_records(caplog) if level == logging.INFO]
    assert messages[0] == "batch: %s: 2 runs, 2 to render, 0 done before" % path
    assert messages[1] == "[1/2] full: started"
    assert messages[2].startswith("[1/2] full: done in ") and "study ETA" in messages[2]
    assert messages[3] == "[2/2] random: started"
    assert "relative RMSE" in messages[4]
    assert messages[-1].startswith("batch: 2 runs (2 rendered) in ")
    assert messages[-1].endswith("; results in %s/results.csv and results.json" % study["output"])
    printed = capfd.readouterr()
    assert "batch" not in printed.out + printed.err
    caplog.clear()
    mrcs.batch(path, progress=False)
    assert (logging.INFO, "[1/2] full: done before, skipped") in mrcs_records(caplog)


def test_a_scenes_warnings_are_logged_as_warnings(caplog, tmp_path):
    with open(CORNELL) as f:
        gltf = json.load(f)
    gltf["extensionsUsed"] = gltf.get("extensionsUsed", []) + ["EXT_nobody_knows"]
    (tmp_path / "odd.gltf").write_text(json.dumps(gltf))
    shutil.copy(ROOT + "/scenes/cornell_box.bin", tmp_path)
    with caplog.at_level(logging.WARNING, logger="mrcs"):
        mrcs.load(tmp_path / "odd.gltf")
    warnings = [m for level, m in mrcs_records(caplog) if level == logging.WARNING]
    assert len(warnings) == 1 and "EXT_nobody_knows" in warnings[0]
