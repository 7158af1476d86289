"""The study report (docs/DESIGN.md section 19): a web page per study that needs no network and opens
from the file system, `mrcs report` and mrcs.analysis.report(). Per scene (the runs measured against
one reference) the reference beside each run, with zoom, exposure, the relative-error map (the
library's, mrcs.relative_error_map) and the HDR-FLIP map (flip-evaluator), the values under the
cursor, and a table of every run's numbers from its report (the library's §5 error and its standard
error, seconds, shadow rays, settings) with a link to the report; an error-against-seconds plot per
scene and any figures given.

The page (report_page/: page.html, viewer.js, viewer.css, inlined) reads each image from a
data/*.js file as zlib-deflated floating-point pixels (half or float), which it inflates with the
browser's DecompressionStream, so exposure and colour scales are the page's."""
from __future__ import annotations

import base64
import json
import os
import shutil
import sys
import tempfile
import zlib
from collections.abc import Collection, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .io import read_exr, read_json, write_text
from .metrics import hdr_flip_map
from .results import label_of, render_seconds, study_output

PAGE = os.path.join(os.path.dirname(__file__), "report_page")
PRECISIONS = {"half": "f2", "float": "f4"}


class ReportInputError(ValueError):
    """Inputs that `mrcs report` cannot make a page of (a usage error: exit status 2)."""


@dataclass
class Run:
    """A render the report shows: its id, its files and its report, and the id of its reference."""
    id: str
    exr: str
    report_path: str | None
    report: dict[str, Any]
    reference: str | None = None
    key: str = ""  # its data file's name in the page
    image: bool = False  # whether its pixels are in the page (--max-runs)
    extra: dict[str, Any] = field(default_factory=dict)  # hdr_flip, has_error_map, has_flip

    @property
    def error(self) -> dict[str, Any]:
        return self.report.get("error") or {}

    def label(self) -> str:
        """Its method as the table names it (the row estimator of MRCS and LightSlice too)."""
        base = label_of(self.report.get("method", "?"))
        estimator = self.report.get("parameters", {}).get("row-estimator")
        return base + (", %s rows" % estimator if estimator else "")

    def scene_key(self) -> tuple:
        r = self.report
        return (r.get("scene"), r.get("parameters", {}).get("camera"), r.get("width"), r.get("height"))


# ---------------------------------------------------------------------------------------------
# Which runs: a study's (its results.json, in its order), or renders' reports


def _study_runs(folder: str) -> list[Run]:
    results = os.path.join(folder, "results.json")
    if not os.path.exists(results):
        raise ReportInputError("%s: no results.json (run mrcs batch on the study first)" % folder)
    runs = []
    for row in read_json(results):
        report_path = os.path.join(folder, row["id"] + ".json")
        exr = os.path.join(folder, row["id"] + ".exr")
        if not (os.path.exists(report_path) and os.path.exists(exr)):
            print("report: %s: no report or EXR in %s, left out" % (row["id"], folder), file=sys.stderr)
            continue
        runs.append(Run(row["id"], exr, report_path, read_json(report_path), row.get("reference") or None))
    return runs


def _render_runs(report_paths: Sequence[str]) -> list[Run]:
    """Renders' reports: each X.json beside its X.exr; a report's error.reference names its
    reference EXR, which joins the runs (without a report if it has none) where it is not one."""
    runs, by_exr = [], {}
    for path in report_paths:
        report = read_json(path)
        if not isinstance(report, dict) or "method" not in report:
            raise ReportInputError("%s: neither a study (no \"runs\") nor a render's report (no \"method\")" % path)
        exr = os.path.splitext(path)[0] + ".exr"
        if not os.path.exists(exr):
            raise ReportInputError("%s: no %s beside it" % (path, os.path.basename(exr)))
        run = Run(os.path.splitext(os.path.basename(path))[0], exr, path, report)
        runs.append(run)
        by_exr[os.path.realpath(exr)] = run
    for run in list(runs):
        reference = run.error.get("reference")
        if not reference:
            continue
        # The reference as the render named it (relative to where it ran), else beside the report.
        candidates = [reference, os.path.join(os.path.dirname(run.report_path), os.path.basename(reference))]
        found = next((c for c in candidates if os.path.exists(c)), None)
        if found is None:
            raise ReportInputError("%s: its reference %s is gone" % (run.report_path, reference))
        key = os.path.realpath(found)
        if key not in by_exr:
            report_path = os.path.splitext(found)[0] + ".json"
            by_exr[key] = Run(os.path.splitext(os.path.basename(found))[0], found,
                              report_path if os.path.exists(report_path) else None,
                              read_json(report_path) if os.path.exists(report_path) else {})
            runs.insert(0, by_exr[key])
        run.reference = by_exr[key].id
    ids = [r.id for r in runs]
    if len(set(ids)) != len(ids):
        raise ReportInputError("two reports have the same name: %s" % ", ".join(sorted({i for i in ids if ids.count(i) > 1})))
    return runs


def runs_of(inputs: Sequence[str]) -> tuple[list[Run], str]:
    """The runs of the inputs (a study file, a study's output folder, or renders' reports) and a title."""
    if not inputs:
        raise ReportInputError("report: nothing to report (a study, its output folder or renders' reports)")
    for path in inputs:
        if not os.path.exists(path):
            raise ReportInputError("%s: no such file or folder" % path)
    if len(inputs) == 1 and os.path.isdir(inputs[0]):
        return _study_runs(inputs[0]), os.path.basename(os.path.normpath(inputs[0]))
    if len(inputs) == 1:
        study = read_json(inputs[0])
        if isinstance(study, dict) and "runs" in study:
            return _study_runs(study_output(inputs[0])), os.path.splitext(os.path.basename(inputs[0]))[0]
    if any(os.path.isdir(p) for p in inputs):
        raise ReportInputError("report: one study or folder, or renders' reports, not both")
    return _render_runs(inputs), ", ".join(os.path.splitext(os.path.basename(p))[0] for p in inputs)


@dataclass
class Scene:
    """The runs measured against one reference (base: the reference), or, for runs without one,
    those of one scene, camera and size (base: the first of them)."""
    base: Run
    runs: list[Run]
    has_reference: bool


def scenes_of(runs: Sequence[Run]) -> list[Scene]:
    by_id = {r.id: r for r in runs}
    referenced = {r.reference for r in runs if r.reference}
    missing = sorted(ref for ref in referenced if ref not in by_id)
    if missing:
        raise ReportInputError("the reference runs %s have no report or EXR" % ", ".join(missing))
    scenes: dict[Any, Scene] = {}
    for run in runs:
        if run.reference:
            key = ("reference", run.reference)
            scenes.setdefault(key, Scene(by_id[run.reference], [], True)).runs.append(run)
        elif run.id in referenced:
            scenes.setdefault(("reference", run.id), Scene(run, [], True))
        else:
            key = ("scene",) + run.scene_key()
            if key in scenes:
                scenes[key].runs.append(run)
            else:
                scenes[key] = Scene(run, [], False)
    return list(scenes.values())


def imaged_runs(runs: Sequence[Run], max_runs: int) -> list[Run]:
    """The runs of a scene whose images the page holds (--max-runs): each method's run of the lowest
    error first, then the next lowest of each method in turn, until max_runs; runs without an error
    after those with one, in the study's order."""
    by_label: dict[str, list[Run]] = {}
    for r in runs:
        by_label.setdefault(r.label(), []).append(r)
    queues = [sorted(group, key=lambda r: (r.error.get("relative_rmse") is None, r.error.get("relative_rmse") or 0.0))
              for group in by_label.values()]
    chosen: list[Run] = []
    depth = 0
    while len(chosen) < min(max_runs, len(runs)):
        chosen += [q[depth] for q in queues if depth < len(q)][:max_runs - len(chosen)]
        depth += 1
    order = {r.id: i for i, r in enumerate(runs)}
    return sorted(chosen, key=lambda r: order[r.id])


# ---------------------------------------------------------------------------------------------
# The page's data


def blob(array: np.ndarray, kind: str) -> dict[str, Any]:
    """An H x W (x C) array as the page reads it (viewer.js: decode()): channel by channel
    (C x H x W), each value's bits as an unsigned integer less its left neighbour's (modulo 2^bits:
    neighbours share their high bits, so the differences are small where the image is smooth), each
    difference's bytes split into planes (little-endian), zlib-deflated, base64; kind: f2, f4 or u1."""
    planar = np.moveaxis(np.atleast_3d(array), -1, 0)
    values = np.ascontiguousarray(planar, dtype={"f2": "<f2", "f4": "<f4", "u1": "u1"}[kind])
    words = values.view({"f2": "<u2", "f4": "<u4", "u1": "u1"}[kind])
    differences = words.copy()
    differences[..., 1:] -= words[..., :-1]  # unsigned: wraps around
    planes = differences.reshape(-1).view(np.uint8).reshape(-1, values.itemsize).T
    return {"type": kind, "width": int(values.shape[-1]),
            "data": base64.b64encode(zlib.compress(planes.tobytes(), 9)).decode("ascii")}


def _colormap(name: str) -> list[list[int]]:
    from matplotlib import colormaps

    return (np.asarray(colormaps[name](np.linspace(0.0, 1.0, 256)))[:, :3] * 255).round().astype(int).tolist()


def _nice(value: float) -> float:
    """value rounded up to 1, 2 or 5 times a power of ten."""
    if not np.isfinite(value) or value <= 0:
        return 1.0
    power = 10.0 ** np.floor(np.log10(value))
    return float(next(m * power for m in (1, 2, 5, 10) if m * power >= value * (1 - 1e-9)))


def _settings_text(run: Run, varying: Iterable[str]) -> str:
    params = run.report.get("parameters", {})
    return ", ".join("%s %s" % (k, json.dumps(params[k]) if not isinstance(params[k], str) else params[k])
                     for k in varying if k in params)


def _row(run: Run, varying: Sequence[str]) -> dict[str, Any]:
    """A run's numbers for the table, from its report."""
    r = run.report
    total = r.get("timings", {}).get("total")
    seconds = render_seconds(r) if "timings" in r else None
    rays = r.get("shadow_rays", {}).get("total") if isinstance(r.get("shadow_rays"), dict) else r.get("shadow_rays")
    return {"id": run.id, "label": run.label() if r else "(no report)", "method": r.get("method"),
            "error": run.error.get("relative_rmse"), "error_se": run.error.get("relative_rmse_se"),
            "pixels_compared": run.error.get("pixels_compared"), "hdr_flip": run.extra.get("hdr_flip"),
            "seconds": seconds, "total_seconds": total, "shadow_rays": rays,
            "settings": _settings_text(run, varying), "report": "reports/%s.json" % run.id if run.report_path else "",
            "image": run.image, "key": run.key, "data": "data/%s.js" % run.key,
            "has_error_map": run.extra.get("has_error_map", False), "has_flip": run.extra.get("has_flip", False)}


def _varying(runs: Sequence[Run], base: Run | None = None) -> list[str]:
    """The parameters (but the method, a column of its own) that tell the runs apart, in name order:
    those with more than one value among the runs that have them (a method's own flags, constant
    over its runs, are left out), or with base those where it differs from what the runs share."""
    def values(key):
        return {json.dumps(r.report["parameters"][key]) for r in runs if key in r.report.get("parameters", {})}

    keys = sorted({k for r in runs + ([base] if base else []) for k in r.report.get("parameters", {})} - {"method"})
    if base is None:
        return [k for k in keys if len(values(k)) > 1]
    own = base.report.get("parameters", {})
    return [k for k in keys if k in own and values(k) != {json.dumps(own[k])}]


def _write_data(folder: str, key: str, blobs: dict[str, Any]) -> int:
    text = "mrcsReport.data(%s, %s);\n" % (json.dumps(key), json.dumps(blobs))
    write_text(os.path.join(folder, "data", key + ".js"), text)
    return len(text)


def report(inputs: str | os.PathLike | Sequence[str | os.PathLike], output: str | os.PathLike, max_runs: int = 12,
           precision: str = "half", hdr_flip: bool = True, plots: Sequence[str | os.PathLike] = (),
           shown: tuple[Collection[str], str] | None = None) -> str:
    """Writes the study report of `inputs` (a study file, its output folder, or renders' JSON
    reports) into the folder `output` and returns the path of its index.html. The pixels of at most
    max_runs runs per scene are in it (imaged_runs()), or with shown = (ids, why) those of the runs
    of these ids (why: the choice in words, for the page's note), as half or float (precision);
    HDR-FLIP maps for runs against a whole-image reference with hdr_flip; `plots` (image files)
    are copied and shown after the scenes."""
    if precision not in PRECISIONS:
        raise ReportInputError("precision: half or float, not %r" % precision)
    if max_runs < 1:
        raise ReportInputError("max_runs: at least 1, not %d" % max_runs)
    inputs = [os.fspath(inputs)] if isinstance(inputs, (str, os.PathLike)) else [os.fspath(p) for p in inputs]
    runs, title = runs_of(inputs)
    if shown:
        unknown = sorted(set(shown[0]) - {r.id for r in runs})
        if unknown:
            raise ReportInputError("%s: no run %s to show" % (", ".join(inputs), ", ".join(unknown)))
    scenes = scenes_of(runs)
    if not scenes:
        raise ReportInputError("%s: no run to report" % ", ".join(inputs))
    output = os.fspath(output)
    os.makedirs(output, exist_ok=True)
    staging = tempfile.mkdtemp(dir=output, prefix=".tmp-report-")
    try:
        for sub in ("data", "reports", "plots"):
            os.makedirs(os.path.join(staging, sub))
        page = {"title": "mrcs report: " + title, "precision": precision, "scenes": [], "plots": [],
                "colormaps": {"error": _colormap("viridis"), "flip": _colormap("magma")}}
        kind = PRECISIONS[precision]
        total_bytes = 0
        for s, scene in enumerate(scenes):
            spec, size = _scene_page(s, scene, staging, kind, max_runs, hdr_flip, shown)
            page["scenes"].append(spec)
            total_bytes += size
        for run in runs:
            if run.report_path:
                shutil.copyfile(run.report_path, os.path.join(staging, "reports", run.id + ".json"))
        for p, plot in enumerate(plots):
            name = "extra-%d-%s" % (p, os.path.basename(os.fspath(plot)))
            shutil.copyfile(plot, os.path.join(staging, "plots", name))
            page["plots"].append("plots/" + name)
        html = _page(page)
        write_text(os.path.join(staging, "index.html"), html)
        for name in ("data", "reports", "plots", "index.html"):  # the new page in place of the old
            target = os.path.join(output, name)
            if os.path.isdir(target):
                shutil.rmtree(target)
            os.replace(os.path.join(staging, name), target)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    index = os.path.join(output, "index.html")
    print("report: %s: %d scenes, %d runs, %.1f MB of images" % (index, len(scenes), len(runs), (total_bytes) / 1e6),
          file=sys.stderr)
    return index


def _scene_page(s: int, scene: Scene, staging: str, kind: str, max_runs: int, with_flip: bool,
                shown: tuple[Collection[str], str] | None) -> tuple[dict, int]:
    """A scene's part of the page, its data files written to staging; and their bytes."""
    base = read_exr(scene.base.exr)
    rgb = base["RGB"]
    height, width = rgb.shape[:2]
    sparse = "sampled" in base
    scene.base.key = "%d-base" % s
    base_blobs = {"rgb": blob(rgb, kind)}
    if sparse:
        base_blobs["sampled"] = blob((base["sampled"].max(axis=-1) > 0).astype(np.uint8), "u1")
    size = _write_data(staging, scene.base.key, base_blobs)
    imaged = set(shown[0]) if shown else {r.id for r in imaged_runs(scene.runs, max_runs)}
    tops = []
    for k, run in enumerate(scene.runs):
        run.key = "%d-%d" % (s, k)
        if run.id not in imaged:
            continue
        run.image = True
        test = read_exr(run.exr)
        if test["RGB"].shape != rgb.shape:
            raise ReportInputError("%s is %dx%d, its reference %s %dx%d" % (run.exr, test["RGB"].shape[1],
                                   test["RGB"].shape[0], scene.base.exr, width, height))
        blobs = {"rgb": blob(test["RGB"], kind)}
        if scene.has_reference:
            from .. import relative_error_map

            rel = relative_error_map(test["RGB"], rgb, emission=base.get("emission"), sampled=base.get("sampled"),
                                     test_emission=test.get("emission"), allow_nonfinite=True)
            blobs["rel"] = blob(rel, kind)
            run.extra["has_error_map"] = True
            finite = rel[np.isfinite(rel)]
            if finite.size:
                tops.append(float(np.percentile(finite, 95)))
            if with_flip and not sparse:
                flip, mean = hdr_flip_map(test["RGB"], rgb)
                blobs["flip"] = blob(flip, kind)
                run.extra.update(has_flip=True, hdr_flip=mean)
        size += _write_data(staging, run.key, blobs)
    varying = _varying(scene.runs)
    base_row = _row(scene.base, _varying(scene.runs, scene.base) if scene.runs else
                    sorted(set(scene.base.report.get("parameters", {})) - {"method"}))
    base_row.update(kind="reference" if scene.has_reference else "run", sparse=sparse,
                    pixels_sampled=int(base["sampled"].max(axis=-1).astype(bool).sum()) if sparse else None)
    r = scene.base.report
    title = "%s, %d×%d%s%s" % (os.path.basename(r.get("scene", "?")) if r else scene.base.id, width, height,
                              (", camera %s" % r["parameters"]["camera"]) if r.get("parameters", {}).get("camera") not in
                              (None, "0") else "",
                              ": against %s%s" % (scene.base.id, " (sparse: %s sampled pixels)" %
                                                  f"{base_row['pixels_sampled']:,}" if sparse else "")
                              if scene.has_reference else "")
    imaged_count = sum(run.image for run in scene.runs)
    spec = {"title": title, "width": width, "height": height, "error_top": _nice(float(np.median(tops))) if tops else 1.0,
            "base": base_row, "runs": [_row(run, varying) for run in scene.runs],
            "cap_note": "The images of %d of the %d runs are here (%s); the table has every run." %
                        (imaged_count, len(scene.runs), shown[1] if shown else
                         "--max-runs %d: each method's lowest error first" % max_runs),
            "plot": None}
    plot = _error_plot(scene, title, os.path.join(staging, "plots", "scene-%d.png" % s))
    if plot:
        spec["plot"] = "plots/scene-%d.png" % s
    return spec, size


def _error_plot(scene: Scene, title: str, path: str) -> bool:
    """The scene's relative RMSE against render seconds, a series per method; False with fewer than two points."""
    from .plots import report_error_figure

    points: dict[str, list[tuple[float, float, float]]] = {}
    for run in scene.runs:
        error, se = run.error.get("relative_rmse"), run.error.get("relative_rmse_se")
        if error is None or "timings" not in run.report:
            continue
        seconds = render_seconds(run.report)
        points.setdefault(run.label(), []).append((seconds, error, se or 0.0))
    if sum(len(p) for p in points.values()) < 2:
        return False
    report_error_figure(points, title, path)
    return True


def _page(page: dict[str, Any]) -> str:
    def read(name):
        with open(os.path.join(PAGE, name)) as f:
            return f.read()

    data = json.dumps(page, allow_nan=False).replace("</", "<\\/")  # no "</script>" inside the JSON
    title = page["title"].replace("&", "&amp;").replace("<", "&lt;")
    return (read("page.html").replace("{{STYLE}}", read("viewer.css")).replace("{{SCRIPT}}", read("viewer.js"))
            .replace("{{TITLE}}", title).replace("{{REPORT}}", data))


def command_line(arguments: str) -> int:
    """`mrcs report`'s work (src/cli/report_command.cpp hands its flags over as JSON): writes the
    report, prints the path of its index.html; an error is one line, exit status 2 for bad inputs."""
    from .. import Error

    kwargs = json.loads(arguments)
    try:
        print(report(kwargs.pop("inputs"), kwargs.pop("output"), **kwargs))
    except ReportInputError as e:
        print("mrcs: error: %s" % e, file=sys.stderr)
        return 2
    except (Error, OSError, ValueError, KeyError) as e:
        print("mrcs: error: %s" % (e if not isinstance(e, KeyError) else "a report lacks %s" % e), file=sys.stderr)
        return 1
    return 0
